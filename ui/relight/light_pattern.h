#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/image.h"
#include "core/tensor/ray_space.h"

namespace sp::ui {

// The brush of the light painter.
struct Brush {
  double radius_px = 6;       // radius, ray pixels (> 0)
  double hardness = 0.6;      // 1: hard edge; 0: falls off linearly from the centre
  double intensity = 1;       // projector drive level painted at full colour, 0..1
  double rgb[3] = {1, 1, 1};  // colour, each 0..1
  bool eraser = false;        // paints black
  double opacity = 1;         // blend weight of one dab at its centre, (0, 1]
  void Check() const;         // throws std::invalid_argument naming the bad field
};

// A change of the pattern confined to one block: new minus old, over the block only.
struct PatternDelta {
  core::Block block;  // empty (w or h = 0) when nothing changed
  core::Image delta;  // block.size() x 3, row-major over the block

  bool empty() const { return block.w <= 0 || block.h <= 0; }
  // The same change as an image over the whole ray image (zero outside the block), the form
  // HierarchicalTensor::RenderDelta takes.
  core::Image Expand(int width, int height) const;
};

// Adds b to a: the union block, holding the sum of both changes.
PatternDelta MergeDeltas(const PatternDelta& a, const PatternDelta& b);

// The incident light field being painted: an RGB projector pattern over the ray image (values
// in [0, 1]) with brush strokes, a clip region (one projector tile of a 3 x 3 light field),
// and undo/redo of whole strokes. Every edit returns the change it made, so the relit image can
// be updated incrementally.
//
//   LightPattern p(64, 64);
//   p.SetBrush(brush);
//   p.BeginStroke();
//   PatternDelta d = p.StrokeTo(10, 12);   // -> RelightRenderer::SubmitDelta(d)
//   p.EndStroke();
//   PatternDelta u = p.Undo();
//
// Qt-free; not thread-safe (the GUI thread owns it).
class LightPattern {
 public:
  LightPattern() = default;
  LightPattern(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  const core::Image& image() const { return image_; }  // rays x 3

  void SetBrush(const Brush& brush);
  const Brush& brush() const { return brush_; }
  // Painting is confined to `region` (clipped to the image); the whole image by default.
  void SetClip(const core::Block& region);
  const core::Block& clip() const { return clip_; }

  // A stroke is a sequence of dabs that undoes as one step.
  void BeginStroke();
  // One dab centred at (x, y) in ray pixels (pixel (i, j) spans [i, i + 1) x [j, j + 1)).
  PatternDelta Dab(double x, double y);
  // Dabs along the segment from the stroke's last dab to (x, y), a quarter radius apart (the
  // first call of a stroke dabs at (x, y) alone).
  PatternDelta StrokeTo(double x, double y);
  void EndStroke();
  bool stroking() const { return stroking_; }

  // Replaces the pattern inside `region` by `values` (region.size() x 3, clamped to [0, 1]), as
  // one undoable step (a loaded image, a fill).
  PatternDelta Assign(const core::Block& region, const core::Image& values);
  // Black everywhere, undoably.
  PatternDelta Clear();

  // Forgets undo and redo (a new session's starting pattern is not an edit).
  void ClearHistory();
  bool CanUndo() const { return !undo_.empty(); }
  bool CanRedo() const { return !redo_.empty(); }
  PatternDelta Undo();
  PatternDelta Redo();

  static constexpr size_t kMaxUndo = 64;

 private:
  struct Step {
    core::Block block;
    core::Image before;  // block-local
    core::Image after;
  };
  PatternDelta Apply(const core::Block& block, const core::Image& values);
  void Record(const core::Block& block, const core::Image& before);
  void Grow(const core::Block& b);

  int width_ = 0;
  int height_ = 0;
  core::Image image_;
  Brush brush_;
  core::Block clip_;
  bool stroking_ = false;
  bool have_last_ = false;
  double last_x_ = 0, last_y_ = 0;
  core::Image stroke_start_;   // the pattern when the stroke began
  core::Block stroke_bounds_;  // what the stroke touched
  std::vector<Step> undo_;
  std::vector<Step> redo_;
};

}  // namespace sp::ui

#pragma once

#include <QImage>
#include <QWidget>
#include <memory>

#include "ui/common/latest_slot.h"
#include "ui/common/metatypes.h"
#include "ui/image/tone_map.h"
#include "ui/relight/light_pattern.h"
#include "ui/relight/relight_renderer.h"
#include "ui/session/acquisition_source.h"

namespace sp::ui {

class BrushBar;
class DisplayBar;
class ImageView;

// The relighting view: paint the incident light field with a brush on the projector's ray
// image (size, hardness, intensity, colour, eraser; undo and redo; an image loaded as a pattern;
// painting confined to one of the nine projector tiles of a 3 x 3 light field), and watch the
// relit image T p follow while painting. Each dab goes to a RelightRenderer as a delta and is
// rendered incrementally on its thread; frames come back through a latest-wins slot and stale
// generations are dropped. The relit image can show all views or one camera tile, under an
// exposure and a tone curve, be exported as EXR (linear) and PNG (as shown), or be replaced by
// the dual image p^T T.
//
//   RelightView v;
//   v.setTensor(tensor, ViewLayout::ForScene(name, w, h));
//   v.beginStroke({10, 10}); v.continueStroke({20, 12}); v.endStroke();   // as the mouse does
//
// GUI thread only.
class RelightView : public QWidget {
  Q_OBJECT

 public:
  explicit RelightView(QWidget* parent = nullptr);
  ~RelightView() override;

  // A new tensor (or null) and its view layout. The pattern is kept when the size matches,
  // else it starts black with a floodlit tile/disc so the first image is not dark.
  void setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor, const ViewLayout& layout);
  std::shared_ptr<const core::HierarchicalTensor> tensor() const { return tensor_; }
  const ViewLayout& layout() const { return layout_; }
  const LightPattern& lightPattern() const { return pattern_; }

  // Brush strokes in ray-pixel coordinates (the canvas's mouse handlers call these).
  void beginStroke(const QPointF& ray_pos);
  void continueStroke(const QPointF& ray_pos);
  void endStroke();
  void undo();
  void redo();
  void clearPattern();
  // Replaces the pattern (inside the paint tile) by `values` (tile.size() x 3).
  void assignPattern(const core::Block& region, const core::Image& values);
  void setBrush(const Brush& brush);
  const Brush& brush() const { return pattern_.brush(); }
  // Painting confined to projector tile k (-1: the whole ray image).
  void setPaintTile(int tile);
  // The relit image shows camera tile k (-1: all views).
  void setViewTile(int tile);
  int viewTile() const { return view_tile_; }
  void setExposure(double stops);
  void setToneCurve(ToneCurve curve);
  void setDual(bool dual);

  // Loads a PNG/JPEG/EXR image as the pattern of the paint tile (resampled to it). An image
  // that cannot be read (missing, damaged, cut short) leaves the pattern as it was and gives
  // false with `error` naming the file and the fault.
  bool loadPattern(const QString& path, QString* error);
  // "Load image…": loadPattern, and when it fails a warning box (ShowFileWarning) with its
  // error, besides the status line.
  bool openPattern(const QString& path);
  // Writes the relit image of the current view: EXR linear, PNG as shown (tone-mapped).
  bool exportExr(const QString& path, QString* error) const;
  bool exportPng(const QString& path, QString* error) const;

  // The latest relit image shown (rays x channels), its generation, and whether every
  // submitted change has been rendered and shown.
  std::shared_ptr<const core::Image> relitImage() const { return frame_.image; }
  const RelitFrame& lastFrame() const { return frame_; }
  bool upToDate() const;
  ImageView* canvas() const { return canvas_; }
  ImageView* relitDisplay() const { return relit_view_; }

 signals:
  // The pattern after a finished edit (stroke end, undo, redo, load, clear), and the pattern a
  // tensor of a new size starts with.
  void patternChanged(std::shared_ptr<const sp::core::Image> pattern);
  // A new relit image is shown.
  void relitUpdated(quint64 generation, double update_ms, bool incremental);

 private:
  void buildUi();
  void submit(const PatternDelta& d);
  void editFinished();
  void deliverFrame();
  void refreshCanvas(const core::Block& region);
  void refreshRelit();
  void updateControls();
  core::Block paintRegion() const;
  core::Block viewRegion() const;
  ToneMapping toneMapping() const;
  void drawCanvasOverlay(QPainter& p) const;
  void readBrushControls();

  std::shared_ptr<const core::HierarchicalTensor> tensor_;
  ViewLayout layout_;
  LightPattern pattern_;
  QImage canvas_image_;
  RelitFrame frame_;
  int paint_tile_ = -1;
  int view_tile_ = -1;
  double exposure_stops_ = 0;
  ToneCurve curve_ = ToneCurve::kReinhard;
  bool dual_ = false;
  bool hover_ = false;
  QPointF hover_pos_;

  BrushBar* brush_bar_ = nullptr;
  ImageView* canvas_ = nullptr;
  ImageView* relit_view_ = nullptr;
  DisplayBar* display_bar_ = nullptr;

  LatestSlot<RelitFrame> frame_slot_;
  std::unique_ptr<RelightRenderer> renderer_;  // last: stopped first
};

}  // namespace sp::ui

#pragma once

#include <QString>
#include <vector>

#include "core/tensor/image.h"

namespace sp::ui {

// What the projector shows while the camera runs live (focusing, aiming, setting exposure).
enum class PreviewPatternKind {
  kFloodlit,      // every pixel at full drive
  kBar,           // a vertical bar (the relit error's bar pattern)
  kBlocks,        // random blocks (the relit error's)
  kCheckerboard,  // cells of an eighth of the shorter side
  kFocusTarget,   // a Siemens star in the middle, a one-pixel frame and a centre cross
  kGrayCode,      // the stripes of one Gray-code bit (vertical stripes), as a calibration shows
  kPainted,       // the relighting view's painted pattern, over the rays
};

struct PreviewPatternChoice {
  PreviewPatternKind kind = PreviewPatternKind::kFloodlit;
  int gray_bit = 0;  // kGrayCode: the bit, 0 the coarsest (one stripe per half)
};

// The kinds, in the order the preview lists them, with their names.
std::vector<PreviewPatternKind> PreviewPatternKinds();
QString PreviewPatternName(PreviewPatternKind kind);

// Bits of a Gray code over `width` pixels at one-pixel stripes (the finest bit is
// GrayCodeBits(width) - 1).
int GrayCodeBits(int width);

// The pattern at width x height pixels (rows y * width + x, 1 column, values 0 or 1, or the
// painted pattern's values). A painted pattern covers the top-left painted_width x
// painted_height pixels (ray (x, y) is pixel (x, y) of an uncalibrated rig), black around it;
// the floodlit pattern replaces it when there is none or it does not fit. A Gray-code bit
// beyond the finest is the finest.
core::Image PreviewPattern(const PreviewPatternChoice& choice, int width, int height,
                           const core::Image* painted = nullptr, int painted_width = 0,
                           int painted_height = 0);

}  // namespace sp::ui

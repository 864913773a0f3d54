#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "core/tensor/ray_space.h"

namespace sp::core {

// An image over the whole ray space or over one block: one row per pixel in row-major order
// (ray index y * width + x), one column per colour channel, linear values in units of T.
using Image = Eigen::MatrixXd;

// The pixels of `block` taken from an image over the whole W-wide ray space.
Image CropToBlock(const Image& full, int width, const Block& block);

// The pixels of `inner` (which must lie inside `outer`) from an image over `outer`.
Image CropSubBlock(const Image& over_outer, const Block& outer, const Block& inner);

// Sum of an image over `outer` restricted to `inner`, per channel.
Eigen::RowVectorXd SumSubBlock(const Image& over_outer, const Block& outer, const Block& inner);

// True when every entry is finite; otherwise writes the first bad (row, channel) if asked.
bool AllFinite(const Image& image, int64_t* bad_row = nullptr, int* bad_channel = nullptr);
// Throws std::invalid_argument naming the first value outside [0, 1] (or NaN): a projector
// shows values in [0, 1] only.
void RequireProjectorRange(const Image& pattern);

// Summed-area table of a per-pixel mask over the ray image, answering "is any masked pixel
// inside this block?" in O(1). Used to prune rendering to the pixels that matter.
class Coverage {
 public:
  Coverage() = default;
  // mask: one byte per ray (row-major, width * height), non-zero where covered.
  Coverage(const uint8_t* mask, int width, int height);
  // Mask of the pixels where any channel of `image` (width * height rows) is non-zero.
  static Coverage NonZero(const Image& image, int width, int height);
  // Coverage that is true everywhere.
  static Coverage Everywhere(int width, int height);
  bool any(const Block& b) const;
  // True for Everywhere(): every pixel covered.
  bool everywhere() const { return everywhere_; }
  // Number of covered pixels in the block.
  int64_t count(const Block& b) const;

 private:
  int width_ = 0;
  int height_ = 0;
  bool everywhere_ = false;
  Eigen::Array<int64_t, Eigen::Dynamic, 1> table_;  // (width + 1) * (height + 1)
};

}  // namespace sp::core

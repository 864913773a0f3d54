#include "core/engine/measurement.h"

namespace sp::core {

Image Pattern::Rasterize(int width, int height) const {
  if (!is_blocks()) return image;
  Image p = Image::Zero(int64_t(width) * height, 1);
  for (const Block& b : lit)
    for (int yy = 0; yy < b.h; ++yy)
      p.block(int64_t(b.y + yy) * width + b.x, 0, b.w, 1).setOnes();
  return p;
}

Image Measurement::Exact(const Image&) const {
  throw std::logic_error("this measurement has no ground truth");
}

}  // namespace sp::core

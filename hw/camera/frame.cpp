#include "hw/camera/frame.h"

#include <algorithm>
#include <cmath>

namespace sp::hw {

int Frame::raw(int x, int y, int c) const {
  return int(std::lround(double(at(x, y, c)) * full_scale()));
}

core::Frame ToSensorFrame(const Frame& f, double exposure_us) {
  core::Frame out;
  out.exposure_us = f.exposure_us > 0 ? f.exposure_us : exposure_us;
  const int64_t n = int64_t(f.width) * f.height;
  const int cols = f.channels;
  const double full = f.full_scale();
  out.dn.resize(n, cols);
  for (int64_t r = 0; r < n; ++r)
    for (int c = 0; c < cols; ++c) {
      const double v = std::lround(double(f.pixels[size_t(r) * size_t(cols) + size_t(c)]) * full);
      out.dn(r, c) = uint16_t(std::clamp(v, 0.0, 65535.0));
    }
  return out;
}

}  // namespace sp::hw

#include "hw/projector/projector.h"

#include <cmath>
#include <stdexcept>

namespace sp::hw {

void Projector::ShowBlack(int timeout_ms) { Show(core::Image::Zero(pixels(), 1), timeout_ms); }

void Projector::ShowWhite(int timeout_ms) { Show(core::Image::Ones(pixels(), 1), timeout_ms); }

void CheckPattern(const core::Image& pattern, int width, int height, const std::string& who) {
  const int64_t n = int64_t(width) * height;
  if (pattern.rows() != n || (pattern.cols() != 1 && pattern.cols() != 3))
    throw std::invalid_argument(
        "a pattern for " + who + " must be " + std::to_string(n) + " pixels (" +
        std::to_string(width) + " x " + std::to_string(height) + ") x 1 or 3 channels, got " +
        std::to_string(pattern.rows()) + " x " + std::to_string(pattern.cols()));
  for (Eigen::Index c = 0; c < pattern.cols(); ++c)
    for (Eigen::Index r = 0; r < pattern.rows(); ++r) {
      const double v = pattern(r, c);
      if (!(v >= 0 && v <= 1))
        throw std::invalid_argument("pattern value at pixel " + std::to_string(r) + ", channel " +
                                    std::to_string(c) + " is " + std::to_string(v) + "; " + who +
                                    " shows values in [0, 1]");
    }
}

}  // namespace sp::hw

#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/image.h"

namespace sp::core {

// Phase-shifted sinusoids that refine a Gray-code correspondence below the code's cell: N
// shifts of a sinusoid of period P projector pixels along x, then N along y. A camera pixel's
// phase along an axis, atan2(sum_k I_k sin t_k, sum_k I_k cos t_k) with t_k = 2 pi k / N, is its
// projector position modulo P; the Gray code (exact to a cell) picks the period. The phase is
// insensitive to the pixel's offset and contrast (albedo, global light that a symmetric blur
// spreads) and, with N = 8, to the harmonics a projector's gamma adds up to the 6th.
//
//   PhaseShift phase(pw, ph, /*period_px=*/16, /*steps=*/8);
//   for (int k = 0; k < phase.patterns(); ++k) images.push_back(Capture(phase.Pattern(k)));
//   phase.Refine(images, min_amplitude, max_shift_px, valid, &decoded_x, &decoded_y);
//
// Immutable; pure functions.
class PhaseShift {
 public:
  // Throws std::invalid_argument for a projector below 1 x 1, a period below 2 pixels or fewer
  // than 3 steps.
  PhaseShift(int projector_width, int projector_height, double period_px, int steps);
  int patterns() const { return 2 * steps_; }
  double period_px() const { return period_; }
  // Projector image of pattern k (projector pixels x 1, drive levels in [0, 1]): pattern k < N
  // is 0.5 + 0.5 cos(2 pi (x + 0.5) / P - t_k), the others the same along y.
  Image Pattern(int k) const;

  // Refines coarse positions (one per camera pixel, projector pixel coordinates, valid[i] set)
  // from the camera images of the patterns (in order; camera pixels x channels, radiance; the
  // channels are averaged). A pixel's coordinate becomes the position of its phase nearest to
  // the coarse one when that is within `max_shift_px` of it and the sinusoid's amplitude there
  // is at least `min_amplitude` (radiance); otherwise it stays. Sets refined[i] (when not null)
  // for the pixels refined on both axes and returns their number. Throws std::invalid_argument
  // for a wrong count or mismatched sizes.
  int64_t Refine(const std::vector<Image>& images, double min_amplitude, double max_shift_px,
                 const std::vector<uint8_t>& valid, std::vector<float>* x, std::vector<float>* y,
                 std::vector<uint8_t>* refined = nullptr) const;

 private:
  int width_, height_;
  double period_;
  int steps_;
};

}  // namespace sp::core

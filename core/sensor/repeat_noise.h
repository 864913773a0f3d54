#pragma once

#include <cstdint>
#include <vector>

#include "core/sensor/hdr.h"

namespace sp::core {

// The noise of a camera whose noise model is not known, measured on every capture: each pattern
// is captured n times, and the spread of the n HDR images is the temporal noise.
//
//   std::vector<HdrImage> repeats = ...;          // n >= 2 captures of one pattern
//   RepeatNoise r = MeanOfRepeats(repeats, q);    // r.image: their mean, its measured variance
//
// A value's own sample variance over n = 4 repeats has 3 degrees of freedom: it is off by a
// factor of 3 or more for one value in 20, and its inverse, which the engine's tests weigh
// with, is biased 3x high. So the variances are pooled: the values are sorted by the variance
// the model gave them (MergeExposures' estimate, whatever model it used), cut into runs of
// about 128 degrees of freedom, and in each run the model is rescaled by the ratio of the
// measured to the modelled variance summed over the run. That holds whatever the model got
// wrong, as long as it orders the values by noise: a gain or read noise off by any factor, a
// screen grab that has no temporal noise at all. No model is trusted for the level of noise.
//
// The variance of the mean is the pooled variance over n, but never below `floor_variance`,
// the quantisation of one value (one DN step squared over 12, in radiance units; it does not
// average out when the repeats agree, as a screen grab's do). Values saturated in any repeat
// keep their flag and the model's variance of one image (a lower bound, value^2 in it).
struct RepeatNoise {
  HdrImage image;
  // The measured temporal variance and the model's, each summed over the unsaturated values:
  // their ratio says how far off the model was.
  double measured_sum = 0;
  double model_sum = 0;
  int64_t pooled = 0;  // unsaturated values pooled
};

// Throws std::invalid_argument for fewer than 2 images, images of different sizes, or a floor
// that is not finite and >= 0. Never returns NaN or Inf, nor a variance <= 0.
RepeatNoise MeanOfRepeats(const std::vector<HdrImage>& repeats, double floor_variance);

}  // namespace sp::core

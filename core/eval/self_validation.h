#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/engine/measurement.h"
#include "core/engine/light_classes.h"
#include "core/tensor/hierarchical_tensor.h"

namespace sp::core {

// Self-validation: after an acquisition, capture patterns the acquisition never used (points,
// lines, edges, block mosaics, smooth light), predict each from the tensor, and estimate the
// tensor's error from the difference. Works on any measurement, a real rig included: it needs
// only the captures and their noise variances.
struct ValidationOptions {
  int captures = 32;  // K validation patterns (0: none)
  // The classes the K patterns are drawn from, round robin. Point and line light are drawn by
  // brightness strata of the model's floodlit image (the brightest half of the rays, or of the
  // rows and columns, the next quarter, and so on down to the dimmest, two patterns each), and
  // each pattern is weighted by the share it stands for; the other classes uniformly.
  std::vector<LightClass> classes = {LightClass::kPoint, LightClass::kLine, LightClass::kPoint,
                                     LightClass::kEdge,  LightClass::kPoint, LightClass::kLine,
                                     LightClass::kBlock4, LightClass::kSmooth};
  // false: point and line light drawn uniformly at random, like the other classes (for
  // comparison: tests/bench/validation_bench).
  bool brightness_strata = true;
  uint64_t seed = 1988;  // differs from the evaluation probes' seed
  // First capture sequence number (Pattern::sequence) of the validation captures: after the
  // acquisition's own, so simulations draw fresh noise and a journal keeps the order.
  int64_t first_sequence = 0;
  // The noise check: the brightest validation pattern is captured a second time, and the two
  // captures' difference is held against the variance the measurement claims for them.
  bool noise_check = true;
  // The check calls the noise model wrong (and the tensor suspect) when the measured variance
  // is more than this factor above or below the claimed one (2x in standard deviation).
  double noise_check_factor = 4;
  // Checks the options against a ray space of `rays` rays; throws std::invalid_argument.
  void Check(int64_t rays) const;
};

// What the validation captures say about one class of light.
struct ClassEstimate {
  LightClass cls = LightClass::kFloodlit;
  int64_t captures = 0;  // validation patterns of this class that saw light (scored)
  // Patterns of this class whose light was within 3 sigma of the capture's noise: not scored, so
  // the estimate says nothing of such dim light (the truth, where known, counts it).
  int64_t below_noise = 0;
  // The share of the class's light those patterns stand for (point and line light are drawn by
  // brightness strata, so a below-noise pattern may stand for fewer rays than a scored one):
  // the part of the class the estimate does not cover.
  double unscored_share = 0;
  // Estimated relative error sqrt(mean over patterns of max(0, ||q - m||^2 - noise) / ||m||^2),
  // q the prediction, m the capture, noise the sum of the capture's variances. -1: no data.
  double estimate = -1;
  // An interval for the estimate (a bootstrap over the patterns within their strata, 5% and
  // 95%); -1 when a single pattern was scored.
  double low = -1;
  double high = -1;
  // The error a perfect tensor would show on these captures: sqrt(noise / ||m||^2), RMS.
  double noise_floor = -1;
  // The true class error from ground truth, where the measurement has it (-1 otherwise).
  double truth = -1;
};

// The validation of one tensor.
struct ValidationReport {
  int64_t captures = 0;    // validation captures taken (apart from the acquisition's own)
  double capture_s = 0;    // their simulated or real capture time
  std::vector<ClassEstimate> classes;  // one per class drawn, in class order
  // The headline estimate: the largest class estimate, with that class's interval and floor.
  double estimate = -1;
  double low = -1;
  double high = -1;
  double noise_floor = -1;
  double truth = -1;  // the true headline error over the same classes (ground truth), or -1
  // The noise check (ValidationOptions::noise_check): one more capture, apart from `captures`.
  // noise_ratio = sum over the lit pixel values (their mean at least 5% of the brightest, not
  // flagged saturated) of (a - b)^2 over the sum of (var_a + var_b): 1 when the claimed noise
  // is the real one; -1 when not checked (no check, or fewer than 16 lit pixel values). `suspect` is set when it
  // is off by more than the factor: the engine's tests, which rest on that noise, may have
  // accepted what they should not (or split what they need not), and the tensor is suspect.
  int64_t noise_check_captures = 0;
  int64_t noise_check_pixels = 0;  // pixel values it compared
  double noise_ratio = -1;
  // The repeat was identical to the first capture, bit for bit (a screen grab): the measurement
  // repeats exactly, and the check cannot test its claimed noise (noise_ratio stays -1).
  bool noise_check_identical = false;
  bool suspect = false;
  std::string suspect_reason;  // a sentence, empty unless suspect
  bool valid() const { return estimate >= 0; }
};

// One validation capture, as taken: the pattern, the capture and the tensor's prediction.
struct ValidationSample {
  ClassPattern probe;
  Capture capture;
  Image prediction;
  // The share of its class the pattern stands for, over the other drawn patterns of the class
  // (class estimates are the weighted RMS of the scored patterns' errors).
  double weight = 1;
};

// Captures `options.captures` validation patterns through `measurement`, predicts them from
// `tensor` and estimates the error per class. With `truth` (the tensor's error by class from
// ground truth, AcquisitionResult::error), each class's true error is set beside the estimate.
// `on_sample` (optional) receives every capture as it is taken (the GUI's validation view shows
// them). Throws MeasurementError when a capture fails or is not finite, and
// std::invalid_argument for bad options.
ValidationReport SelfValidate(Measurement& measurement, const HierarchicalTensor& tensor,
                              const ValidationOptions& options,
                              const ErrorByClass* truth = nullptr,
                              const std::function<void(const ValidationSample&)>& on_sample = {});
// The same for any model of T that renders a pattern (rays x 1) to its image (a low-rank model).
ValidationReport SelfValidate(Measurement& measurement,
                              const std::function<Image(const Image& pattern)>& render,
                              const ValidationOptions& options,
                              const ErrorByClass* truth = nullptr,
                              const std::function<void(const ValidationSample&)>& on_sample = {});

}  // namespace sp::core

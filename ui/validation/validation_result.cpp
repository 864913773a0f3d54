#include "ui/validation/validation_result.h"

#include <algorithm>
#include <cmath>

namespace sp::ui {

namespace {

// The prediction's error against the truth: relative RMS and RMS in units of T.
void Score(ValidationResult& r) {
  const double truth2 = r.truth.squaredNorm(), err2 = (r.prediction - r.truth).squaredNorm();
  r.relative_rms = truth2 > 0 ? std::sqrt(err2 / truth2) : 0;
  r.rms = std::sqrt(err2 / double(std::max<int64_t>(1, r.truth.size())));
}

}  // namespace

SampleScore ScoreValidationSample(const core::ValidationSample& s) {
  SampleScore score;
  const core::Image& m = s.capture.value;
  const core::Image& var = s.capture.variance;
  if (m.size() == 0 || m.rows() != s.prediction.rows() || m.cols() != s.prediction.cols() ||
      var.rows() != m.rows() || var.cols() != m.cols())
    return score;
  const double noise = var.sum();
  const double raw = (s.prediction - m).squaredNorm();
  const double energy = m.squaredNorm();
  score.raw = energy > 0 ? std::sqrt(raw / energy) : 0;
  const double signal = energy - noise;
  // The same test as core::SelfValidate: the light must stand 3 sigma of the energy clear.
  const double sigma_energy =
      std::sqrt(2 * var.array().square().sum() + 4 * (m.array().square() * var.array()).sum());
  if (!(signal > 3 * sigma_energy && signal > 0)) return score;
  score.scored = true;
  score.error = std::sqrt(std::max(0.0, raw - noise) / signal);
  score.noise_floor = std::sqrt(noise / signal);
  return score;
}

ValidationResult CaptureOnLab(const AcquisitionSource& source, core::Measurement& lab,
                              const core::HierarchicalTensor& tensor, const core::Image& pattern) {
  ValidationResult r;
  r.width = tensor.width();
  r.height = tensor.height();
  r.pattern = pattern;
  r.truth = source.Exact(pattern);
  r.prediction = tensor.Render(pattern);
  core::Pattern p = core::Pattern::Full(pattern);
  if (lab.wants_prediction()) p.predicted = r.prediction;
  const core::Capture c = lab.Acquire(p);
  r.capture = c.value;
  r.capture_s = c.simulated_s;
  Score(r);
  const double truth2 = r.truth.squaredNorm();
  r.capture_relative_rms = truth2 > 0 ? std::sqrt((r.capture - r.truth).squaredNorm() / truth2) : 0;
  return r;
}

ValidationResult CaptureOnRig(core::Measurement& rig, const core::HierarchicalTensor& tensor,
                              const core::Image& pattern) {
  ValidationResult r;
  r.width = tensor.width();
  r.height = tensor.height();
  r.pattern = pattern;
  r.through_rig = true;
  r.prediction = tensor.Render(pattern);
  core::Pattern p = core::Pattern::Full(pattern);
  if (rig.wants_prediction()) p.predicted = r.prediction;
  const core::Capture c = rig.Acquire(p);
  r.truth = c.value;
  r.capture = c.value;
  r.capture_s = c.simulated_s;
  Score(r);
  return r;
}

ValidationResult RunSampleResult(const core::RunOutcome& run, int k, const SampleScore& score) {
  const core::ValidationSample& s = run.validation_samples[size_t(k)];
  ValidationResult r;
  r.width = run.width;
  r.height = run.height;
  r.pattern = s.probe.Rasterize(r.width, r.height);
  r.truth = s.capture.value;
  r.capture = s.capture.value;
  r.prediction = s.prediction;
  r.capture_s = s.capture.simulated_s;
  r.run_sample = k;
  r.relative_rms = score.error;
  r.rms = std::sqrt((r.prediction - r.capture).squaredNorm() /
                    double(std::max<Eigen::Index>(1, r.capture.size())));
  return r;
}

}  // namespace sp::ui

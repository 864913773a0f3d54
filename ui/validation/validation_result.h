#pragma once

#include "core/run/run_controller.h"
#include "core/tensor/hierarchical_tensor.h"
#include "ui/session/acquisition_source.h"

namespace sp::ui {

// What a validation computed for one pattern.
struct ValidationResult {
  int width = 0;
  int height = 0;
  core::Image pattern;      // the pattern (rays x 1 or rays x 3)
  core::Image truth;        // the lab's noise-free T p
  core::Image capture;      // a noisy HDR capture of the same pattern through the virtual lab
  core::Image prediction;   // the tensor's relit image
  double relative_rms = 0;  // ||prediction - truth|| / ||truth||
  double capture_relative_rms = 0;  // ||capture - truth|| / ||truth||: the camera's own noise
  double rms = 0;                   // RMS of prediction - truth per pixel and channel, units of T
  double capture_s = 0;             // simulated time of the capture
  // True when the pattern went through the rig: `truth` is then the rig's capture (there is no
  // exact image), `capture` the same, and the errors are against it.
  bool through_rig = false;
  // One of the run's own validation captures (no new capture): `truth` and `capture` are that
  // capture, `relative_rms` the sample's error with the capture's noise removed
  // (ScoreValidationSample), -1 when the capture saw no light above the noise.
  int run_sample = -1;
};

// What one of a run's validation captures says, computed as core::SelfValidate does: with q the
// prediction, m the capture and noise the sum of its variances, the error
// sqrt(max(0, ||q - m||^2 - noise) / (||m||^2 - noise)) and the noise floor
// sqrt(noise / (||m||^2 - noise)); `scored` is false for a capture whose light does not stand
// 3 sigma clear of the noise (the report leaves it out; error and floor are then -1).
struct SampleScore {
  bool scored = false;
  double error = -1;
  double noise_floor = -1;
  double raw = 0;  // ||q - m|| / ||m||, noise included
};
SampleScore ScoreValidationSample(const core::ValidationSample& sample);

// The validation view's captures of one pattern, run on its worker thread (throwing what the
// source, the measurement or the tensor throws). Through the virtual lab: the source's exact
// image as truth, a noisy capture by `lab` (a measurement of its own, not the acquisition's) and
// the tensor's prediction, scored against the truth.
ValidationResult CaptureOnLab(const AcquisitionSource& source, core::Measurement& lab,
                              const core::HierarchicalTensor& tensor, const core::Image& pattern);
// Through a rig over hardware devices: its capture stands for the truth (there is no exact
// image of a real scene); through_rig is set.
ValidationResult CaptureOnRig(core::Measurement& rig, const core::HierarchicalTensor& tensor,
                              const core::Image& pattern);
// Validation capture `k` of a run as a result, taking no new capture: its pattern, the run's
// capture of it (as truth and capture), the run's prediction, and the error `score` gives it.
ValidationResult RunSampleResult(const core::RunOutcome& run, int k, const SampleScore& score);

}  // namespace sp::ui

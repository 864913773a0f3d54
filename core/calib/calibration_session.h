#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/calib/calibration.h"
#include "core/calib/calibration_steps.h"

namespace sp::core {

// Options of a whole calibration: the ray space wanted and every step's options.
struct CalibrationOptions {
  int ray_width = 0;  // the ray space, rays (required)
  int ray_height = 0;
  int views_x = 3;  // the mirror array (1 x 1: a plain coaxial rig)
  int views_y = 3;
  ExposureOptions exposure;
  NoiseOptions noise;
  AlignmentOptions alignment;
  CorrespondenceOptions correspondence;
  SegmentationOptions segmentation;
  SymmetryOptions symmetry;
  ResponseOptions response;
  // Throws std::invalid_argument naming the first bad field and its value.
  void Check() const;
};

// The calibration of one rig, step by step: each step runs when the ones it needs have run,
// may be redone (which discards the results of the steps that depend on it), and the
// calibration is assembled from the results.
//
//   CalibrationSession s(rig, options);
//   s.RunAll();                                  // or s.Run(CalibrationStep::kExposure), ...
//   if (s.AllPassed()) WriteCalibration("calib.json", s.Build());
//
// Not thread-safe: one thread at a time (the wizard runs steps on its worker thread and reads
// the results after the step has finished).
enum class CalibrationStep {
  kExposure,
  kNoise,
  kAlignment,
  kCorrespondence,
  kSegmentation,
  kRaySpace,
  kSymmetry,
  kResponse
};
constexpr int kCalibrationSteps = 8;

class CalibrationSession {
 public:
  // Throws std::invalid_argument for bad options. The rig must outlive the session.
  CalibrationSession(RawRig& rig, CalibrationOptions options);

  // A step's name ("Exposure and black level", ...) and what it needs run first.
  static std::string StepName(CalibrationStep step);
  // True when the steps `step` needs have results (it may run).
  bool Ready(CalibrationStep step) const;
  // Runs (or reruns) a step and returns its report. Throws std::logic_error when not Ready,
  // and passes on the rig's exceptions (the step then has no result).
  const StepReport& Run(CalibrationStep step);
  // Runs every step in order; returns false at the first step that fails or cannot run.
  bool RunAll();
  // The report of a step that has run, or null.
  const StepReport* report(CalibrationStep step) const;
  bool AllPassed() const;

  // The calibration from the results so far: needs exposure, segmentation and ray space (throws
  // std::logic_error otherwise); takes the camera's noise (when its step passed), the response
  // and the checks' figures when they ran.
  Calibration Build() const;

  // Replaces a view's outline (the user's correction) and discards the ray space and later.
  void AdjustView(int view, const std::array<Eigen::Vector2d, 4>& camera_quad);

  RawRig& rig() { return rig_; }
  const CalibrationOptions& options() const { return options_; }
  const std::optional<ExposureResult>& exposure() const { return exposure_; }
  const std::optional<NoiseResult>& noise() const { return noise_; }
  const std::optional<AlignmentResult>& alignment() const { return alignment_; }
  const std::optional<CorrespondenceResult>& correspondence() const { return correspondence_; }
  const std::optional<SegmentationResult>& segmentation() const { return segmentation_; }
  const std::optional<RaySpaceResult>& ray_space() const { return ray_space_; }
  const std::optional<SymmetryResult>& symmetry() const { return symmetry_; }
  const std::optional<ResponseResult>& response() const { return response_; }

 private:
  void Discard(CalibrationStep from_step);

  RawRig& rig_;
  CalibrationOptions options_;
  std::optional<ExposureResult> exposure_;
  std::optional<NoiseResult> noise_;
  std::optional<AlignmentResult> alignment_;
  std::optional<CorrespondenceResult> correspondence_;
  std::optional<SegmentationResult> segmentation_;
  std::optional<RaySpaceResult> ray_space_;
  std::optional<SymmetryResult> symmetry_;
  std::optional<ResponseResult> response_;
};

}  // namespace sp::core

#include "core/calib/calibration_session.h"

#include <stdexcept>

#include "core/base/check.h"
#include "core/calib/calibration_file.h"

namespace sp::core {

void CalibrationOptions::Check() const {
  CheckOption(views_x >= 1 && views_x <= 8, "views_x", "in 1..8", views_x);
  CheckOption(views_y >= 1 && views_y <= 8, "views_y", "in 1..8", views_y);
  CheckOption(ray_width >= views_x, "ray_width",
              "at least one ray per view (views_x = " + std::to_string(views_x) + ")", ray_width);
  CheckOption(ray_height >= views_y, "ray_height",
              "at least one ray per view (views_y = " + std::to_string(views_y) + ")", ray_height);
  CheckOption(exposure.target_fraction > 0.05 && exposure.target_fraction < 0.95,
              "exposure.target_fraction", "in (0.05, 0.95)", exposure.target_fraction);
  CheckOption(correspondence.stripe_px >= 1, "correspondence.stripe_px", ">= 1",
              correspondence.stripe_px);
  CheckOption(!(alignment.tolerance_px <= 0), "alignment.tolerance_px", "> 0",
              alignment.tolerance_px);
  CheckOption(symmetry.blocks_per_view >= 1, "symmetry.blocks_per_view", ">= 1",
              symmetry.blocks_per_view);
  CheckOption(response.levels >= 3, "response.levels", ">= 3", response.levels);
  CheckOption(noise.exposure_factor > 1.05 && noise.exposure_factor <= 4, "noise.exposure_factor",
              "in (1.05, 4]", noise.exposure_factor);
  CheckOption(noise.first_exposure_fraction > 0 && noise.first_exposure_fraction < 1,
              "noise.first_exposure_fraction", "in (0, 1)", noise.first_exposure_fraction);
  CheckOption(noise.min_fit_points >= 2, "noise.min_fit_points", ">= 2", noise.min_fit_points);
  CheckOption(noise.max_points >= noise.min_fit_points, "noise.max_points",
              "at least noise.min_fit_points (" + std::to_string(noise.min_fit_points) + ")",
              noise.max_points);
}

CalibrationSession::CalibrationSession(RawRig& rig, CalibrationOptions options)
    : rig_(rig), options_(std::move(options)) {
  options_.Check();
  options_.exposure.views_x = options_.views_x;
  options_.exposure.views_y = options_.views_y;
}

std::string CalibrationSession::StepName(CalibrationStep s) {
  switch (s) {
    case CalibrationStep::kExposure:
      return "Exposure and black level";
    case CalibrationStep::kNoise:
      return "Camera noise (photon transfer)";
    case CalibrationStep::kAlignment:
      return "Coaxial alignment";
    case CalibrationStep::kCorrespondence:
      return "Projector-camera correspondence";
    case CalibrationStep::kSegmentation:
      return "Segmentation of the views";
    case CalibrationStep::kRaySpace:
      return "Ray space";
    case CalibrationStep::kSymmetry:
      return "Symmetry check";
    case CalibrationStep::kResponse:
      return "Projector response";
  }
  return "?";
}

bool CalibrationSession::Ready(CalibrationStep s) const {
  switch (s) {
    case CalibrationStep::kExposure:
      return true;
    case CalibrationStep::kNoise:
    case CalibrationStep::kAlignment:
    case CalibrationStep::kCorrespondence:
    case CalibrationStep::kResponse:
      return exposure_.has_value();
    case CalibrationStep::kSegmentation:
      return exposure_ && correspondence_;
    case CalibrationStep::kRaySpace:
      return segmentation_.has_value();
    case CalibrationStep::kSymmetry:
      return ray_space_ && ray_space_->report.passed;
  }
  return false;
}

void CalibrationSession::Discard(CalibrationStep s) {
  switch (s) {
    case CalibrationStep::kExposure:
      noise_.reset();
      alignment_.reset();
      response_.reset();
      [[fallthrough]];
    case CalibrationStep::kAlignment:
      correspondence_.reset();
      [[fallthrough]];
    case CalibrationStep::kCorrespondence:
      segmentation_.reset();
      [[fallthrough]];
    case CalibrationStep::kSegmentation:
      ray_space_.reset();
      [[fallthrough]];
    case CalibrationStep::kRaySpace:
      symmetry_.reset();
      break;
    case CalibrationStep::kNoise:
    case CalibrationStep::kSymmetry:
    case CalibrationStep::kResponse:
      break;
  }
}

const StepReport& CalibrationSession::Run(CalibrationStep s) {
  if (!Ready(s))
    throw std::logic_error("calibration step '" + StepName(s) +
                           "' needs the steps before it to have run");
  Discard(s);
  switch (s) {
    case CalibrationStep::kExposure:
      exposure_.reset();
      exposure_ = RunExposureStep(rig_, options_.exposure);
      return exposure_->report;
    case CalibrationStep::kNoise:
      noise_.reset();
      noise_ = RunNoiseStep(rig_, *exposure_, options_.noise);
      return noise_->report;
    case CalibrationStep::kAlignment:
      alignment_.reset();
      alignment_ = RunAlignmentStep(rig_, *exposure_, options_.alignment);
      return alignment_->report;
    case CalibrationStep::kCorrespondence:
      correspondence_.reset();
      correspondence_ = RunCorrespondenceStep(rig_, *exposure_, alignment_ ? &*alignment_ : nullptr,
                                              options_.correspondence);
      return correspondence_->report;
    case CalibrationStep::kSegmentation: {
      segmentation_.reset();
      const RigIdentity id = rig_.identity();
      segmentation_ =
          RunSegmentationStep(*exposure_, *correspondence_, id.camera_width, id.camera_height,
                              options_.views_x * options_.views_y, options_.segmentation);
      return segmentation_->report;
    }
    case CalibrationStep::kRaySpace: {
      ray_space_.reset();
      RaySpaceOptions o;
      o.ray_width = options_.ray_width;
      o.ray_height = options_.ray_height;
      o.views_x = options_.views_x;
      o.views_y = options_.views_y;
      ray_space_ = RunRaySpaceStep(*segmentation_, rig_.identity(), o, rig_.truth());
      return ray_space_->report;
    }
    case CalibrationStep::kSymmetry:
    {
      symmetry_.reset();
      // The calibrated measurement drives projector pixels at fractional levels (its per-pixel
      // gains), so the check needs the projector's response: measured here when step 7 has not
      // run yet (it is not kept; step 7 measures it again).
      Calibration c = Build();
      if (!response_) c.response = RunResponseStep(rig_, *exposure_, options_.response).response;
      symmetry_ = RunSymmetryStep(rig_, c, options_.symmetry);
      return symmetry_->report;
    }
    case CalibrationStep::kResponse:
      response_.reset();
      response_ = RunResponseStep(rig_, *exposure_, options_.response);
      return response_->report;
  }
  throw std::logic_error("unknown calibration step");
}

bool CalibrationSession::RunAll() {
  for (int k = 0; k < kCalibrationSteps; ++k) {
    const CalibrationStep s = CalibrationStep(k);
    if (!Ready(s) || !Run(s).passed) return false;
  }
  return true;
}

const StepReport* CalibrationSession::report(CalibrationStep s) const {
  switch (s) {
    case CalibrationStep::kExposure:
      return exposure_ ? &exposure_->report : nullptr;
    case CalibrationStep::kNoise:
      return noise_ ? &noise_->report : nullptr;
    case CalibrationStep::kAlignment:
      return alignment_ ? &alignment_->report : nullptr;
    case CalibrationStep::kCorrespondence:
      return correspondence_ ? &correspondence_->report : nullptr;
    case CalibrationStep::kSegmentation:
      return segmentation_ ? &segmentation_->report : nullptr;
    case CalibrationStep::kRaySpace:
      return ray_space_ ? &ray_space_->report : nullptr;
    case CalibrationStep::kSymmetry:
      return symmetry_ ? &symmetry_->report : nullptr;
    case CalibrationStep::kResponse:
      return response_ ? &response_->report : nullptr;
  }
  return nullptr;
}

bool CalibrationSession::AllPassed() const {
  for (int k = 0; k < kCalibrationSteps; ++k) {
    const StepReport* r = report(CalibrationStep(k));
    if (!r || !r->passed) return false;
  }
  return true;
}

Calibration CalibrationSession::Build() const {
  if (!exposure_ || !segmentation_ || !ray_space_)
    throw std::logic_error("a calibration needs the exposure, segmentation and ray-space steps");
  Calibration c;
  c.created_utc = UtcNow();
  c.rig = rig_.identity();
  c.ray_width = options_.ray_width;
  c.ray_height = options_.ray_height;
  c.exposure_us = exposure_->exposure_us;
  c.dark_level_dn = exposure_->dark_level_dn;
  c.black_level = exposure_->black_level;
  if (response_) c.response = response_->response;
  if (noise_ && noise_->report.passed) c.noise = noise_->profile;
  c.views = ray_space_->views;
  if (alignment_) c.alignment_px = alignment_->misalignment_px;
  if (symmetry_) c.asymmetry = symmetry_->asymmetry;
  if (ray_space_->projector_error_px >= 0)
    c.mapping_error_px = std::max(ray_space_->projector_error_px, ray_space_->camera_error_px);
  return c;
}

void CalibrationSession::AdjustView(int view, const std::array<Eigen::Vector2d, 4>& quad) {
  if (!segmentation_)
    throw std::logic_error("no segmentation to adjust: run the segmentation step first");
  AdjustViewOutline(*segmentation_, view, quad);
  Discard(CalibrationStep::kSegmentation);
}

}  // namespace sp::core

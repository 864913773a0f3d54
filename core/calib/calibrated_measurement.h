#pragma once

#include <Eigen/SparseCore>
#include <cstdint>
#include <memory>
#include <string>

#include "core/calib/calibration.h"
#include "core/calib/raw_rig.h"
#include "core/engine/measurement.h"

namespace sp::core {

// An acquisition in ray space on a raw rig, through a calibration, whose ray-space transport is
// symmetric. The rays partition the projector pixels (each pixel belongs to the ray whose cell
// holds its centre, or whose outermost ray it touches when its centre falls less than half a
// pixel outside a tile; pixels outside every view stay black). A ray's footprint (the area of
// its pixels over the ray cells, E) is normalised: its pixels show the ray's value times
// k / footprint, k the smallest footprint, linearised by the measured gamma, so every ray emits
// the same light. The camera takes an HDR image (the exposures the engine's prediction needs,
// the full bracket without one; with the camera's noise in the calibration, its measured
// model converts the frames and gives their variance), the black-level frame is subtracted and the difference
// divided by (1 - black level), and each ray reads the image over its own footprint (the camera
// points that the homographies map onto its projector pixels), scaled by 1 / k: the measured
// transport is (E / k)^T T (E / k). The variance is carried along.
//   Calibration c = ReadCalibration("calib.json");
//   CalibratedMeasurement m(rig, c);                   // refuses a calibration of another rig
//   AcquisitionResult r = Acquire(m, {});
//
// When the rig knows its ground truth (the virtual lab), Exact() answers with what this
// measurement reads without noise (the rig's exact camera radiance through the same projector
// image and readout), so the engine's relit error is the acquisition's own; RaySpaceError() says
// how far that ray space is from the rig's ideal ray cells (the resampling between ray cells and
// device pixels, and any calibration error). Like the black-level frame, Exact()'s black image is
// taken once: the scene in front of the rig stays while the measurement lives. Called from the
// engine's thread.
class CalibratedMeasurement : public Measurement {
 public:
  // Throws CalibrationError when the calibration does not fit the rig (Calibration::CheckFits)
  // or is inconsistent. The rig must outlive the measurement.
  CalibratedMeasurement(RawRig& rig, Calibration calibration,
                        const std::string& source = "the calibration");

  int width() const override { return calibration_.ray_width; }
  int height() const override { return calibration_.ray_height; }
  int channels() const override { return rig_.identity().camera_channels; }
  Capture Acquire(const Pattern& pattern) override;
  bool wants_prediction() const override { return true; }
  bool has_ground_truth() const override;
  Image Exact(const Image& pattern) const override;
  int64_t exposures_taken() const override { return exposures_taken_; }
  // Simulated or device seconds of the pattern captures so far, without the black-level frames
  // that the first capture also carries (a journal's capture clock).
  double pattern_capture_s() const { return pattern_s_; }
  int64_t exposures_skipped() const override { return exposures_skipped_; }

  const Calibration& calibration() const { return calibration_; }
  // The relative RMS difference, on the relit test patterns (core/engine/relit_error.h), between
  // Exact() and the rig's ideal ray-space transport (RigTruth::ExactRays); -1 without ground
  // truth.
  double RaySpaceError() const;
  // The projector image that shows a ray pattern (rays x 1 or channels, linear, [0, 1]).
  Image ToProjector(const Image& pattern) const;
  // Rays x camera pixels: each ray's weights over the camera image.
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& readout() const { return readout_; }

 private:
  void TakeBlackFrame();

  // With a measured camera noise, the rig seen through it (every conversion from DN and every
  // variance then uses this camera's own gain, read noise and dark level).
  std::unique_ptr<RawRig> profiled_;
  RawRig& rig_;
  Calibration calibration_;
  RigIdentity identity_;
  std::vector<int64_t> ray_of_pixel_;  // per projector pixel, its ray or -1
  std::vector<double> gain_;           // per projector pixel, its linear gain in [0, 1]
  double level_ = 0;                   // the light every ray emits into ray space, k (rays)
  Eigen::SparseMatrix<double, Eigen::RowMajor> readout_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> readout_sq_;
  bool have_black_ = false;
  Image black_, black_var_;  // camera pixels x channels
  Image exact_black_;        // the rig's noise-free camera image of the black projector (truth)
  double black_s_ = 0;
  int64_t exposures_taken_ = 0;
  double pattern_s_ = 0;
  int64_t exposures_skipped_ = 0;
};

}  // namespace sp::core

#pragma once

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/calib/homography.h"
#include "core/calib/raw_rig.h"
#include "core/tensor/ray_space.h"

namespace sp::core {

// A calibration that cannot be used: a damaged or foreign file, another format version, or a
// rig it was not made for. The message says what and where, and what to do.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One view of the rig (one mirror of the array, or the whole frame of a plain coaxial rig): its
// tile of the ray space and where the tile lies on the projector and on the camera.
struct ViewCalibration {
  Block tile;            // rays
  Homography projector;  // tile-local ray coordinates -> projector pixel coordinates
  Homography camera;     // tile-local ray coordinates -> camera pixel coordinates
  std::array<Eigen::Vector2d, 4> camera_quad;  // the tile's corners on the camera (TL, TR, BR, BL)
  double fit_rms_px = 0;  // residual of the camera-to-projector fit, projector pixels
};

// The projector's radiometric response, measured: emitted(d) = black + (1 - black) r(d) with
// r(d) = d^gamma fitted to the samples.
struct ProjectorResponse {
  double gamma = 1;              // 1 until measured
  std::vector<double> drive;     // drive levels shown, [0, 1]
  std::vector<double> response;  // r(drive) measured (0 at 0, 1 at 1)
  double fit_rms = 0;            // RMS of measured - drive^gamma
  // The drive level that emits the linear intensity `linear` in [0, 1]: linear^(1 / gamma).
  double Linearise(double linear) const;
};

// One exposure of a photon transfer measurement (EMVA 1288): the camera looks at a flat field
// twice, and with the projector off twice. Means are over the measured pixels; a temporal
// variance is the mean over those pixels of (A - B)^2 / 2, so fixed-pattern noise (a pixel's
// own offset or response) cancels.
struct PhotonTransferPoint {
  double exposure_us = 0;
  double mean_dn = 0;      // flat field, DN, dark level included
  double variance_dn2 = 0; // flat field, temporal variance, DN^2
  double dark_mean_dn = 0;
  double dark_variance_dn2 = 0;
  double saturated_share = 0;  // of the flat field's samples at the ADC clip
  bool fitted = false;         // inside the linear range the gain was fitted on
};

// The camera's noise as measured by photon transfer: the variance of a signal S (DN above the
// dark level) is read_noise_dn^2 + S * gain_dn_per_e (shot noise, K in EMVA 1288's terms).
// `measured` is false until the noise step has run; an uncalibrated camera's model is nominal.
struct CameraNoiseProfile {
  bool measured = false;
  std::string camera;           // the camera it was measured on (RigIdentity::camera)
  int bits = 0;                 // ADC bits of the pixel format it was measured in
  // The pixel format and gain setting it was measured at (RigIdentity's); empty and -1 when the
  // rig did not know them (a simulated rig, or a file written before they were kept).
  std::string pixel_format;
  double camera_gain = -1;
  double gain_dn_per_e = 0;     // system gain K, DN per electron
  double read_noise_dn = 0;     // temporal dark noise less quantisation, DN
  double dark_level_dn = 0;     // mean dark level, DN
  double saturation_dn = 0;     // largest DN the flat field reached (the clip), DN
  double fit_nonlinearity = 0;  // largest deviation of a fitted point from the line beyond its
                                // noise (3 sigma), relative to the line
  std::vector<PhotonTransferPoint> points;
  double gain_e_per_dn() const { return gain_dn_per_e > 0 ? 1 / gain_dn_per_e : 0; }
  double read_noise_e() const { return gain_dn_per_e > 0 ? read_noise_dn / gain_dn_per_e : 0; }
  // The camera model with the measured gain, read noise, dark level and full well in place of
  // the nominal ones; the sensitivity is scaled with the gain, so that a DN stands for the same
  // radiance (photon transfer measures noise, not the radiometric scale). The bracket and
  // planning settings are kept.
  CameraModelOptions Apply(CameraModelOptions nominal) const;
  // How the settings of a camera now (`now`'s pixel format and gain) differ from those it was
  // measured at: "at gain 2, and its gain is now 4"; empty when they agree or are not known.
  std::string SettingsDiffer(const RigIdentity& now) const;
};

// Everything an acquisition needs to run in ray space on a raw rig, and what it was measured
// with. Plain value; the file format is in calibration_file.h.
struct Calibration {
  // The file format version this build writes. Version 1 files (without the camera's noise)
  // are read too.
  static constexpr int kVersion = 2;
  int version = kVersion;
  std::string created_utc;  // ISO 8601, e.g. 2026-12-13T07:14:21Z
  RigIdentity rig;          // the devices it was made for
  int ray_width = 0;        // the ray space, rays
  int ray_height = 0;
  double exposure_us = 0;    // calibration exposure (white at ~60% of the range)
  double dark_level_dn = 0;  // camera dark level measured with the projector off, DN
  double black_level = 0;    // projector black level, fraction of white
  ProjectorResponse response;
  CameraNoiseProfile noise;  // the camera's noise (photon transfer), when measured
  std::vector<ViewCalibration> views;
  // Figures of the checks, for the record (negative: not measured).
  double alignment_px = -1;      // coaxial misalignment found by the dot test, camera pixels
  double asymmetry = -1;         // asymmetry residual of the symmetry check
  double mapping_error_px = -1;  // against ground truth, when the rig had one

  int64_t rays() const { return int64_t(ray_width) * ray_height; }
  // Throws CalibrationError, saying what does not fit, unless this calibration is usable on a
  // rig with this identity: same camera, same projector, same resolutions and channel count.
  // `source` names the calibration in the message (a file name).
  void CheckFits(const RigIdentity& rig, const std::string& source) const;
  // Throws CalibrationError unless the views are consistent: tiles inside the ray space and
  // disjoint, homographies valid, every ray's projector and camera positions inside the frames.
  void CheckConsistent(const std::string& source) const;
  // The view whose tile holds ray (x, y), or -1.
  int ViewOf(int x, int y) const;
};

// Per-ray positions from a calibration: for every ray, the projector and camera coordinates of
// its centre (NaN-free: rays outside every tile get -1 and view -1).
struct RayMaps {
  int width = 0;
  int height = 0;
  std::vector<float> projector_x, projector_y, camera_x, camera_y;
  std::vector<int> view;
};
RayMaps BuildRayMaps(const Calibration& c);

}  // namespace sp::core

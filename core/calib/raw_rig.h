#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "core/calib/homography.h"
#include "core/sensor/camera_model.h"
#include "core/sensor/hdr.h"
#include "core/tensor/image.h"
#include "core/tensor/ray_space.h"

namespace sp::core {

// Who the devices of a rig are, as a calibration records them: a calibration made for other
// devices (another camera, another resolution) does not fit.
struct RigIdentity {
  std::string camera;     // camera model and serial number
  std::string projector;  // projector model (or screen) and serial number
  int camera_width = 0;   // camera image, pixels
  int camera_height = 0;
  int camera_channels = 0;  // 1 (monochrome) or 3 (colour)
  int projector_width = 0;  // projector image, pixels
  int projector_height = 0;
  // The camera settings its noise depends on: the pixel format ("Mono12") and the gain setting,
  // as the camera reports them; empty and -1 when the rig does not know them (a simulated rig).
  std::string pixel_format;
  double camera_gain = -1;
};

// What a simulated rig knows about itself, so that calibration can be scored against it. Real
// rigs have none. Immutable; thread-safe.
class RigTruth {
 public:
  virtual ~RigTruth() = default;
  // The ray space the rig simulates and its view tiles (3 x 3 for the mirror array).
  virtual int ray_width() const = 0;
  virtual int ray_height() const = 0;
  virtual int views() const = 0;
  virtual Block tile(int view) const = 0;
  // Tile-local ray coordinates (ray (i, j) of the tile covers [i, i+1) x [j, j+1)) to projector
  // and to camera pixel coordinates (same convention), for view `view`.
  virtual Homography projector_map(int view) const = 0;
  virtual Homography camera_map(int view) const = 0;
  // The projector's exponent (emitted = black + (1 - black) drive^gamma) and black level.
  virtual double gamma() const = 0;
  virtual double black_level() const = 0;
  // The camera's offset from its nominal coaxial position, camera pixels.
  virtual Eigen::Vector2d misalignment_px() const = 0;
  // The exact, noise-free transport of the rig in its ray space, as a perfectly calibrated
  // measurement sees it (black level removed): pattern rays x 1 or x channels, values in
  // [0, 1]; returns rays x channels.
  virtual Image ExactRays(const Image& pattern) const = 0;
  // The exact, noise-free camera radiance (camera pixels x channels, units of T) that the
  // projector image `drive` (as RawRig::Show takes it) makes, lamp on, without showing it: what
  // a perfect camera would record through the real optics. Throws std::invalid_argument for a
  // drive that does not fit the projector.
  virtual Image CameraRadiance(const Image& drive) const = 0;
};

// A projector and a camera seen as raw devices, before calibration: the projector shows an
// image of its own pixels, the camera returns raw frames. The calibration steps drive it; a
// calibrated measurement (calibrated_measurement.h) turns it into the ray space.
//
//   rig.Show(Image::Ones(pw * ph, 1));       // projector all white
//   Frame f = rig.Expose(10000);             // one 10 ms raw frame (DN)
//
// Called from one thread at a time.
class RawRig {
 public:
  virtual ~RawRig() = default;
  virtual RigIdentity identity() const = 0;
  // The camera's noise model and HDR bracket (its dark level, gain and sensitivity convert DN
  // to radiance).
  virtual const CameraModelOptions& camera_model() const = 0;
  // Shows a projector image: projector pixels (row-major) x 1 (white) or x 3 channels, drive
  // levels in [0, 1]. Throws std::invalid_argument for a wrong size or a value outside [0, 1].
  virtual void Show(const Image& drive) = 0;
  // Switches the projector's lamp on or off (off: no light at all, not even its black level).
  virtual void SetProjectorOn(bool on) = 0;
  // False when the lamp cannot be switched off (SetProjectorOn(false) then shows black): the
  // projector's black level cannot be told from the camera's dark.
  virtual bool projector_switchable() const { return true; }
  // One raw camera frame of `exposure_us` microseconds (rows = camera pixels, cols = channels).
  virtual Frame Expose(double exposure_us) = 0;
  // Time spent on the devices so far (simulated or real), seconds.
  virtual double elapsed_s() const = 0;
  // The ground truth of a simulated rig, or null.
  virtual const RigTruth* truth() const { return nullptr; }
};

// A raw rig seen with another camera model (the camera's measured noise in place of the
// nominal figures, CameraNoiseProfile::Apply); everything else is the rig's own. The rig must
// outlive it.
class ModelledRawRig : public RawRig {
 public:
  ModelledRawRig(RawRig& rig, CameraModelOptions model) : rig_(rig), model_(std::move(model)) {}
  RigIdentity identity() const override { return rig_.identity(); }
  const CameraModelOptions& camera_model() const override { return model_; }
  void Show(const Image& drive) override { rig_.Show(drive); }
  void SetProjectorOn(bool on) override { rig_.SetProjectorOn(on); }
  bool projector_switchable() const override { return rig_.projector_switchable(); }
  Frame Expose(double exposure_us) override { return rig_.Expose(exposure_us); }
  double elapsed_s() const override { return rig_.elapsed_s(); }
  const RigTruth* truth() const override { return rig_.truth(); }

 private:
  RawRig& rig_;
  CameraModelOptions model_;
};

// A camera image in radiance (units of T), its noise variance and how many values saturated.
struct RawImage {
  Image value;     // camera pixels x channels
  Image variance;  // same shape, >= 0
  int64_t saturated = 0;
  double exposure_us = 0;
};

// One exposure of the rig's camera converted to radiance with the dark level `dark_dn` (the
// model's when negative). Saturated values are kept at their clip level and counted.
RawImage CaptureRaw(RawRig& rig, double exposure_us, double dark_dn = -1);

// An HDR image of the rig's camera: the planned exposures, shorter ones while the shortest is
// brighter than planned (NeedsShorterExposure), merged by MergeExposures. `simulated_s` gets the
// camera model's time of the exposures taken (HdrSeconds), `exposures` their number.
HdrImage CaptureRawHdr(RawRig& rig, const ExposurePlan& plan, double* simulated_s = nullptr,
                       int* exposures = nullptr);

}  // namespace sp::core

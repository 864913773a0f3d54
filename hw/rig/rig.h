#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/engine/measurement.h"
#include "core/sensor/camera_model.h"
#include "core/sensor/hdr.h"
#include "hw/camera/camera.h"
#include "hw/projector/projector.h"
#include "hw/rig/pixel_map.h"

namespace sp::hw {

// Options of a projector-camera rig.
struct RigOptions {
  // The camera's noise model (bits, conversion gain, read noise, dark level, full well,
  // sensitivity), its HDR bracket (base exposure, stops, count) and the merge and planning
  // settings: core's camera model, the same as the virtual lab's. `bits` must be the pixel
  // format's; `bayer` is ignored (the pixel format says); `projector_black_level` (b) is the
  // light the projector leaks for black, as a fraction of white: captures are divided by
  // (1 - b) so that they estimate T p (0 when unknown: T then carries the factor);
  // `black_frame_captures` HDR images are averaged into the black-level frame. Radiance is in
  // the units `sensitivity_e_per_unit_us` defines (calibrate it, or accept arbitrary units).
  core::CameraModelOptions camera;
  // Pixel format the rig sets on the camera and expects from it ("Mono12"); empty: whatever the
  // camera is set to when the rig takes it.
  std::string pixel_format;
  double gain = -1;             // camera gain the noise model is for, set by the rig; < 0: keep
  int frame_timeout_ms = 3000;  // longest wait for a frame beyond its exposure, milliseconds
  int show_timeout_ms = 3000;   // longest wait for the projector to present a pattern, ms
  // Frames dropped after each exposure change, for cameras that apply a new exposure one frame
  // late.
  int discard_frames_after_exposure_change = 0;
  // Paper section 5.3: "the final images are renormalized by forcing the captured images to sum
  // up to the floodlit image" (against the energy a Bayer demosaic loses or moves when a few
  // projector pixels light a few sensor pixels). By reciprocity 1^T T p = f^T p, f = T 1 the
  // floodlit image, so each capture is scaled, per channel, to make the sum of its pixels equal
  // the floodlit image summed under the pattern. Off by default; assumes a symmetric T. The
  // floodlit image is captured once (or taken from the engine's first, floodlit, pattern).
  bool renormalise_to_floodlit = false;
  // Renormalisation divides by a measured sum: it is skipped (scale 1) for a channel whose
  // capture sum or floodlit target is not this many standard deviations above zero.
  double renormalise_min_snr = 5;
  // The camera's noise measured on every capture instead of taken from `camera`'s model: each
  // pattern's HDR image (and each of the black-level frame's) is taken this many times, and
  // their mean is the capture, with the variance measured from their spread
  // (core::MeanOfRepeats; the model then only weighs the exposures of the merge). 0 or 1: the
  // model's variance. Costs this many times the exposures.
  int noise_repeats = 0;
  // Throws std::invalid_argument naming the bad field and its value.
  void Check() const;
};

// Counters of a rig, for reports and tests.
struct RigStats {
  int64_t captures = 0;             // pattern captures (Acquire calls that returned)
  int64_t exposures_taken = 0;      // exposures of the pattern captures
  int64_t exposures_skipped = 0;    // exposures of the full bracket the patterns did not need
  int64_t exposures_extended = 0;   // exposures added because an image was brighter than planned
  int64_t frames = 0;               // camera frames in total (black and floodlit frames too)
  int64_t saturated_values = 0;     // values saturated at every exposure (lower bounds), summed
  int64_t black_frames_taken = 0;   // times the black-level frame was (re)taken
  int64_t renormalised = 0;         // capture channels scaled by the floodlit renormalisation
  double last_renormalisation = 1;  // the last scale applied (1 if none)
  double device_s = 0;              // time spent on the devices (or simulated), seconds
  // With noise_repeats: the measured temporal variance and the model's, summed over every
  // capture's unsaturated values; their ratio says how far off the model is.
  double repeat_measured_variance = 0;
  double repeat_model_variance = 0;
};

// A projector and a camera behind the measurement interface the acquisition engine drives:
//
//   auto projector = std::make_shared<ScreenProjector>(popts);   // or a VirtualProjector
//   auto camera = std::shared_ptr<Camera>(OpenCamera("Basler-40012345"));
//   Rig rig(projector, camera, options);      // identity pixel map over the projector
//   core::AcquisitionResult r = core::Acquire(rig, {});   // on the engine's thread
//
// Acquire(pattern): the pattern (over the rays) is mapped to projector pixels and shown (Show
// waits until it is on screen plus settle_ms); the camera takes an HDR bracket of the
// exposures this pattern needs: core::PlanExposures on the engine's prediction
// (Pattern::predicted, with the black-level frame added), the full bracket without one, and
// shorter exposures added while the shortest taken is brighter than planned; the frames are
// merged by core::MergeExposures (linear, saturation-aware, per-pixel noise variance from the
// camera model) in the sensor's domain (a Bayer mosaic is merged, then demosaiced; with
// noise_repeats, that many HDR images are taken and averaged, their variance measured); the
// black-level frame (the HDR image of the all-black pattern, averaged, taken at the first
// Acquire and again after SetCamera/SetProjector) is subtracted and its variance added; the
// difference is divided by (1 - projector_black_level), mapped to the rays, and optionally
// renormalised to the floodlit image.
//
// Failures: a device that fails (camera unplugged, frame timeout, wrong pixel format, screen
// gone) throws DeviceError, a core::DeviceFault whose message names the device, what to do and
// (in brackets) the capture and step, and the capture counts as not taken. Reopen the device,
// hand it over with SetCamera / SetProjector, and call Acquire again: wrapped in a
// core::FaultTolerantMeasurement with a RigReconnector, that happens by itself while the
// acquisition waits.
//
// Called from one thread (the engine's); never from the GUI thread when the projector is a
// window (Show would wait for the thread it blocks).
class Rig : public core::Measurement {
 public:
  // Takes the devices and sets the camera up (pixel format, gain). Throws std::invalid_argument
  // for null devices, bad options, a map that does not fit, a bracket outside the camera's
  // exposure range, or a noise model whose bits differ from the pixel format's.
  Rig(std::shared_ptr<Projector> projector, std::shared_ptr<Camera> camera, RigOptions options,
      PixelMap map = PixelMap());

  int width() const override { return map_.width; }
  int height() const override { return map_.height; }
  int channels() const override { return channels_; }
  core::Capture Acquire(const core::Pattern& pattern) override;
  bool wants_prediction() const override { return true; }
  int64_t exposures_taken() const override { return stats_.exposures_taken; }
  int64_t exposures_skipped() const override { return stats_.exposures_skipped; }

  // Hand over a reopened device (same kind: the camera must deliver the same pixel format and
  // at least the mapped size). The black-level frame and the floodlit image are retaken at the
  // next Acquire, since a reconnected device may have changed. Same thread as Acquire.
  void SetCamera(std::shared_ptr<Camera> camera);
  void SetProjector(std::shared_ptr<Projector> projector);

  // The devices without the ray space, for calibration (DeviceRawRig): shows an image over the
  // projector's own pixels, and takes one camera frame in the sensor's domain (DN; a Bayer
  // mosaic stays one channel, see cfa()), each checked and failing as in Acquire (DeviceError
  // naming the device and the step). Same thread as Acquire.
  void ShowProjectorImage(const core::Image& image);
  core::Frame TakeSensorFrame(double exposure_us);
  Cfa cfa() const { return cfa_; }
  int camera_width() const { return camera_width_; }
  int camera_height() const { return camera_height_; }

  const RigOptions& options() const { return options_; }
  const PixelMap& map() const { return map_; }
  const RigStats& stats() const { return stats_; }
  const std::shared_ptr<Camera>& camera() const { return camera_; }
  const std::shared_ptr<Projector>& projector() const { return projector_; }
  // The black-level frame and its variance over the rays (empty before the first Acquire).
  const core::Image& black_frame() const { return black_rays_; }
  const core::Image& black_frame_variance() const { return black_rays_var_; }
  // The floodlit image over the rays, black removed (empty unless renormalisation took it).
  const core::Image& floodlit() const { return flood_; }

 private:
  struct Hdr;

  void SetUpCamera(Camera& camera);
  void ShowRays(const core::Image& pattern);
  core::Frame TakeFrame(double exposure_us);
  Hdr TakeHdr(const core::ExposurePlan& plan);
  // TakeHdr noise_repeats times (once without them), the mean with its measured variance.
  Hdr TakeMeasuredHdr(const core::ExposurePlan& plan, int repeats);
  // Black removed, demosaiced and mapped to the rays.
  void ToRays(const Hdr& hdr, core::Image* value, core::Image* variance) const;
  void TakeBlackFrame();
  void TakeFloodlit();
  core::ExposurePlan Plan(const core::Pattern& pattern, const core::Image& p) const;
  double Renormalise(const core::Image& p, core::Image* value, core::Image* variance);
  std::string Where() const;

  std::shared_ptr<Projector> projector_;
  std::shared_ptr<Camera> camera_;
  RigOptions options_;
  PixelMap map_;
  int channels_ = 1;
  PixelFormat format_ = PixelFormat::kUnknown;
  Cfa cfa_ = Cfa::kNone;
  int camera_width_ = 0;
  int camera_height_ = 0;
  bool simulated_ = false;

  bool have_black_ = false;
  core::Image black_;  // sensor domain: the black-level frame and its variance
  core::Image black_var_;
  core::Image black_rays_;  // over the rays, demosaiced: for planning and for callers
  core::Image black_rays_var_;
  bool have_flood_ = false;
  core::Image flood_;  // over the rays, black removed
  core::Image flood_var_;
  RigStats stats_;
  std::string step_;  // what the rig is doing, for error messages
};

}  // namespace sp::hw

#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "core/calib/raw_rig.h"
#include "hw/rig/rig_setup.h"

namespace sp::hw {

// Options of a device rig seen raw.
struct DeviceRawRigOptions {
  // Switches the projector's lamp off (false) or on (true) and returns when that is done: a
  // prompt to the user ("switch the projector off, or cap its lens"), or a command to the
  // projector. Called on the thread that drives the rig. Empty: the lamp cannot be switched,
  // "off" shows black, and the calibration's exposure step says that the projector's black
  // level was not measured (its black is then taken as the camera's dark).
  std::function<void(bool on)> switch_projector;
};

// A real camera and projector (or the hardware layer's virtual camera) as the calibration
// steps drive them (core::RawRig): projector images over the projector's own pixels, raw
// camera frames in DN. It is the rig of hw::OpenRig underneath, so the devices are set up and
// checked as for an acquisition (pixel format, gain, the bracket within the exposure range)
// and a device that fails throws the same DeviceError, naming it. The next call first gets
// the device back with the rig's RigReconnector (a lost camera reopened by its id, a lost
// screen once it is back, a camera in the wrong format set up again) and shows the current
// image again, so a calibration step redone after the fault continues on the same devices; it
// throws the reconnector's DeviceError while the device is not back.
//
//   hw::RigSetup setup;
//   setup.camera = "Basler-40012345";
//   setup.projector_screen = "HDMI-1";
//   auto rig = hw::OpenRawRig(setup, {});      // on the GUI thread (the projector window)
//   core::CalibrationSession s(*rig, options);  // steps on a worker thread
//
// Frames: a Bayer mosaic is demosaiced (bilinear, on the DN, rounded) to 3 channels; an exposure
// outside the camera's range is taken at the nearest end of it (the frame's exposure says so);
// a camera without exposure control (a screen grab) reports every frame at the bracket's base
// exposure, whatever was asked, so radiance stays consistent. elapsed_s is the camera model's time for
// a simulated camera and the wall-clock time spent on the devices otherwise. No ground truth.
// Called from one thread at a time, never the GUI thread when the projector is a window.
class DeviceRawRig : public core::RawRig {
 public:
  // Takes the opened rig. Throws std::invalid_argument when it has no rig.
  DeviceRawRig(OpenedRig opened, DeviceRawRigOptions options = {});

  // The devices, and the camera's pixel format and gain as it is set now.
  core::RigIdentity identity() const override;
  const core::CameraModelOptions& camera_model() const override;
  void Show(const core::Image& drive) override;
  void SetProjectorOn(bool on) override;
  bool projector_switchable() const override { return bool(options_.switch_projector); }
  core::Frame Expose(double exposure_us) override;
  double elapsed_s() const override { return elapsed_s_; }

  Rig& rig() { return *opened_.rig; }
  RigReconnector& reconnector() { return *opened_.reconnect; }
  // "camera 'X' (...), projector screen 1 'HDMI-1'"
  const std::string& label() const { return opened_.devices; }
  bool window_projector() const { return opened_.window_projector; }
  // How the rig knows its camera's noise (OpenedRig::noise), and whether that is the nominal
  // model: a calibration without the camera's noise then leaves it unknown.
  const std::string& noise() const { return opened_.noise; }
  bool noise_nominal() const { return opened_.noise_nominal; }
  // True when the camera renders rather than measures (elapsed_s is then simulated).
  bool simulated() const { return simulated_; }

 private:
  void ShowNow(const core::Image& drive);
  // Gets the devices back after a fault of an earlier call (see the class comment).
  void Recover();

  OpenedRig opened_;
  DeviceRawRigOptions options_;
  core::RigIdentity identity_;
  core::Image drive_;  // the image shown while the lamp is on
  bool on_ = true;
  bool fixed_exposure_ = false;
  bool simulated_ = false;
  double elapsed_s_ = 0;
  std::optional<core::DeviceFault> fault_;  // of an earlier call, not yet recovered from
};

// Opens the camera and the projector of `setup` (as OpenRig, the ray space left at its
// default) as a raw rig. Same threads and exceptions as OpenRig.
std::unique_ptr<DeviceRawRig> OpenRawRig(const RigSetup& setup, DeviceRawRigOptions options = {});

}  // namespace sp::hw

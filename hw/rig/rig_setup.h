#pragma once

#include <memory>
#include <string>

#include "core/calib/calibration.h"
#include "hw/camera/camera.h"
#include "hw/projector/projector.h"
#include "hw/rig/rig.h"
#include "hw/rig/rig_reconnector.h"

namespace sp::hw {

// A rig as a command line names it: a camera by id, the projector's screen, the ray space and
// the few camera settings that decide whether the rig can be set up at all.
struct RigSetup {
  // The camera, as OpenCamera takes it: a GenICam device id ("Basler-40012345", as
  // `arv-tool-0.8` or ListCameras reports it), an IP address, or "virtual:<scene>".
  std::string camera;
  // The projector's screen by index ("1") or name ("HDMI-1"); empty: the camera's own
  // simulated projector (a "virtual:<scene>" camera only).
  std::string projector_screen;
  double settle_ms = 100;  // projector settle delay after a pattern is presented, ms
  // Ray space: width x height rays over the top-left of the projector and of the camera image
  // (uncalibrated: ray (x, y) is projector pixel (x, y) and camera pixel (x, y)); 0: the
  // projector's size, clipped to the camera image's.
  int width = 0;
  int height = 0;
  // Pixel format to set ("Mono12"); empty: the camera's current one. The noise model's bits
  // follow it.
  std::string pixel_format;
  double base_exposure_us = 0;  // the HDR bracket's reference exposure, us; 0: the default
  int exposures = 0;            // exposures in the HDR bracket; 0: the default
  int frame_timeout_ms = 3000;  // longest wait for a frame beyond its exposure, ms
  // The camera's noise, on which every decision of the engine rests. A simulated camera
  // (virtual:<scene>) knows its own; a screen grab sees the patterns exactly (quantisation
  // only). Any other camera needs `noise` measured on it (a calibration's photon transfer, at
  // the bits of its pixel format), or `nominal_noise`, the expert's choice of the nominal model
  // (the virtual lab's sensor rescaled to the format's bits), which the label says. Without
  // either OpenRig refuses the camera, unless `require_known_noise` is false (the raw rig of a
  // calibration, whose noise step measures it). Or `noise_repeats` >= 2: the noise measured on
  // every capture from that many repeats of it (RigOptions::noise_repeats), whatever camera.
  core::CameraNoiseProfile noise;
  std::string noise_file;  // where `noise` was read from, for messages
  bool nominal_noise = false;
  bool require_known_noise = true;
  int noise_repeats = 0;
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// The devices and the rig of a RigSetup, and what reopens them after a fault.
struct OpenedRig {
  std::unique_ptr<Rig> rig;
  std::unique_ptr<RigReconnector> reconnect;
  std::string label;  // "camera 'X' (Aravis, Fake), projector screen 1 'HDMI-1', 64x64 rays"
  std::string devices;  // the label without the rays: "camera 'X' (...), projector screen ..."
  bool window_projector = false;  // true: Show() needs the GUI thread's event loop running
  // How the rig knows its camera's noise: "the simulated camera's own", "measured (FILE)", ...
  std::string noise;
  bool noise_nominal = false;  // the nominal model (unknown to be this camera's)
  std::string bracket_note;    // CameraNoise::bracket_note; also at the end of `label`
};

// How a rig knows its camera's noise: the model it measures with, where the model comes
// from ("the simulated camera's own", "a screen grab's (quantisation only)", "measured
// (FILE)", "nominal", "measured on every capture (N repeats)"), and whether the nominal model
// decides the noise (it does not when the repeats measure it: then it only weighs the merge).
struct CameraNoise {
  core::CameraModelOptions model;
  std::string source;
  bool nominal = false;
  // Set when the default HDR bracket was trimmed to the camera's exposure range: "HDR bracket
  // of 8 exposures, 39 .. 6.4e+05 us (the camera takes 10 .. 1e+06 us)".
  std::string bracket_note;
};
// The noise model of `camera` under `setup` (RigSetup::noise and the rules beside it), from the
// nominal one at the pixel format's bits. Throws std::invalid_argument when the camera's noise
// is unknown and neither nominal_noise nor !require_known_noise allows the nominal model, or
// when setup.noise was measured on another camera or at other bits; the message says what to do.
CameraNoise ResolveCameraNoise(Camera& camera, const RigSetup& setup,
                               const core::CameraModelOptions& nominal);

// The camera model a rig of `setup` measures `camera` with: the nominal sensor at the pixel
// format's bits (setup.pixel_format, else the camera's), the bracket of setup.base_exposure_us
// and setup.exposures (one exposure for a camera without exposure control), and the noise
// that ResolveCameraNoise finds. When setup.exposures is the default (0), the bracket drops the
// exposures that fall outside the camera's range, the shortest and the longest first, and says
// so in bracket_note; a bracket set explicitly is kept as set (the rig then refuses a camera it
// leaves). Throws std::invalid_argument for a pixel format hw does not
// convert, and what ResolveCameraNoise throws.
CameraNoise RigCameraModel(Camera& camera, const RigSetup& setup);

// Opens the camera and the projector of `setup` and sets up the rig. Call on the GUI thread
// of a QGuiApplication when a projector screen is named (the window is created there); destroy
// the result there too. Throws DeviceError when a device is not found (the message lists what
// is there), std::invalid_argument when the set-up does not fit the devices.
OpenedRig OpenRig(const RigSetup& setup);

}  // namespace sp::hw

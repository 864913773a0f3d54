#pragma once

#include <memory>
#include <string>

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
};

// Opens the camera and the projector of `setup` and sets up the rig. Call on the GUI thread
// of a QGuiApplication when a projector screen is named (the window is created there); destroy
// the result there too. Throws DeviceError when a device is not found (the message lists what
// is there), std::invalid_argument when the set-up does not fit the devices.
OpenedRig OpenRig(const RigSetup& setup);

}  // namespace sp::hw

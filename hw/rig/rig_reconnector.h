#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/engine/fault_error.h"
#include "hw/camera/camera.h"
#include "hw/projector/projector.h"
#include "hw/projector/screen_projector.h"
#include "hw/rig/rig.h"

namespace sp::hw {

// How a rig's devices are opened again after a fault.
struct RigReconnectOptions {
  // The camera's id for OpenCamera ("Aravis-Basler-40012345", an IP address, "screen:1"; a
  // screen grab is opened on the GUI thread); empty: the id the rig's camera reports.
  std::string camera_id;
  // Opens the camera instead of OpenCamera(camera_id), for set-up OpenCamera does not do (a
  // region of interest); throws DeviceError while the camera is not there. Optional.
  std::function<std::shared_ptr<Camera>()> open_camera;
  // The projector's screen, reopened by name or index when it reappears (ScreenProjector, on
  // the GUI thread); screen empty: the projector is not reopened by screen.
  ScreenProjectorOptions projector;
  // Opens the projector instead (any backend); throws DeviceError while it is not there.
  std::function<std::shared_ptr<Projector>()> open_projector;
  int gui_timeout_ms = 3000;  // longest wait for the GUI thread to open a window, ms
};

// Gets a rig's failed device back, as FaultTolerantMeasurement's reconnect callback:
//
//   RigReconnector reconnect(rig, {.camera_id = "Aravis-Fake-GV01"});
//   core::FaultTolerantMeasurement ft(rig, {}, {on_status, std::ref(reconnect)});
//
// For a fault of the camera (the fault's device is "camera '...'", or the camera reports it is
// no longer connected): when it is disconnected, the camera is opened again by its id and
// handed to the rig (Rig::SetCamera: pixel format and gain are set again, the black frame is
// retaken); when it is a configuration fault (a wrong pixel format), the rig sets the same
// camera up again. For the projector ("projector '...'" or "screen '...'", or not connected):
// it is reopened on its screen (by name or index, once the screen is back) and handed over.
// Timeouts reopen nothing: the capture is simply tried again. Throws DeviceError while the
// device is not back (its message says so). Runs on the engine's thread; the GUI thread's
// event loop must run when a screen projector is reopened. Projectors it replaced are kept
// until the reconnector is destroyed (a window projector must be destroyed on the GUI thread:
// destroy the reconnector there), and so are replaced screen grabs; other cameras it replaced
// are released on a thread of their own (a dead GigE camera takes seconds to let go), joined
// by the destructor.
class RigReconnector {
 public:
  RigReconnector(Rig& rig, RigReconnectOptions options);
  ~RigReconnector();
  RigReconnector(const RigReconnector&) = delete;
  RigReconnector& operator=(const RigReconnector&) = delete;

  void operator()(const core::DeviceFault& fault);

  int cameras_reopened() const { return cameras_reopened_; }
  int projectors_reopened() const { return projectors_reopened_; }

 private:
  Rig& rig_;
  RigReconnectOptions options_;
  std::vector<std::shared_ptr<Projector>> retired_;
  std::vector<std::shared_ptr<Camera>> retired_cameras_;  // screen grabs it replaced
  std::vector<std::thread> reapers_;                      // let go of the other cameras it replaced
  int cameras_reopened_ = 0;
  int projectors_reopened_ = 0;
};

}  // namespace sp::hw

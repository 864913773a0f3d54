#pragma once

#include <string>

#include "core/engine/fault_error.h"

namespace sp::hw {

// An expected device failure: camera unplugged or not answering, a frame that timed out, a
// projector screen gone, a wrong pixel format. The message is a sentence that names the
// device, says what happened and what to do; kind() says whether waiting for the device helps
// (kDisconnected: reopen it when it is back; kTimeout: try again; kConfiguration: a setting
// must be fixed first), device() is the device's name as the message starts with it
// ("camera 'Aravis-Fake-GV01'", "projector 'screen:1' ('HDMI-1')", "screen 'HDMI-1'"). It is
// a core::DeviceFault, so a device error thrown inside Rig::Acquire reaches the acquisition
// engine as a measurement failure that FaultTolerantMeasurement turns into a pause.
class DeviceError : public core::DeviceFault {
 public:
  DeviceError(core::FaultKind kind, std::string device, const std::string& message)
      : core::DeviceFault(kind, std::move(device), message) {}
};

}  // namespace sp::hw

#pragma once

#include <string>
#include <utility>

#include "core/engine/measurement.h"

namespace sp::core {

// What kind of device failure stopped a capture; it decides what waiting can do about it.
enum class FaultKind {
  // The device is gone or does not answer (camera unplugged or powered off, projector screen
  // removed): it is reopened once it is back.
  kDisconnected,
  // The device answers but did not deliver in time (a frame, a presented pattern): the capture
  // is tried again.
  kTimeout,
  // The device delivers, but not what the rig is set up for (a wrong pixel format or frame
  // size): someone has to fix the setting; the capture is tried again after that.
  kConfiguration,
};

// "disconnected", "timeout", "configuration".
inline std::string FaultKindName(FaultKind kind) {
  switch (kind) {
    case FaultKind::kDisconnected:
      return "disconnected";
    case FaultKind::kTimeout:
      return "timeout";
    case FaultKind::kConfiguration:
      return "configuration";
  }
  return "unknown";
}

// A device failed a capture in a way that may pass: the capture is not taken, nothing of the
// acquisition is lost, and the same capture can be tried again once the device is back or
// fixed (FaultTolerantMeasurement does). The message is a sentence naming the device, what
// happened and what to do; device() is that name as the message starts with it: "camera 'ID'"
// or "projector 'ID'" (so a reconnection knows which device to reopen).
class DeviceFault : public MeasurementError {
 public:
  DeviceFault(FaultKind kind, std::string device, const std::string& message)
      : MeasurementError(message), kind_(kind), device_(std::move(device)) {}
  FaultKind kind() const { return kind_; }
  const std::string& device() const { return device_; }

 private:
  FaultKind kind_;
  std::string device_;
};

// A capture that was waiting for a device was cancelled: the acquisition ends without it. The
// captures taken before are in the session journal when there is one.
class AcquisitionCancelled : public MeasurementError {
 public:
  using MeasurementError::MeasurementError;
};

}  // namespace sp::core

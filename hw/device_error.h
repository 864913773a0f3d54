#pragma once

#include <string>

#include "core/engine/measurement.h"

namespace sp::hw {

// An expected device failure (camera unplugged, frame timed out, projector screen gone, wrong
// pixel format): the message is a sentence that names the device, says what happened and what
// to do. It derives from core::MeasurementError, so a device error thrown inside Rig::Acquire
// reaches the acquisition engine (and the user) as a measurement failure.
class DeviceError : public core::MeasurementError {
 public:
  using core::MeasurementError::MeasurementError;
};

}  // namespace sp::hw

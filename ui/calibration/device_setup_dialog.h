#pragma once

#include <QWidget>

#include "core/calib/calibration_session.h"
#include "ui/devices/device_choice.h"

namespace sp::ui {

// The dialog before a calibration on chosen devices (OpenCalibrationWizard): what the devices'
// calibration is for, the views (the 3 x 3 mirror array or a plain coaxial rig) and the ray
// space's size (48 x 48 rays offered), and whether the exposure step is to prompt for the
// projector's lamp. Modal over `parent`. Sets the views and the ray space in `options` (the rest
// is left as it was; nothing is checked) and `prompt_projector_off`, or returns false, leaving
// both, when the dialog was cancelled.
//
//   core::CalibrationOptions o;
//   bool prompt = false;
//   if (AskDeviceCalibrationSetup(parent, choice, &o, &prompt)) ...
bool AskDeviceCalibrationSetup(QWidget* parent, const DeviceChoice& choice,
                               core::CalibrationOptions* options, bool* prompt_projector_off);

}  // namespace sp::ui

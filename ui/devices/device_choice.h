#pragma once

#include <QMetaType>
#include <QString>

namespace sp::ui {

// The devices an acquisition runs on, as chosen in the devices panel. A plain value.
struct DeviceChoice {
  // The virtual lab's own camera (and its projector): the scene of the acquisition form,
  // simulated without going through the hardware layer.
  static constexpr const char* kLabCamera = "lab";

  QString camera = QString::fromLatin1(kLabCamera);  // kLabCamera, or a hw::OpenCamera id
  QString screen = QStringLiteral("virtual");        // "virtual" or the projector's screen name
  // A calibration file (core/calib) of these devices: acquisitions on them run in its ray
  // space. Empty: uncalibrated (ray (x, y) is projector pixel (x, y) and camera pixel (x, y)).
  // On the virtual lab it is its mirror-array rig's, used for the lightfield-3x3 scene.
  QString calibration;
  // Uncalibrated hardware rigs: the camera's noise measured on every capture from this many
  // repeats of it (hw::RigSetup::noise_repeats); 0: the camera's known noise, or refused.
  int noise_repeats = 0;
  // Uncalibrated hardware rigs: the HDR bracket's base exposure, microseconds (hw::RigSetup::
  // base_exposure_us), as set in the live preview and checked by the set-up checklist; 0: the
  // rig's default. (A calibrated rig takes the calibration's exposure.)
  double exposure_us = 0;

  // True when acquisitions run on the virtual lab (no hardware layer involved).
  bool virtual_lab() const { return camera == QLatin1String(kLabCamera); }
  bool operator==(const DeviceChoice& o) const {
    return camera == o.camera && screen == o.screen && calibration == o.calibration &&
           noise_repeats == o.noise_repeats && exposure_us == o.exposure_us;
  }
  bool operator!=(const DeviceChoice& o) const { return !(*this == o); }
};

}  // namespace sp::ui

Q_DECLARE_METATYPE(sp::ui::DeviceChoice)

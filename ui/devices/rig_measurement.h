#pragma once

#include <functional>
#include <memory>
#include <string>

#include "core/calib/raw_rig.h"
#include "core/engine/fault_error.h"
#include "core/engine/measurement.h"
#include "ui/devices/device_choice.h"

namespace sp::ui {

// A measurement over the devices of the devices panel: the chosen camera and projector (a
// window on the chosen screen, or the hardware layer's virtual camera with its own simulated
// projector) behind a hw::Rig of width x height rays, set up by hw::OpenRig: uncalibrated (ray
// (x, y) is projector pixel (x, y) and camera pixel (x, y)), the nominal noise model at the
// camera's pixel format; with a calibration in `choice`, in its ray space (as
// OpenRigForAcquisition). The measurement owns the devices; destroy it on the GUI thread (a
// screen projector's window lives there). `label` is set to a line naming the devices.
//
//   std::string label;
//   std::unique_ptr<core::Measurement> rig = OpenRigMeasurement(choice, 64, 64, &label);
//
// Every function here takes a DeviceLease (device_lease.h) before it touches the devices and
// returns it once they are destroyed, so the live preview lets go of them meanwhile.
//
// GUI thread. Throws std::runtime_error with a sentence saying what is wrong and what to do
// (no hardware layer in this build, the virtual lab chosen, a camera or screen not found, a
// size that does not fit the devices).
std::unique_ptr<core::Measurement> OpenRigMeasurement(const DeviceChoice& choice, int width,
                                                      int height, std::string* label);

// A rig for an acquisition: the measurement (owning its devices) and what gets a device back
// after a device fault (hw::RigReconnector: reopens a lost camera by its id, a lost projector
// on its screen), as core::FaultCallbacks::reconnect. Destroy it on the GUI thread.
struct RigMeasurement {
  std::unique_ptr<core::Measurement> measurement;
  // Runs on the engine's thread; refers to `measurement`, which must outlive its use. Empty:
  // captures are just tried again.
  std::function<void(const core::DeviceFault&)> reconnect;
  std::string label;  // "rig: camera '...' ..., 64x64 rays"
};

// Opens the rig of `choice` at width x height rays as OpenRigMeasurement does, with its
// reconnector; with a calibration in `choice`, in the calibration's ray space instead (the
// devices seen raw, core::CalibratedMeasurement over them; the size is the calibration's, and a
// calibration of other devices is refused). The hardware layer's virtual camera is reopened
// over the same scene and its simulated projector. GUI thread; throws std::runtime_error as
// OpenRigMeasurement (a calibration that does not fit: its sentence).
RigMeasurement OpenRigForAcquisition(const DeviceChoice& choice, int width, int height);

// The devices of `choice` seen raw, for calibration (hw::DeviceRawRig): projector images over the
// projector's pixels, raw camera frames. `switch_projector` switches the lamp (see
// hw::DeviceRawRigOptions; empty: it cannot be, "off" shows black). `label` gets a line naming
// the devices. Destroy it on the GUI thread. GUI thread; throws std::runtime_error as
// OpenRigMeasurement.
std::shared_ptr<core::RawRig> OpenRawRigFor(const DeviceChoice& choice,
                                            std::function<void(bool on)> switch_projector,
                                            std::string* label);

// Opens the rig of a run: OpenRigForAcquisition, or another way to reach devices.
using RigOpener = std::function<RigMeasurement(const DeviceChoice& choice, int width, int height)>;

}  // namespace sp::ui

#include "ui/devices/rig_measurement.h"

#include <exception>
#include <stdexcept>
#include <utility>

#if defined(SP_UI_HAVE_HW)
#include <QFileInfo>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/engine/forwarding_measurement.h"
#include "hw/camera/virtual_camera.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/rig/rig_setup.h"
#include "ui/devices/device_lease.h"
#endif

namespace sp::ui {

#if defined(SP_UI_HAVE_HW)
namespace {

// Taken before the devices are opened, returned after they are destroyed: the live preview
// lets go of them meanwhile.
using Lease = std::shared_ptr<DeviceLease>;

// The rig, owning its devices (and what reopens them).
class OwnedRig : public core::ForwardingMeasurement {
 public:
  OwnedRig(hw::OpenedRig opened, Lease lease)
      : core::ForwardingMeasurement(*opened.rig), lease_(std::move(lease)), opened_(std::move(opened)) {}
  hw::RigReconnector& reconnector() { return *opened_.reconnect; }

 private:
  Lease lease_;  // first: returned last
  hw::OpenedRig opened_;
};

// The devices seen raw and a calibrated measurement over them, owned together.
class OwnedCalibratedRig : public core::ForwardingMeasurement {
 public:
  OwnedCalibratedRig(std::unique_ptr<hw::DeviceRawRig> raw,
                     std::unique_ptr<core::CalibratedMeasurement> m, Lease lease)
      : core::ForwardingMeasurement(*m),
        lease_(std::move(lease)),
        raw_(std::move(raw)),
        measurement_(std::move(m)) {}
  hw::RigReconnector& reconnector() { return raw_->reconnector(); }

 private:
  Lease lease_;  // first: returned last
  std::unique_ptr<hw::DeviceRawRig> raw_;  // outlives the measurement over it
  std::unique_ptr<core::CalibratedMeasurement> measurement_;
};

// A virtual camera renders its own simulated projector, the one the rig drives: opened again
// by its id it would come with a new projector the rig knows nothing of. Its replacement is a
// camera over the same scene and projector.
void ReopenVirtualCameraInPlace(hw::OpenedRig& opened) {
  std::shared_ptr<hw::Camera> camera = opened.rig->camera();
  auto* simulated = dynamic_cast<hw::VirtualCamera*>(camera.get());
  if (!simulated) return;
  // The scene, kept alive by the first camera (which owns it) for as long as replacements run.
  std::shared_ptr<const core::SceneTransport> scene(camera, &simulated->scene());
  std::shared_ptr<hw::VirtualProjector> projector = simulated->projector();
  const hw::VirtualCameraOptions options = simulated->options();
  hw::RigReconnectOptions reopen;
  reopen.camera_id = camera->info().id;
  reopen.open_camera = [scene, projector, options]() -> std::shared_ptr<hw::Camera> {
    return std::make_shared<hw::VirtualCamera>(scene, projector, options);
  };
  opened.reconnect.reset();
  opened.reconnect = std::make_unique<hw::RigReconnector>(*opened.rig, std::move(reopen));
}

// The set-up of `choice` at width x height rays (0 x 0: the devices' own size); `raw`: for a
// calibration, whose noise step measures the camera's noise (so an unmeasured camera is taken).
hw::RigSetup SetupFor(const DeviceChoice& choice, int width, int height, bool raw) {
  hw::RigSetup setup;
  setup.camera = choice.camera.toStdString();
  setup.width = width;
  setup.height = height;
  setup.require_known_noise = !raw;
  if (!raw && choice.calibration.isEmpty()) {
    setup.noise_repeats = choice.noise_repeats;
    setup.base_exposure_us = choice.exposure_us;
  }
  // The hardware layer's virtual camera renders its own simulated projector, which no screen
  // can replace; any other camera needs the screen its projector is connected to.
  const bool simulated = setup.camera == "virtual" || setup.camera.rfind("virtual:", 0) == 0;
  if (!simulated) {
    if (choice.screen == QLatin1String("virtual"))
      throw std::runtime_error("camera '" + setup.camera +
                               "' cannot see the virtual lab's projector: check the screen the "
                               "projector is connected to in the devices panel");
    setup.projector_screen = choice.screen.toStdString();
  }
  return setup;
}

// Runs `open`, turning what is not already a sentence for the user into one.
template <typename Open>
auto Opened(Open open) -> decltype(open()) {
  try {
    return open();
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("cannot set up the rig: ") + e.what());
  }
}

hw::OpenedRig OpenChosenRig(const DeviceChoice& choice, int width, int height, bool raw = false) {
  const hw::RigSetup setup = SetupFor(choice, width, height, raw);
  return Opened([&] { return hw::OpenRig(setup); });
}

// The devices of `choice` seen raw (the ray space left to a calibration).
std::unique_ptr<hw::DeviceRawRig> OpenChosenRawRig(const DeviceChoice& choice,
                                                   hw::DeviceRawRigOptions options) {
  hw::OpenedRig opened = OpenChosenRig(choice, 0, 0, true);
  ReopenVirtualCameraInPlace(opened);
  return std::make_unique<hw::DeviceRawRig>(std::move(opened), std::move(options));
}

RigMeasurement OpenCalibratedRig(const DeviceChoice& choice) {
  const std::string path = choice.calibration.toStdString();
  // Read first: a bad file is refused before the devices are touched.
  core::Calibration calibration = core::ReadCalibration(path);
  Lease lease = std::make_shared<DeviceLease>();
  std::unique_ptr<hw::DeviceRawRig> raw = OpenChosenRawRig(choice, {});
  if (!calibration.noise.measured && raw->noise_nominal())
    throw std::runtime_error(
        path + " holds no measurement of the camera's noise (made before the noise step), and "
               "every test of the acquisition rests on it: calibrate the rig again (the "
               "calibration wizard)");
  auto m = std::make_unique<core::CalibratedMeasurement>(*raw, std::move(calibration), path);
  RigMeasurement out;
  out.label = "rig: " + raw->label() + ", calibrated (" +
              QFileInfo(choice.calibration).fileName().toStdString() + ", " +
              std::to_string(m->width()) + "x" + std::to_string(m->height()) + " rays)";
  auto rig = std::make_unique<OwnedCalibratedRig>(std::move(raw), std::move(m), std::move(lease));
  hw::RigReconnector* reconnector = &rig->reconnector();
  out.reconnect = [reconnector](const core::DeviceFault& fault) { (*reconnector)(fault); };
  out.measurement = std::move(rig);
  return out;
}

}  // namespace
#endif

RigMeasurement OpenRigForAcquisition(const DeviceChoice& choice, int width, int height) {
  if (choice.virtual_lab())
    throw std::runtime_error(
        "the virtual lab's camera is chosen: acquisitions run on the virtual lab, not the rig");
#if defined(SP_UI_HAVE_HW)
  if (!choice.calibration.isEmpty()) return OpenCalibratedRig(choice);
  Lease lease = std::make_shared<DeviceLease>();
  hw::OpenedRig opened = OpenChosenRig(choice, width, height);
  ReopenVirtualCameraInPlace(opened);
  RigMeasurement out;
  out.label = "rig: " + opened.label + "; camera noise: " + opened.noise;
  auto rig = std::make_unique<OwnedRig>(std::move(opened), std::move(lease));
  hw::RigReconnector* reconnector = &rig->reconnector();
  out.reconnect = [reconnector](const core::DeviceFault& fault) { (*reconnector)(fault); };
  out.measurement = std::move(rig);
  return out;
#else
  (void)width;
  (void)height;
  throw std::runtime_error(
      "the hardware layer is not part of this build: acquisitions run on the virtual lab only");
#endif
}

std::shared_ptr<core::RawRig> OpenRawRigFor(const DeviceChoice& choice,
                                            std::function<void(bool on)> switch_projector,
                                            std::string* label) {
  if (choice.virtual_lab())
    throw std::runtime_error(
        "the virtual lab's camera is chosen: its calibration runs on the virtual lab's mirror "
        "array");
#if defined(SP_UI_HAVE_HW)
  hw::DeviceRawRigOptions o;
  o.switch_projector = std::move(switch_projector);
  Lease lease = std::make_shared<DeviceLease>();
  // The lease goes with the deleter: returned once the devices are destroyed.
  std::shared_ptr<hw::DeviceRawRig> rig(OpenChosenRawRig(choice, std::move(o)).release(),
                                        [lease](hw::DeviceRawRig* r) { delete r; });
  if (label) *label = rig->label();
  return rig;
#else
  (void)switch_projector;
  (void)label;
  throw std::runtime_error(
      "the hardware layer is not part of this build: calibration runs on the virtual lab only");
#endif
}

std::unique_ptr<core::Measurement> OpenRigMeasurement(const DeviceChoice& choice, int width,
                                                      int height, std::string* label) {
  if (choice.virtual_lab())
    throw std::runtime_error(
        "the virtual lab's camera is chosen: acquisitions run on the virtual lab, not the rig");
#if defined(SP_UI_HAVE_HW)
  if (!choice.calibration.isEmpty()) {
    RigMeasurement calibrated = OpenCalibratedRig(choice);
    if (label) *label = calibrated.label;
    return std::move(calibrated.measurement);
  }
  Lease lease = std::make_shared<DeviceLease>();
  hw::OpenedRig opened = OpenChosenRig(choice, width, height);
  if (label) *label = "rig: " + opened.label + "; camera noise: " + opened.noise;
  return std::make_unique<OwnedRig>(std::move(opened), std::move(lease));
#else
  (void)width;
  (void)height;
  (void)label;
  throw std::runtime_error(
      "the hardware layer is not part of this build: acquisitions run on the virtual lab only");
#endif
}

}  // namespace sp::ui

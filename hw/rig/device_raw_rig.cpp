#include "hw/rig/device_raw_rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "hw/camera/demosaic.h"

namespace sp::hw {

namespace {

class Stopwatch {
 public:
  Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_;
};

std::string Joined(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + " " + b;
}

}  // namespace

DeviceRawRig::DeviceRawRig(OpenedRig opened, DeviceRawRigOptions options)
    : opened_(std::move(opened)), options_(std::move(options)) {
  if (!opened_.rig) throw std::invalid_argument("DeviceRawRig needs an opened rig, got none");
  Rig& r = *opened_.rig;
  const CameraInfo camera = r.camera()->info();
  const ProjectorInfo projector = r.projector()->info();
  // What a calibration records to recognise the devices: model and serial number where the
  // device has them, its id otherwise.
  identity_.camera = CameraIdentity(camera);
  identity_.projector = Joined(projector.name, "(" + projector.id + ")");
  identity_.camera_width = r.camera_width();
  identity_.camera_height = r.camera_height();
  identity_.camera_channels = r.channels();
  identity_.projector_width = r.projector()->width();
  identity_.projector_height = r.projector()->height();
  const CameraCapabilities caps = r.camera()->capabilities();
  fixed_exposure_ = !caps.has_exposure;
  simulated_ = caps.simulated;
  drive_ = core::Image::Zero(r.projector()->pixels(), 1);
}

core::RigIdentity DeviceRawRig::identity() const {
  core::RigIdentity id = identity_;
  const Camera& camera = *opened_.rig->camera();
  id.pixel_format = PixelFormatName(camera.pixel_format());
  id.camera_gain = camera.gain();
  return id;
}

const core::CameraModelOptions& DeviceRawRig::camera_model() const {
  return opened_.rig->options().camera;
}

void DeviceRawRig::ShowNow(const core::Image& drive) {
  const Stopwatch watch;
  try {
    opened_.rig->ShowProjectorImage(drive);
  } catch (const DeviceError& e) {
    fault_ = e;
    throw;
  }
  if (!simulated_) elapsed_s_ += watch.seconds();
}

void DeviceRawRig::Recover() {
  if (!fault_) return;
  const Rig& r = *opened_.rig;
  // A fault the caller already recovered from (FaultTolerantMeasurement) needs nothing more.
  const bool lost = !r.camera()->connected() || !r.projector()->connected() ||
                    fault_->kind() == core::FaultKind::kConfiguration;
  if (lost && opened_.reconnect) (*opened_.reconnect)(*fault_);  // throws while not back
  fault_.reset();
  // The projector may be a new one: it shows what the old one showed.
  ShowNow(on_ || options_.switch_projector ? drive_ : core::Image::Zero(drive_.rows(), 1));
}

void DeviceRawRig::Show(const core::Image& drive) {
  CheckPattern(drive, identity_.projector_width, identity_.projector_height,
               "projector '" + opened_.rig->projector()->info().id + "'");
  Recover();
  drive_ = drive;
  if (on_ || options_.switch_projector) ShowNow(drive_);
}

void DeviceRawRig::SetProjectorOn(bool on) {
  if (on == on_) return;
  Recover();
  on_ = on;
  if (options_.switch_projector) {
    const Stopwatch watch;
    options_.switch_projector(on);
    if (!simulated_) elapsed_s_ += watch.seconds();
    return;
  }
  // No lamp switch: black stands for off, and the last image comes back with the lamp.
  ShowNow(on ? drive_ : core::Image::Zero(drive_.rows(), 1));
}

core::Frame DeviceRawRig::Expose(double exposure_us) {
  if (!(exposure_us > 0) || !std::isfinite(exposure_us))
    throw std::invalid_argument("DeviceRawRig::Expose: exposure must be a finite value > 0 us");
  const core::CameraModelOptions& o = camera_model();
  // Within what the camera can do: auto-exposure may ask for more (the frame says what it got).
  const CameraCapabilities caps = opened_.rig->camera()->capabilities();
  const double asked = fixed_exposure_ ? o.base_exposure_us
                                       : std::clamp(exposure_us, caps.exposure_min_us,
                                                    std::max(caps.exposure_min_us, caps.exposure_max_us));
  Recover();
  const Stopwatch watch;
  core::Frame f;
  try {
    f = opened_.rig->TakeSensorFrame(asked);
  } catch (const DeviceError& e) {
    fault_ = e;
    throw;
  }
  if (fixed_exposure_) f.exposure_us = o.base_exposure_us;
  elapsed_s_ += simulated_ ? o.HdrSeconds({f.exposure_us}) : watch.seconds();
  if (opened_.rig->cfa() == Cfa::kNone) return f;
  // A mosaic to RGB, on the DN: the calibration works on colour images.
  const int w = identity_.camera_width, h = identity_.camera_height;
  core::Image rgb;
  DemosaicImage(f.dn.cast<double>(), nullptr, w, h, opened_.rig->cfa(), &rgb, nullptr);
  core::Frame out;
  out.exposure_us = f.exposure_us;
  out.dn = rgb.array().round().max(0.0).min(65535.0).cast<uint16_t>().matrix();
  return out;
}

std::unique_ptr<DeviceRawRig> OpenRawRig(const RigSetup& setup, DeviceRawRigOptions options) {
  RigSetup devices = setup;
  devices.width = devices.height = 0;  // the ray space is the calibration's, not the rig's
  devices.require_known_noise = false;  // the calibration's noise step measures it
  return std::make_unique<DeviceRawRig>(OpenRig(devices), std::move(options));
}

}  // namespace sp::hw

#include "hw/rig/rig_setup.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/base/format.h"
#include "hw/camera/screen_grab_camera.h"
#include "hw/camera/virtual_camera.h"
#include "hw/projector/screen_projector.h"

namespace sp::hw {

void RigSetup::Check() const {
  if (camera.empty())
    throw std::invalid_argument("no camera given; name the camera by its id");
  if (width < 0 || height < 0 || (width == 0) != (height == 0))
    throw std::invalid_argument("the ray space " + std::to_string(width) + "x" +
                                std::to_string(height) +
                                " is not a size; give both, or neither for the projector's size");
  if (!(settle_ms >= 0) || !std::isfinite(settle_ms))
    throw std::invalid_argument("the projector settle delay must be a finite number of ms >= 0");
  if (!pixel_format.empty() && ParsePixelFormat(pixel_format) == PixelFormat::kUnknown)
    throw std::invalid_argument(
        "pixel format '" + pixel_format +
        "' is not one hw converts; supported: " + SupportedPixelFormatNames());
  if (!(base_exposure_us >= 0) || !std::isfinite(base_exposure_us))
    throw std::invalid_argument("the base exposure must be a finite value >= 0 us");
  if (exposures < 0 || exposures > 16)
    throw std::invalid_argument("the HDR bracket must have 1 to 16 exposures, got " +
                                std::to_string(exposures));
  if (frame_timeout_ms < 1) throw std::invalid_argument("the frame timeout must be at least 1 ms");
  if (noise_repeats == 1 || noise_repeats < 0 || noise_repeats > 64)
    throw std::invalid_argument("the noise from repeats takes 2 to 64 captures of each pattern, got " +
                                std::to_string(noise_repeats));
}

CameraNoise ResolveCameraNoise(Camera& camera, const RigSetup& setup,
                               const core::CameraModelOptions& nominal) {
  CameraNoise out;
  out.model = nominal;
  core::CameraModelOptions& m = out.model;
  const CameraInfo info = camera.info();
  if (auto* simulated = dynamic_cast<VirtualCamera*>(&camera)) {
    // The nominal model is the virtual camera's sensor; its gain divides electrons per DN.
    m.gain_e_per_dn /= simulated->gain();
    out.source = "the simulated camera's own";
  } else if (dynamic_cast<ScreenGrabCamera*>(&camera)) {
    // The grab reads what the screen shows: no photons, no read noise, only the rounding to
    // the format's levels (1/12 DN^2). Electrons per DN so many that shot noise vanishes, a
    // well beyond the top, and radiance in drive levels: the top of the range at the
    // bracket's exposure is 1 above black, so that T is the identity when the grab sees the
    // projector's screen pixel for pixel. (The nominal dark level stays, as an offset the black
    // frame, a grab of the black screen, removes.) What it grabs is a screen, whose black
    // leaks nothing.
    const double g = 1e6;
    m.gain_e_per_dn = g;
    m.sensitivity_e_per_unit_us = g * double(m.max_dn()) / m.base_exposure_us;
    m.projector_black_level = 0;
    m.read_noise_e = g * std::sqrt(1.0 / 12);
    m.full_well_e = g * double((1 << m.bits) + 16);
    m.clips = false;  // white (255) is what the screen shows, not a clip
    out.source = "a screen grab's (quantisation only)";
  } else if (setup.noise.measured) {
    const std::string who = CameraIdentity(info);
    if (setup.noise.camera != who)
      throw std::invalid_argument("camera '" + setup.camera + "': the noise in " + setup.noise_file +
                                  " was measured on the camera '" + setup.noise.camera +
                                  "', not on this one ('" + who +
                                  "'): calibrate this camera (symphoto-cli calibrate --camera " +
                                  setup.camera + ", its noise step)");
    if (setup.noise.bits != m.bits)
      throw std::invalid_argument("camera '" + setup.camera + "': the noise in " + setup.noise_file +
                                  " was measured at " + std::to_string(setup.noise.bits) +
                                  " bits, and its pixel format now has " + std::to_string(m.bits) +
                                  ": set the format it was measured in (--pixel-format), or "
                                  "calibrate again");
    core::RigIdentity now;
    now.pixel_format = PixelFormatName(setup.pixel_format.empty() ? camera.pixel_format()
                                                                  : ParsePixelFormat(setup.pixel_format));
    now.camera_gain = camera.gain();
    const std::string differs = setup.noise.SettingsDiffer(now);
    if (!differs.empty())
      throw std::invalid_argument("camera '" + setup.camera + "': the noise in " + setup.noise_file +
                                  " was measured " + differs + ": set it back, or calibrate again");
    m = setup.noise.Apply(m);
    out.source = "measured (" + setup.noise_file + ")";
  } else if (setup.nominal_noise || !setup.require_known_noise || setup.noise_repeats >= 2) {
    out.source = "nominal";
    out.nominal = true;
  } else {
    throw std::invalid_argument(
        "camera '" + setup.camera +
        "': its noise is not measured, and every test of the acquisition rests on it: calibrate "
        "it first (the calibration wizard, or symphoto-cli calibrate --camera " + setup.camera +
        " ...: its noise step measures it; then acquire through that calibration, or on the "
        "command line --camera-noise FILE for an uncalibrated rig), or on the command line give "
        "--nominal-noise to use the nominal model (a 12-bit machine-vision sensor's, rescaled to "
        "the pixel format's bits: the acquisition may then be wrong without saying so), or "
        "--noise-from-repeats N to measure it on every capture (N times the exposures)");
  }
  if (setup.noise_repeats >= 2) {
    // Measured on every capture: the model above only weighs the exposures of the merge.
    out.source = "measured on every capture (" + std::to_string(setup.noise_repeats) +
                 " repeats; merge weights from the model: " + out.source + ")";
    out.nominal = false;
  }
  return out;
}

CameraNoise RigCameraModel(Camera& camera, const RigSetup& setup) {
  const PixelFormat format =
      setup.pixel_format.empty() ? camera.pixel_format() : ParsePixelFormat(setup.pixel_format);
  if (format == PixelFormat::kUnknown)
    throw std::invalid_argument("camera '" + setup.camera +
                                "' is set to a pixel format hw does not convert; choose one of " +
                                SupportedPixelFormatNames());
  core::CameraModelOptions m;
  m.bits = PixelFormatBits(format);
  // The default sensor model is 12-bit: keep its range in electrons and its dark level as a
  // fraction of the range (the noise model is nominal until calibrated).
  m.dark_level_dn = std::ldexp(m.dark_level_dn, m.bits - 12);
  m.gain_e_per_dn = std::ldexp(m.gain_e_per_dn, 12 - m.bits);
  if (setup.base_exposure_us > 0) m.base_exposure_us = setup.base_exposure_us;
  if (setup.exposures > 0) {
    m.max_exposures = setup.exposures;
    m.exposures_above_base = std::min(m.exposures_above_base, setup.exposures - 1);
  }
  const CameraCapabilities caps = camera.capabilities();
  if (!caps.has_exposure) {
    m.max_exposures = 1;
    m.exposures_above_base = 0;
  }
  // The default bracket loses the exposures the camera cannot take (9.77 us, the shortest of
  // the default, is below the 10 us of many cameras); one set explicitly stays as it is.
  bool trimmed = false;
  if (caps.has_exposure && setup.exposures <= 0 && caps.exposure_max_us >= caps.exposure_min_us) {
    while (m.max_exposures > 1 && m.exposures_above_base < m.max_exposures - 1 &&
           m.exposure_us(m.max_exposures - 1) < caps.exposure_min_us) {
      --m.max_exposures;
      trimmed = true;
    }
    while (m.max_exposures > 1 && m.exposures_above_base > 0 && m.exposure_us(0) > caps.exposure_max_us) {
      --m.max_exposures;
      --m.exposures_above_base;
      trimmed = true;
    }
  }
  CameraNoise out = ResolveCameraNoise(camera, setup, m);
  if (trimmed)
    out.bracket_note = "HDR bracket of " + std::to_string(m.max_exposures) + " exposures, " +
                       core::ShortNumber(m.exposure_us(m.max_exposures - 1)) + " .. " +
                       core::ShortNumber(m.exposure_us(0)) + " us (the camera takes " +
                       core::ShortNumber(caps.exposure_min_us) + " .. " +
                       core::ShortNumber(caps.exposure_max_us) + " us)";
  return out;
}

OpenedRig OpenRig(const RigSetup& setup) {
  setup.Check();
  std::shared_ptr<Camera> camera(OpenCamera(setup.camera));
  OpenedRig out;
  std::shared_ptr<Projector> projector;
  std::string projector_name;
  if (!setup.projector_screen.empty()) {
    ScreenProjectorOptions po;
    po.screen = setup.projector_screen;
    po.settle_ms = setup.settle_ms;
    auto screen = OpenScreenProjector(po);
    projector_name = "projector screen " + std::to_string(screen->screen_index()) + " '" +
                     screen->screen_name() + "'";
    projector = std::move(screen);
    out.window_projector = true;
  } else if (auto* simulated = dynamic_cast<VirtualCamera*>(camera.get())) {
    // Set-up, not the capture loop: a virtual camera renders its own simulated projector.
    projector = simulated->projector();
    projector_name = "its simulated projector";
  } else {
    throw std::invalid_argument(
        "camera '" + setup.camera +
        "' needs a projector: name its screen (index or name; the screens are "
        "listed when the name is wrong)");
  }
  RigOptions ro;
  ro.pixel_format = setup.pixel_format;
  const PixelFormat format =
      setup.pixel_format.empty() ? camera->pixel_format() : ParsePixelFormat(setup.pixel_format);
  const CameraCapabilities caps = camera->capabilities();
  const CameraNoise noise = RigCameraModel(*camera, setup);
  ro.camera = noise.model;
  out.noise = noise.source;
  out.noise_nominal = noise.nominal;
  out.bracket_note = noise.bracket_note;
  ro.frame_timeout_ms = setup.frame_timeout_ms;
  ro.noise_repeats = setup.noise_repeats;
  const PixelMap map =
      setup.width > 0 ? PixelMap::Identity(setup.width, setup.height)
                      : PixelMap::Identity(std::min(projector->width(), caps.width),
                                           std::min(projector->height(), caps.height));
  out.rig = std::make_unique<Rig>(projector, camera, ro, map);
  RigReconnectOptions reopen;
  reopen.camera_id = setup.camera;
  if (out.window_projector) {
    reopen.projector.screen = setup.projector_screen;
    reopen.projector.settle_ms = setup.settle_ms;
  }
  out.reconnect = std::make_unique<RigReconnector>(*out.rig, reopen);
  const CameraInfo info = camera->info();
  out.devices = "camera '" + info.id + "' (" + info.vendor + " " + info.model + ", " +
                PixelFormatName(format) + "), " + projector_name;
  out.label = out.devices + ", " + std::to_string(out.rig->width()) + "x" +
              std::to_string(out.rig->height()) + " rays";
  if (!out.bracket_note.empty()) out.label += ", " + out.bracket_note;
  return out;
}

}  // namespace sp::hw

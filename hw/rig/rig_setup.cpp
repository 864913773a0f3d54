#include "hw/rig/rig_setup.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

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
  if (format == PixelFormat::kUnknown)
    throw std::invalid_argument("camera '" + setup.camera +
                                "' is set to a pixel format hw does not convert; choose one of " +
                                SupportedPixelFormatNames());
  ro.camera.bits = PixelFormatBits(format);
  // The default sensor model is 12-bit: keep its range in electrons and its dark level as a
  // fraction of the range (the noise model is nominal until calibrated).
  ro.camera.dark_level_dn = std::ldexp(ro.camera.dark_level_dn, ro.camera.bits - 12);
  ro.camera.gain_e_per_dn = std::ldexp(ro.camera.gain_e_per_dn, 12 - ro.camera.bits);
  if (setup.base_exposure_us > 0) ro.camera.base_exposure_us = setup.base_exposure_us;
  if (setup.exposures > 0) {
    ro.camera.max_exposures = setup.exposures;
    ro.camera.exposures_above_base = std::min(ro.camera.exposures_above_base, setup.exposures - 1);
  }
  const CameraCapabilities caps = camera->capabilities();
  if (!caps.has_exposure) {
    ro.camera.max_exposures = 1;
    ro.camera.exposures_above_base = 0;
  }
  ro.frame_timeout_ms = setup.frame_timeout_ms;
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
  return out;
}

}  // namespace sp::hw

#include "app/cli/rig_options.h"

#include <QApplication>

#include "app/cli/option_checks.h"

#include <cstdlib>
#include <stdexcept>

namespace sp::app {

void AddRigOptions(CLI::App* cmd, hw::RigSetup* setup, const std::string& what) {
  cmd->add_option("--camera", setup->camera,
                  what +
                      ": the camera's id (a GenICam device id as `arv-tool-0.8` lists it, an IP "
                      "address, or virtual:<scene>)");
  cmd->add_option("--projector-screen", setup->projector_screen,
                  "The projector's screen, by index (1) or name (HDMI-1); a wrong one lists the screens");
  cmd->add_option("--pixel-format", setup->pixel_format,
                  "Rig: pixel format to set on the camera (Mono8, Mono12, BayerRG12, ...; default: as set)");
  cmd->add_option("--exposure-us", setup->base_exposure_us,
                  "Rig: reference exposure of the HDR bracket, microseconds (default 10000)")
      ->check(kPositive);
  cmd->add_option("--exposures", setup->exposures,
                  "Rig: exposures in the HDR bracket, 2 stops apart (default 9, less those outside the "
                  "camera's exposure range; a bracket set here that leaves the range is refused)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--settle-ms", setup->settle_ms,
                  "Rig: projector settle delay after each pattern, ms (`symphoto-cli loopback` measures the "
                  "display path's)")
      ->check(kNonNegative)
      ->capture_default_str();
}

std::unique_ptr<QGuiApplication> GuiForProjector(const hw::RigSetup& setup) {
  if (setup.projector_screen.empty()) return nullptr;
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
    throw std::runtime_error("--projector-screen " + setup.projector_screen +
                             ": no display. The projector is a screen of this computer's desktop");
  static int argc = 1;
  static char name[] = "symphoto-cli";
  static char* argv[] = {name, nullptr};
  // A QApplication (a QGuiApplication with widgets): calibrate renders its photon transfer
  // curve with Qt Charts in the same process.
  return std::make_unique<QApplication>(argc, argv);
}

}  // namespace sp::app

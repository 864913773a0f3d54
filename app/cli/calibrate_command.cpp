// symphoto-cli calibrate: calibrates the virtual lab's mirror-array rig on its target, or the
// devices of a rig, and writes the calibration file; and the virtual lab's calibrated measurement
// that `acquire --calibration --scene lightfield-3x3` uses.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/rig_options.h"
#include "app/cli/scene_source.h"
#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "core/lab/mirror_rig.h"
#include "core/lab/scenes.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/screen/gui_thread.h"

namespace sp::app {

namespace {

constexpr const char* kMirrorScene = "lightfield-3x3";

struct CalibrateArgs {
  std::string scene = kMirrorScene;
  std::string size = "48x48";
  std::string views = "3x3";
  std::string out;
  double misalignment_x = 0;
  double misalignment_y = 0;
  uint64_t seed = 1;
  hw::RigSetup rig;  // --camera: calibrate these devices instead of the virtual lab's
  bool prompt_projector_off = false;
};

void RequireMirrorScene(const std::string& scene) {
  if (scene != kMirrorScene)
    throw std::runtime_error("--scene " + scene +
                             ": the virtual lab's mirror-array rig has 3x3 views, which only " +
                             std::string(kMirrorScene) + " lays out in its ray space");
}

core::MirrorRigOptions RigOptions(uint64_t seed) {
  core::MirrorRigOptions o;
  o.seed = seed;
  return o;
}

// Asks on the terminal for the projector's lamp to be switched (the exposure step's dark
// image), and waits for Enter.
void PromptProjector(bool on) {
  std::printf(on ? "switch the projector back on (or uncap its lens) and press Enter: "
                 : "switch the projector off (or cap its lens) and press Enter: ");
  std::fflush(stdout);
  for (int c = std::getchar(); c != '\n' && c != EOF; c = std::getchar()) {
  }
}

// Runs the steps in order, printing each, and writes the calibration.
void Calibrate(core::RawRig& rig, const core::CalibrationOptions& options, const std::string& out,
               bool simulated) {
  core::CalibrationSession session(rig, options);
  for (int k = 0; k < core::kCalibrationSteps; ++k) {
    const core::CalibrationStep step = core::CalibrationStep(k);
    const core::StepReport& r = session.Run(step);
    std::printf("%d. %s: %s: %s\n", k + 1, core::CalibrationSession::StepName(step).c_str(),
                r.passed ? "pass" : "FAIL", r.summary.c_str());
    std::fflush(stdout);
    if (!r.passed)
      throw std::runtime_error("calibration step " + std::to_string(k + 1) + " (" +
                               core::CalibrationSession::StepName(step) +
                               ") failed; nothing was written");
  }
  core::WriteCalibration(out, session.Build());
  std::printf("wrote %s (and its maps); %.1f s on the devices%s\n", out.c_str(), rig.elapsed_s(),
              simulated ? " (simulated)" : "");
}

void RunCalibrate(const CalibrateArgs& args) {
  CheckWritable(args.out, "--out");
  int w = 0, h = 0, vx = 0, vy = 0;
  ParseSize(args.size, &w, &h);
  ParseSize(args.views, &vx, &vy);
  if (vx > 8 || vy > 8) throw std::runtime_error("--views " + args.views + ": at most 8x8 views");
  if (w < 3 * vx || h < 3 * vy)
    throw std::runtime_error("--size " + args.size + ": " + args.views +
                             " views need at least 3x3 rays each");
  core::CalibrationOptions co;
  co.ray_width = w;
  co.ray_height = h;
  co.views_x = vx;
  co.views_y = vy;
  if (!args.rig.camera.empty()) {
    if (args.misalignment_x != 0 || args.misalignment_y != 0)
      throw std::runtime_error(
          "--misalignment-x/-y simulate the virtual lab's rig; a real rig's is measured");
    std::unique_ptr<QGuiApplication> gui = GuiForProjector(args.rig);
    hw::DeviceRawRigOptions ro;
    if (args.prompt_projector_off) ro.switch_projector = PromptProjector;
    std::unique_ptr<hw::DeviceRawRig> rig;
    try {
      rig = hw::OpenRawRig(args.rig, ro);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("cannot set up the rig: ") + e.what());
    }
    const core::RigIdentity id = rig->identity();
    std::printf("rig: %s; projector %dx%d, camera %dx%d; ray space %dx%d in %dx%d views\n",
                rig->label().c_str(), id.projector_width, id.projector_height, id.camera_width,
                id.camera_height, w, h, vx, vy);
    std::printf("place the calibration target (a white board filling every view) in front of the rig\n");
    auto run = [&] { Calibrate(*rig, co, args.out, rig->simulated()); };
    if (rig->window_projector())  // the projector's window lives on this thread
      hw::RunOffGuiThread(run);
    else
      run();
    return;
  }
  RequireMirrorScene(args.scene);
  if (vx != 3 || vy != 3)
    throw std::runtime_error("--views " + args.views + ": the virtual lab's mirror array has 3x3 views");
  core::MirrorRigOptions ro = RigOptions(args.seed);
  ro.misalignment_x_px = args.misalignment_x;
  ro.misalignment_y_px = args.misalignment_y;
  std::printf(
      "placing the calibration target (a white board filling the nine views) in front of the "
      "array\n");
  core::MirrorRig rig(core::MakeMirrorArrayTarget(w, h, 3), ro);
  const core::RigIdentity id = rig.identity();
  std::printf("rig: projector %dx%d, camera %dx%d (%s); ray space %dx%d in 3x3 views\n",
              id.projector_width, id.projector_height, id.camera_width, id.camera_height,
              id.camera.c_str(), w, h);
  Calibrate(rig, co, args.out, true);
}

}  // namespace

std::function<std::unique_ptr<core::Measurement>()> CalibratedMeasurementFactory(
    const SceneSpec& spec, const std::string& calibration, uint64_t seed) {
  RequireMirrorScene(spec.scene);
  // Read once, up front, so that a bad file is refused before any work.
  auto calib = std::make_shared<core::Calibration>(core::ReadCalibration(calibration));
  int w = calib->ray_width, h = calib->ray_height;
  if (!spec.size.empty()) ParseSize(spec.size, &w, &h);
  core::SceneOptions so;
  so.width = w;
  so.height = h;
  so.channels = spec.channels;
  std::shared_ptr<const core::SceneTransport> scene = core::MakeScene(spec.scene, so);
  // Throws when the calibration does not fit the rig.
  const double ray_space =
      core::CalibratedMirrorRig(scene, RigOptions(seed), *calib, calibration)
          .calibrated()
          .RaySpaceError();
  if (ray_space >= 0)
    std::printf(
        "calibrated ray space: %.2f%% from the virtual rig's ideal rays (resampling and mapping "
        "error); the relit error below is against what the calibrated rig reads without noise\n",
        100 * ray_space);
  return [scene, calib, calibration, seed]() -> std::unique_ptr<core::Measurement> {
    return std::make_unique<core::CalibratedMirrorRig>(scene, RigOptions(seed), *calib, calibration);
  };
}

void AddCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd =
      app.add_subcommand("calibrate",
                         "Calibrate a projector-camera rig (exposure, alignment, Gray code, views, "
                         "ray space, symmetry, gamma) on a white target and write the calibration "
                         "(JSON + EXR maps): the virtual lab's mirror-array rig, or the devices of "
                         "--camera");
  cmd->add_option("--scene", args->scene,
                  "Virtual lab: the scene the calibration is for (lightfield-3x3: 3x3 views)")
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Ray space size WxH (laid out in the views' tiles)")
      ->capture_default_str();
  cmd->add_option("--views", args->views,
                  "Views WxH: 3x3 for the mirror array, 1x1 for a plain coaxial rig")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Calibration file to write (.json; maps beside it)")
      ->required();
  cmd->add_option("--misalignment-x", args->misalignment_x,
                  "Virtual lab: simulated camera offset from coaxial, camera pixels")
      ->capture_default_str();
  cmd->add_option("--misalignment-y", args->misalignment_y,
                  "Virtual lab: simulated camera offset from coaxial, camera pixels")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Virtual lab: rig layout and noise seed")->capture_default_str();
  AddRigOptions(cmd, &args->rig, "Calibrate a rig instead of the virtual lab");
  cmd->add_flag("--prompt-projector-off", args->prompt_projector_off,
                "Rig: ask on the terminal to switch the projector off (or cap its lens) for the "
                "dark image, so that its black level is measured (without: not measured, its "
                "black counts as dark)");
  cmd->callback([args] { RunCalibrate(*args); });
}

}  // namespace sp::app

// symphoto-cli calibrate: calibrates the virtual lab's mirror-array rig on its target and writes
// the calibration file; and the calibrated measurement that `acquire --calibration` uses.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/scene_source.h"
#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "core/engine/forwarding_measurement.h"
#include "core/lab/mirror_rig.h"
#include "core/lab/scenes.h"

namespace sp::app {

namespace {

constexpr const char* kMirrorScene = "lightfield-3x3";

struct CalibrateArgs {
  std::string scene = kMirrorScene;
  std::string size = "48x48";
  std::string out;
  double misalignment_x = 0;
  double misalignment_y = 0;
  uint64_t seed = 1;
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

void RunCalibrate(const CalibrateArgs& args) {
  RequireMirrorScene(args.scene);
  CheckWritable(args.out, "--out");
  int w = 0, h = 0;
  ParseSize(args.size, &w, &h);
  if (w < 9 || h < 9)
    throw std::runtime_error("--size " + args.size + ": 3x3 views need at least 9x9 rays");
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
  core::CalibrationOptions co;
  co.ray_width = w;
  co.ray_height = h;
  core::CalibrationSession session(rig, co);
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
  const core::Calibration c = session.Build();
  core::WriteCalibration(args.out, c);
  std::printf("wrote %s (and its maps); %.1f s on the devices (simulated)\n", args.out.c_str(),
              rig.elapsed_s());
}

// The rig and the calibrated measurement over it, as one Measurement.
class MirrorRigMeasurement : public core::ForwardingMeasurement {
 public:
  MirrorRigMeasurement(std::unique_ptr<core::MirrorRig> rig,
                       std::unique_ptr<core::CalibratedMeasurement> m)
      : core::ForwardingMeasurement(*m), rig_(std::move(rig)), measurement_(std::move(m)) {}

 private:
  std::unique_ptr<core::MirrorRig> rig_;
  std::unique_ptr<core::CalibratedMeasurement> measurement_;
};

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
  auto check = std::make_unique<core::MirrorRig>(scene, RigOptions(seed));
  core::CalibratedMeasurement probe(*check, *calib, calibration);  // throws when it does not fit
  const double ray_space = probe.RaySpaceError();
  if (ray_space >= 0)
    std::printf(
        "calibrated ray space: %.2f%% from the virtual rig's ideal rays (resampling and mapping "
        "error); the relit error below is against what the calibrated rig reads without noise\n",
        100 * ray_space);
  return [scene, calib, calibration, seed]() -> std::unique_ptr<core::Measurement> {
    auto rig = std::make_unique<core::MirrorRig>(scene, RigOptions(seed));
    auto m = std::make_unique<core::CalibratedMeasurement>(*rig, *calib, calibration);
    return std::make_unique<MirrorRigMeasurement>(std::move(rig), std::move(m));
  };
}

void AddCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd =
      app.add_subcommand("calibrate",
                         "Calibrate the virtual lab's mirror-array rig (exposure, alignment, Gray "
                         "code, views, ray space, symmetry, "
                         "gamma) on its target and write the calibration (JSON + EXR maps)");
  cmd->add_option("--scene", args->scene,
                  "The scene the calibration is for (lightfield-3x3: 3x3 views)")
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Ray space size WxH (3x3 view tiles)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Calibration file to write (.json; maps beside it)")
      ->required();
  cmd->add_option("--misalignment-x", args->misalignment_x,
                  "Simulated camera offset from coaxial, camera pixels")
      ->capture_default_str();
  cmd->add_option("--misalignment-y", args->misalignment_y,
                  "Simulated camera offset from coaxial, camera pixels")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Rig layout and noise seed")->capture_default_str();
  cmd->callback([args] { RunCalibrate(*args); });
}

}  // namespace sp::app

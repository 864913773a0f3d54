// symphoto-cli calibrate: calibrates the virtual lab's mirror-array rig on its target, or the
// devices of a rig, and writes the calibration file; and the virtual lab's calibrated measurement
// that `acquire --calibration --scene lightfield-3x3` uses.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/rig_options.h"
#include "app/cli/scene_source.h"
#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "core/base/format.h"
#include "core/calib/mirror_rig.h"
#include "core/lab/scenes.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/screen/gui_thread.h"
#include "ui/plots/curve_plot.h"

namespace sp::app {

namespace {

constexpr const char* kMirrorScene = "lightfield-3x3";
// The smallest ray space side the virtual lab's mirror rig calibrates at (CheckMirrorRigSize).
constexpr int kSmallestMirrorRays = 28;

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

// `<stem>.noise.png` beside the calibration `<stem>.json`.
std::string NoisePlotPath(const std::string& out) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + ".noise.png")).string();
}

// The photon transfer curve: temporal variance against signal, both above the dark, on log
// axes, with the fitted line.
void WriteNoisePlot(const std::string& path, const core::CameraNoiseProfile& noise) {
  ui::PlotSpec spec;
  spec.title = core::Format("Photon transfer: gain %.4g DN/e, read noise %.3g e", noise.gain_dn_per_e,
                            noise.read_noise_e());
  spec.x_label = "signal above dark (DN)";
  spec.y_label = "temporal variance less dark (DN^2)";
  spec.log_x = spec.log_y = true;
  ui::PlotSeries measured{"measured", {}, {}}, line{"fitted: variance = K * signal", {}, {}};
  for (const core::PhotonTransferPoint& q : noise.points) {
    measured.x.push_back(q.mean_dn - q.dark_mean_dn);
    measured.y.push_back(q.variance_dn2 - q.dark_variance_dn2);
    if (q.fitted) {
      line.x.push_back(q.mean_dn - q.dark_mean_dn);
      line.y.push_back(noise.gain_dn_per_e * (q.mean_dn - q.dark_mean_dn));
    }
  }
  spec.series = {measured, line};
  ui::EnsureApplication();
  ui::WritePlotPng(path, spec);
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
  const core::Calibration c = session.Build();
  core::WriteCalibration(out, c);
  const std::string plot = NoisePlotPath(out);
  WriteNoisePlot(plot, c.noise);
  std::printf("wrote %s (and its maps, and the photon transfer curve %s); %.1f s on the devices%s\n",
              out.c_str(), plot.c_str(), rig.elapsed_s(), simulated ? " (simulated)" : "");
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Refuses a ray space the virtual lab's mirror rig cannot be calibrated at, before anything
// runs. Its projector and camera have a fixed number of pixels per ray (2 and 2.5 along a view's
// side), so a small ray space is also a small image of each view: below 28 rays a side (9 per
// view), the residual error of the camera-to-projector mapping (a few tenths of a projector
// pixel) is too large a share of the symmetry check's blocks (a third of a view), and the
// calibrated transport of even the ideal rig is more than 5% asymmetric. Found by calibrating
// every size from 19 to 40 with seeds 1 to 5, and 28 with seeds 1 to 12: from 28 every size
// passes with every seed, 22 to 26 fail with every seed, 27 with some (docs/CALIBRATION.md).
void CheckMirrorRigSize(const std::string& size, int w, int h) {
  if (w >= kSmallestMirrorRays && h >= kSmallestMirrorRays) return;
  throw std::runtime_error(
      "--size " + size + ": the virtual lab's mirror rig calibrates at " +
      SizeText(kSmallestMirrorRays, kSmallestMirrorRays) +
      " rays or more; the smallest size that works here is --size " +
      SizeText(std::max(w, kSmallestMirrorRays), std::max(h, kSmallestMirrorRays)) +
      " (its 3x3 views then have 9 or more rays a side; in smaller ones the calibration's "
      "mapping error, a few tenths of a projector pixel, makes the calibrated transport more "
      "than 5% asymmetric at the symmetry check's blocks)");
}

void RunCalibrate(const CalibrateArgs& args) {
  CheckWritable(args.out, "--out");
  int w = 0, h = 0, vx = 0, vy = 0;
  ParseSize(args.size, &w, &h, "--size");
  try {
    ParseSize(args.views, &vx, &vy, "--views");
  } catch (const std::runtime_error&) {
    throw std::runtime_error("--views '" + args.views +
                             "' is not of the form WxH: give 3x3 for a mirror array, 1x1 for a "
                             "plain coaxial rig");
  }
  const bool virtual_lab = args.rig.camera.empty();
  if (virtual_lab) {
    RequireMirrorScene(args.scene);
    if (vx != 3 || vy != 3)
      throw std::runtime_error("--views " + args.views +
                               ": the virtual lab's mirror array has 3x3 views; give --views 3x3 "
                               "(or leave it out), or --camera for a rig of other views");
    auto check_offset = [](const std::string& option, double px) {
      if (!(std::abs(px) <= 50))
        throw std::runtime_error(option + " " + core::Format("%g", px) +
                                 ": the simulated camera moves at most 50 camera pixels either "
                                 "way; give a value in [-50, 50]");
    };
    check_offset("--misalignment-x", args.misalignment_x);
    check_offset("--misalignment-y", args.misalignment_y);
    CheckMirrorRigSize(args.size, w, h);
  } else {
    if (vx > 8 || vy > 8)
      throw std::runtime_error("--views " + args.views +
                               ": at most 8x8 views; give --views 3x3 "
                               "for a mirror array or 1x1 for a plain coaxial rig");
    if (w < 3 * vx || h < 3 * vy)
      throw std::runtime_error("--size " + args.size + ": " + args.views +
                               " views need at least 3x3 rays each (the symmetry check's blocks "
                               "are a third of a view); the smallest size that works is --size " +
                               SizeText(std::max(w, 3 * vx), std::max(h, 3 * vy)));
  }
  core::CalibrationOptions co;
  co.ray_width = w;
  co.ray_height = h;
  co.views_x = vx;
  co.views_y = vy;
  if (!args.rig.camera.empty()) {
    if (args.misalignment_x != 0 || args.misalignment_y != 0)
      throw std::runtime_error(
          "--misalignment-x/-y simulate the virtual lab's rig; a real rig's is measured (the "
          "alignment step): leave them out with --camera");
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
  const int w = calib->ray_width, h = calib->ray_height;
  // The rig's projector and camera are sized by the ray space, so a calibration measures only the
  // ray space it was made at: another one is refused here, in rays, before the rig is built
  // (CheckFits would see another camera resolution).
  int asked_w = spec.width > 0 ? spec.width : w, asked_h = spec.height > 0 ? spec.height : h;
  std::string option = spec.width > 0 || spec.height > 0 ? "--width/--height" : "";
  if (!spec.size.empty()) {
    ParseSize(spec.size, &asked_w, &asked_h, "--size");
    option = "--size";
  }
  if (asked_w != w || asked_h != h) {
    const core::MirrorRigOptions made = core::MirrorRig::Resolve(RigOptions(seed), w, h);
    const core::MirrorRigOptions asked =
        core::MirrorRig::Resolve(RigOptions(seed), asked_w, asked_h);
    const bool other_pixels = made.camera_width != asked.camera_width ||
                              made.camera_height != asked.camera_height ||
                              made.projector_width != asked.projector_width ||
                              made.projector_height != asked.projector_height;
    const std::string at = SizeText(asked_w, asked_h);
    const bool calibratable = asked_w >= kSmallestMirrorRays && asked_h >= kSmallestMirrorRays;
    throw std::runtime_error(
        option + " " + at + ": " + calibration + " was made for " + SizeText(w, h) +
        " rays, and a calibration measures only the ray space it was made for" +
        (other_pixels
             ? " (the virtual lab's mirror rig sizes its devices by the rays: a " +
                   SizeText(made.projector_width, made.projector_height) + " projector and a " +
                   SizeText(made.camera_width, made.camera_height) + " camera at " +
                   SizeText(w, h) + ", " + SizeText(asked.projector_width, asked.projector_height) +
                   " and " + SizeText(asked.camera_width, asked.camera_height) + " at " + at + ")"
             : std::string()) +
        ". Leave out " + option + " to measure at " + SizeText(w, h) +
        (calibratable ? ", or calibrate at " + at + " first (symphoto-cli calibrate --size " + at +
                            " --out FILE)"
                      : " (the virtual lab calibrates at " +
                            SizeText(kSmallestMirrorRays, kSmallestMirrorRays) + " rays or more)"));
  }
  if (spec.channels != calib->rig.camera_channels)
    throw std::runtime_error(
        "--channels " + std::to_string(spec.channels) + ": " + calibration +
        " was made with the virtual lab's " + std::to_string(calib->rig.camera_channels) +
        "-channel camera, which measures every scene in " +
        std::to_string(calib->rig.camera_channels) + " channels; leave out --channels");
  // Through core's one builder: the mirror-array rig seeded as calibrate --seed seeded it. It
  // throws when the calibration does not fit the rig.
  core::SourceSpec source;
  source.scene = spec.scene;
  source.width = w;
  source.height = h;
  source.channels = spec.channels;
  source.seed = seed;
  source.rig_seed = seed;
  source.calibration = calibration;
  const std::shared_ptr<const core::AcquisitionSource> built = BuildSource(source);
  const double ray_space = built->ray_space_error();
  if (ray_space >= 0)
    std::printf(
        "calibrated ray space: %.2f%% from the virtual rig's ideal rays (resampling and mapping "
        "error); the relit error below is against what the calibrated rig reads without noise\n",
        100 * ray_space);
  return [built, seed] { return built->NewMeasurement(seed); };
}

void AddCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd =
      app.add_subcommand("calibrate",
                         "Calibrate a projector-camera rig (exposure, camera noise by photon "
                         "transfer, alignment, Gray code, views, ray space, symmetry, gamma) on a "
                         "white target and write the calibration (JSON + EXR maps + the photon "
                         "transfer curve, <stem>.noise.png): the virtual lab's mirror-array rig, or "
                         "the devices of --camera");
  cmd->add_option("--scene", args->scene,
                  "Virtual lab: the scene the calibration is for (lightfield-3x3: 3x3 views)")
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Ray space size WxH (laid out in the views' tiles)")
      ->capture_default_str();
  cmd->add_option("--views", args->views,
                  "Views WxH: 3x3 for the mirror array, 1x1 for a plain coaxial rig")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "Calibration file to write (.json; its maps and <stem>.noise.png beside it)")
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

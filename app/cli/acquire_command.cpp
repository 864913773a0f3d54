#include <QGuiApplication>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <sstream>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/rig_options.h"
#include "app/cli/scene_source.h"
#include "core/eval/acquisition_report.h"
#include "core/eval/method_runner.h"
#include "core/eval/self_validation.h"
#include "core/engine/forwarding_measurement.h"
#include "core/io/atomic_file.h"
#include "core/io/capture_journal.h"
#include "core/io/tensor_file.h"
#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/rig/rig_setup.h"
#include "hw/screen/gui_thread.h"

namespace sp::app {

namespace {

struct AcquireArgs {
  SceneSpec scene;
  std::string method = "symmetric";
  std::string test = "noise-aware";
  double tolerance = core::Rank1TestOptions{}.tolerance;
  double rms_threshold = 0;
  double noise_sigma = 0;
  double noise_relative = 0;
  uint64_t seed = 1;
  bool symmetrize = false;
  double symmetry_tolerance = 1e-5;
  int max_levels = -1;
  int64_t max_patterns = -1;
  int64_t budget = core::LanczosOptions{}.pattern_budget;
  bool count_only = false;
  std::string tensor_out;
  std::string json_out;
  std::string session;
  std::string calibration;
  double pace = 0;
  bool quiet = false;
  hw::RigSetup rig;             // --camera and its settings: acquire on a rig instead of a scene
  double device_wait_s = 300;   // --device-wait: longest wait for a device that went away, s
  int validate = core::ValidationOptions{}.captures;  // --validate K
  std::string validate_classes = "point,line,point,edge,point,line,block4,smooth";
};

// The validation options of --validate and --validate-classes; throws a sentence naming the
// option when a class does not exist.
core::ValidationOptions ValidationFromArgs(const AcquireArgs& args) {
  core::ValidationOptions v;
  v.captures = args.validate;
  v.classes.clear();
  std::stringstream list(args.validate_classes);
  for (std::string item; std::getline(list, item, ',');) {
    try {
      v.classes.push_back(core::ParseLightClass(item));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--validate-classes: ") + e.what());
    }
  }
  return v;
}

// Prints what happens while a device is away: the fault (what and where), that the
// acquisition waits and how to stop it, changes of the reason while waiting, and the return.
core::FaultCallbacks PrintFaults(const AcquireArgs& args, hw::RigReconnector& reconnect,
                                 const core::FaultToleranceOptions& fo) {
  auto last = std::make_shared<std::string>();
  core::FaultCallbacks cb;
  cb.reconnect = [&reconnect](const core::DeviceFault& f) { reconnect(f); };
  const bool journal = !args.session.empty();
  cb.on_status = [last, journal, fo](core::FaultEvent e, const core::FaultStatus& s) {
    if (e == core::FaultEvent::kPaused) {
      if (s.capture >= 0)
        std::printf("acquire: paused at capture %lld: %s\n", static_cast<long long>(s.capture + 1), s.message.c_str());
      else
        std::printf("acquire: paused: %s\n", s.message.c_str());
      char limit[64] = "until it is back";
      if (fo.give_up_after_s >= 0) std::snprintf(limit, sizeof limit, "for up to %g s", fo.give_up_after_s);
      std::printf("acquire: waiting for the %s to come back, retrying every %g s %s (Ctrl-C to stop; %s)\n",
                  s.device.c_str(), fo.retry_interval_ms / 1000.0, limit,
                  journal ? "the session journal keeps every captured frame"
                          : "without --session the frames captured so far are lost");
      *last = s.message;
    } else if (e == core::FaultEvent::kStillWaiting && s.message != *last) {
      std::printf("acquire: still waiting (%.0f s): %s\n", s.waited_s, s.message.c_str());
      *last = s.message;
    } else if (e == core::FaultEvent::kResumed) {
      std::printf("acquire: the %s is back after %.1f s; continuing\n", s.device.c_str(), s.waited_s);
    }
    std::fflush(stdout);
  };
  return cb;
}

void RunAcquire(const AcquireArgs& args) {
  CheckWritable(args.tensor_out, "--tensor");
  CheckWritable(args.json_out, "--json");

  core::MethodOptions options;
  options.method = core::ParseMethod(args.method);
  const bool hierarchical =
      options.method == core::Method::kSymmetric || options.method == core::Method::kDual;
  if (!args.tensor_out.empty() && !hierarchical)
    throw std::runtime_error("--tensor: the " + args.method +
                             " method does not produce a hierarchical tensor (symmetric and dual do)");
  options.hierarchical.test.kind = args.test == "rms" ? core::Rank1TestKind::kRms : core::Rank1TestKind::kNoiseAware;
  options.hierarchical.test.tolerance = args.tolerance;
  options.hierarchical.test.rms_threshold = args.rms_threshold;
  options.hierarchical.max_levels = args.max_levels;
  options.hierarchical.max_patterns = args.max_patterns;
  options.lanczos.pattern_budget = args.budget;
  options.brute.measure = !args.count_only;
  core::ValidationOptions validation = ValidationFromArgs(args);
  if (options.method == core::Method::kBrute) validation.captures = 0;  // T is measured whole
  try {
    options.hierarchical.Check();
    options.lanczos.Check();
    if (args.validate < 0) validation.Check(0);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad option: ") + e.what());
  }

  std::unique_ptr<core::Measurement> device;
  std::unique_ptr<QGuiApplication> gui;  // for a projector window; outlives the rig
  hw::OpenedRig rig;
  std::unique_ptr<hw::DeviceRawRig> raw;  // a calibrated rig's devices
  std::unique_ptr<core::CalibratedMeasurement> calibrated;
  std::unique_ptr<core::FaultTolerantMeasurement> faults;
  bool window_projector = false;
  std::string source = args.scene.scene;
  if (!args.rig.camera.empty()) {
    if (!args.scene.scene.empty())
      throw std::runtime_error("--scene and --camera: give one (a scene to simulate, or the camera of a rig)");
    if (args.noise_sigma != 0 || args.noise_relative != 0)
      throw std::runtime_error("--noise-sigma and --noise-relative apply to .npy scenes; a rig's noise is its camera's");
    hw::RigSetup setup = args.rig;
    if (!args.scene.size.empty()) {
      if (!args.calibration.empty())
        throw std::runtime_error("--size " + args.scene.size + ": with --calibration the ray space is the calibration's");
      ParseSize(args.scene.size, &setup.width, &setup.height);
    }
    gui = GuiForProjector(setup);
    core::FaultToleranceOptions fo;
    fo.give_up_after_s = args.device_wait_s;
    fo.retry_configuration_faults = true;  // nobody presses Resume on a command line
    try {
      if (args.calibration.empty()) {
        rig = hw::OpenRig(setup);
        std::printf("rig: %s\n", rig.label.c_str());
        window_projector = rig.window_projector;
        faults = std::make_unique<core::FaultTolerantMeasurement>(*rig.rig, fo, PrintFaults(args, *rig.reconnect, fo));
      } else {
        // Read first: a bad file is refused before the devices are touched.
        core::Calibration c = core::ReadCalibration(args.calibration);
        raw = hw::OpenRawRig(setup);
        calibrated = std::make_unique<core::CalibratedMeasurement>(*raw, std::move(c), args.calibration);
        std::printf("rig: %s, measured in the calibration's %dx%d rays (%s)\n", raw->label().c_str(),
                    calibrated->width(), calibrated->height(), args.calibration.c_str());
        window_projector = raw->window_projector();
        faults = std::make_unique<core::FaultTolerantMeasurement>(*calibrated, fo,
                                                                  PrintFaults(args, raw->reconnector(), fo));
      }
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("cannot set up the rig: ") + e.what());
    }
    source = "rig:" + setup.camera + (setup.projector_screen.empty() ? "" : "@screen:" + setup.projector_screen);
  } else {
    if (args.scene.scene.empty())
      throw std::runtime_error("give --scene (a .npy file or a built-in scene) or --camera (the camera of a rig)");
    DenseNoise noise{args.noise_sigma, args.noise_relative, args.symmetrize, args.symmetry_tolerance};
    auto factory = args.calibration.empty()
                       ? MeasurementFactory(args.scene, noise, args.seed,
                                            [](const std::string& line) { std::printf("%s\n", line.c_str()); })
                       : CalibratedMeasurementFactory(args.scene, args.calibration, args.seed);
    device = factory();
  }
  // A session journaled through one calibration is not resumed through another.
  if (!args.calibration.empty()) source += " calibration:" + args.calibration;
  core::Measurement* measurement = faults ? static_cast<core::Measurement*>(faults.get()) : device.get();
  const int width = measurement->width(), height = measurement->height(), channels = measurement->channels();
  try {
    validation.Check(int64_t(width) * height);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--validate: ") + e.what());
  }
  std::unique_ptr<core::PacedMeasurement> paced;
  if (args.pace > 0) {
    paced = std::make_unique<core::PacedMeasurement>(*measurement, args.pace);
    measurement = paced.get();
  }
  std::unique_ptr<core::JournaledMeasurement> journal;
  if (!args.session.empty()) {
    char setup[512];
    std::snprintf(setup, sizeof setup,
                  "method=%s test=%s tolerance=%.12g rms=%.12g max_levels=%d max_patterns=%lld budget=%lld count_only=%d "
                  "noise_sigma=%.12g noise_relative=%.12g validate=%d validate_classes=%s",
                  args.method.c_str(), args.test.c_str(), args.tolerance, args.rms_threshold, args.max_levels,
                  static_cast<long long>(args.max_patterns),
                  static_cast<long long>(args.budget), args.count_only ? 1 : 0, args.noise_sigma, args.noise_relative,
                  validation.captures, args.validate_classes.c_str());
    core::JournalIdentity id{source, setup, width, height, channels, args.seed};
    journal = std::make_unique<core::JournaledMeasurement>(*measurement, args.session, id);
    measurement = journal.get();
    if (journal->frames_on_disk() > 0)
      std::printf("session %s: resuming; %lld captured frames on disk will be replayed\n", args.session.c_str(),
                  static_cast<long long>(journal->frames_on_disk()));
    else
      std::printf("session %s: new; every capture is journaled\n", args.session.c_str());
  }

  std::function<void(const core::LevelStats&)> on_step;
  if (!args.quiet) {
    on_step = [](const core::LevelStats& l) {
      std::printf("%s\n", core::LevelLine(l).c_str());
      std::fflush(stdout);
    };
  }
  core::MethodRun run;
  core::ValidationReport report;
  auto acquire = [&] {
    run = core::RunMethod(*measurement, options, on_step);
    // Validation captures follow the acquisition's own (fresh noise, journaled in order).
    validation.first_sequence = run.result.patterns;
    const core::ErrorByClass* truth = run.result.error.valid() ? &run.result.error : nullptr;
    if (validation.captures > 0 && run.result.tensor)
      report = core::SelfValidate(*measurement, *run.result.tensor, validation, truth);
    else if (validation.captures > 0 && options.method == core::Method::kLanczos)
      report = core::SelfValidate(
          *measurement, [&](const core::Image& p) { return run.lanczos.Render(p); }, validation, truth);
  };
  if (window_projector)  // the projector's window lives on this thread: keep it answering
    hw::RunOffGuiThread(acquire);
  else
    acquire();
  const core::AcquisitionResult& result = run.result;
  std::printf("%dx%d rays, %s: %s\n", width, height, args.method.c_str(),
              core::SummaryLine(result).c_str());
  if (report.captures > 0) std::printf("%s\n", core::ValidationLines(report).c_str());
  if (journal)
    std::printf("session %s: %lld frames replayed from disk, %lld captured\n", args.session.c_str(),
                static_cast<long long>(journal->replayed()), static_cast<long long>(journal->captured()));

  if (!args.tensor_out.empty()) core::WriteTensorFile(args.tensor_out, *result.tensor);
  if (!args.json_out.empty()) {
    core::AcquisitionSetup setup{source,           args.method,          args.tolerance,
                                 args.noise_sigma, args.noise_relative, args.seed};
    const std::string json = core::AcquisitionReportJson(setup, width, height, channels, result,
                                                         report.captures > 0 ? &report : nullptr);
    core::WriteFileAtomically(args.json_out, json.data(), json.size());
  }
}

}  // namespace

void AddAcquireCommand(CLI::App& app) {
  auto args = std::make_shared<AcquireArgs>();
  CLI::App* cmd = app.add_subcommand(
      "acquire", "Acquire the light transport of a scene hierarchically and report patterns, time and error");
  cmd->add_option("--scene", args->scene.scene,
                  "Scene: a .npy file (float32/float64, shape (n, n) or (n, n, 3), n = W*H, ray y*W + x) "
                  "or a built-in virtual-lab scene (see `symphoto-cli scenes`); or --camera");
  cmd->add_option("--width", args->scene.width, "Ray image width W (for .npy scenes)")->check(CLI::PositiveNumber);
  cmd->add_option("--height", args->scene.height, "Ray image height H (for .npy scenes)")->check(CLI::PositiveNumber);
  cmd->add_option("--size", args->scene.size,
                  "Ray image size WxH (instead of --width and --height); built-in scenes default to 128x128");
  cmd->add_option("--channels", args->scene.channels, "Built-in scenes: 1 (grey) or 3 (RGB)")
      ->check(CLI::IsMember({1, 3}))
      ->capture_default_str();
  cmd->add_option("--method", args->method,
                  "symmetric (rank-1 and empty leaves), dual (dual photography: empty leaves only), "
                  "brute (one pattern per ray) or lanczos (Krylov, optical products)")
      ->check(CLI::IsMember({"symmetric", "dual", "brute", "lanczos"}))
      ->capture_default_str();
  cmd->add_option("--budget", args->budget, "Lanczos: pattern budget (captures, signed vectors cost two)")
      ->capture_default_str();
  cmd->add_flag("--count-only", args->count_only,
                "Brute force: count the n patterns and time one capture instead of measuring all");
  cmd->add_option("--test", args->test, "Rank-1 test: noise-aware, or rms (the paper's absolute RMS threshold)")
      ->check(CLI::IsMember({"noise-aware", "rms"}))
      ->capture_default_str();
  cmd->add_option("--tolerance", args->tolerance,
                  "Noise-aware test: accepted misfit relative to the measured signal (dimensionless)")
      ->capture_default_str();
  cmd->add_option("--rms-threshold", args->rms_threshold, "RMS test: accepted RMS misfit, in units of T")
      ->capture_default_str();
  cmd->add_option("--noise-sigma", args->noise_sigma,
                  ".npy scenes: Gaussian measurement noise added to every capture (standard deviation, "
                  "units of T); the engine is told. Built-in scenes use the virtual camera's noise model")
      ->capture_default_str();
  cmd->add_option("--noise-relative", args->noise_relative,
                  ".npy scenes: noise as a fraction of the brightest floodlit pixel (instead of --noise-sigma)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "Noise seed")->capture_default_str();
  cmd->add_flag("--symmetrize", args->symmetrize, "Accept a non-symmetric matrix by using (T + T^T) / 2");
  cmd->add_option("--symmetry-tolerance", args->symmetry_tolerance,
                  "Largest accepted |T_ij - T_ji| relative to max |T|")
      ->capture_default_str();
  cmd->add_option("--max-levels", args->max_levels, "Stop after this many levels (-1: until resolved)")
      ->capture_default_str();
  cmd->add_option("--max-patterns", args->max_patterns,
                  "Symmetric and dual: pattern budget; a level that would exceed it is not captured and "
                  "the unresolved blocks keep their coarse estimates (-1: no budget)")
      ->capture_default_str();
  cmd->add_option("--tensor", args->tensor_out, "Write the hierarchical tensor (HDF5) to this file");
  cmd->add_option("--json", args->json_out, "Write the report (JSON: totals and one object per level)");
  cmd->add_option("--session", args->session,
                  "Journal every capture (EXR) into this directory; if it holds an interrupted session "
                  "with the same scene and options, replay its frames and continue");
  cmd->add_option("--pace", args->pace,
                  "Sleep after each capture for its simulated time times this factor (0: full speed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--calibration", args->calibration,
                  "Measure in the ray space of this calibration file (symphoto-cli calibrate): on the rig of "
                  "--camera, or with --scene lightfield-3x3 on the virtual lab's mirror-array rig; refused "
                  "when made for other devices or another resolution");
  cmd->add_option("--validate", args->validate,
                  "After the acquisition, capture K validation patterns it never used (points, lines, edges, "
                  "block mosaics, smooth light), predict them from the result and report the estimated error "
                  "with an interval and its noise floor; works on a rig (0: none; not for brute force)")
      ->capture_default_str();
  cmd->add_option("--validate-classes", args->validate_classes,
                  "Comma-separated classes the validation patterns are drawn from, in turn: point, line, "
                  "edge, block2, block4, block8, block16, smooth")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Print only the summary and validation lines");
  AddRigOptions(cmd, &args->rig,
                "Acquire on a rig instead of --scene (with --calibration: in its ray space); --size WxH "
                "sets the rays of an uncalibrated rig (default: the projector's size)");
  cmd->add_option("--device-wait", args->device_wait_s,
                  "Rig: when a device goes away (camera unplugged, frame timeout, screen gone, wrong pixel "
                  "format), wait this long for it, seconds, retrying every second, then stop (-1: wait forever)")
      ->capture_default_str();
  cmd->callback([args] { RunAcquire(*args); });
}

}  // namespace sp::app

#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/scene_source.h"
#include "core/eval/acquisition_report.h"
#include "core/eval/method_runner.h"
#include "core/engine/forwarding_measurement.h"
#include "core/io/atomic_file.h"
#include "core/io/capture_journal.h"
#include "core/io/tensor_file.h"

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
  int64_t budget = core::LanczosOptions{}.pattern_budget;
  bool count_only = false;
  std::string tensor_out;
  std::string json_out;
  std::string session;
  double pace = 0;
  bool quiet = false;
};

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
  options.lanczos.pattern_budget = args.budget;
  options.brute.measure = !args.count_only;
  try {
    options.hierarchical.Check();
    options.lanczos.Check();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad option: ") + e.what());
  }

  DenseNoise noise{args.noise_sigma, args.noise_relative, args.symmetrize, args.symmetry_tolerance};
  auto factory = MeasurementFactory(args.scene, noise, args.seed, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
  });
  std::unique_ptr<core::Measurement> device = factory();
  const int width = device->width(), height = device->height(), channels = device->channels();
  core::Measurement* measurement = device.get();
  std::unique_ptr<core::PacedMeasurement> paced;
  if (args.pace > 0) {
    paced = std::make_unique<core::PacedMeasurement>(*measurement, args.pace);
    measurement = paced.get();
  }
  std::unique_ptr<core::JournaledMeasurement> journal;
  if (!args.session.empty()) {
    char setup[512];
    std::snprintf(setup, sizeof setup,
                  "method=%s test=%s tolerance=%.12g rms=%.12g max_levels=%d budget=%lld count_only=%d "
                  "noise_sigma=%.12g noise_relative=%.12g",
                  args.method.c_str(), args.test.c_str(), args.tolerance, args.rms_threshold, args.max_levels,
                  static_cast<long long>(args.budget), args.count_only ? 1 : 0, args.noise_sigma, args.noise_relative);
    core::JournalIdentity id{args.scene.scene, setup, width, height, channels, args.seed};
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
  const core::MethodRun run = core::RunMethod(*measurement, options, on_step);
  const core::AcquisitionResult& result = run.result;
  std::printf("%dx%d rays, %s: %s\n", width, height, args.method.c_str(),
              core::SummaryLine(result).c_str());
  if (journal)
    std::printf("session %s: %lld frames replayed from disk, %lld captured\n", args.session.c_str(),
                static_cast<long long>(journal->replayed()), static_cast<long long>(journal->captured()));

  if (!args.tensor_out.empty()) core::WriteTensorFile(args.tensor_out, *result.tensor);
  if (!args.json_out.empty()) {
    core::AcquisitionSetup setup{args.scene.scene, args.method, args.tolerance, args.noise_sigma,
                                 args.noise_relative, args.seed};
    const std::string json = core::AcquisitionReportJson(setup, width, height, channels, result);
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
                  "or a built-in virtual-lab scene (see `symphoto-cli scenes`)")
      ->required();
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
  cmd->add_option("--tensor", args->tensor_out, "Write the hierarchical tensor (HDF5) to this file");
  cmd->add_option("--json", args->json_out, "Write the report (JSON: totals and one object per level)");
  cmd->add_option("--session", args->session,
                  "Journal every capture (EXR) into this directory; if it holds an interrupted session "
                  "with the same scene and options, replay its frames and continue");
  cmd->add_option("--pace", args->pace,
                  "Sleep after each capture for its simulated time times this factor (0: full speed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", args->quiet, "Print only the summary line");
  cmd->callback([args] { RunAcquire(*args); });
}

}  // namespace sp::app

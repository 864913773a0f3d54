#include <sys/utsname.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "app/cli/commands.h"
#include "app/cli/option_checks.h"
#include "app/cli/scene_source.h"
#include "core/eval/bench.h"
#include "core/io/atomic_file.h"
#include "core/lab/stability_suite.h"
#include "core/tensor/hierarchical_tensor.h"
#include "ui/plots/curve_plot.h"

namespace sp::app {

namespace {

struct BenchArgs {
  std::string size = "32x32";
  int channels = 3;
  std::vector<std::string> scenes;
  std::vector<std::string> methods = {"brute", "dual", "symmetric", "lanczos"};
  double tolerance = core::Rank1TestOptions{}.tolerance;
  std::string sweep = "0.4,0.2,0.1,0.05,0.02";
  int64_t lanczos_budget = 0;
  int64_t brute_measure_max_rays = core::BenchOptions{}.brute_measure_max_rays;
  int64_t max_patterns = -1;
  int threads = 0;  // --threads
  double noise_relative = 1e-4;
  uint64_t seed = 1;
  std::string out;
  bool no_plots = false;
  bool stability = false;
};

void Write(const std::string& path, const std::string& text) {
  core::WriteFileAtomically(path, text.data(), text.size());
}

std::string Machine() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  utsname u{};
  uname(&u);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " + u.sysname + " " +
         u.release + " " + u.machine;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

void Plots(const core::BenchReport& report, const std::string& dir) {
  std::map<std::string, std::vector<const core::BenchRow*>> by_scene;
  for (const auto& row : report.rows) by_scene[row.scene].push_back(&row);
  for (const auto& [scene, rows] : by_scene) {
    ui::PlotSpec vs_patterns{scene + ": relit error against patterns", "cumulative patterns", "relit error", true, true, 960, 600, {}};
    ui::PlotSpec vs_time{scene + ": relit error against run time", "engine + simulated capture time (s)",
                         "relit error", true, true, 960, 600, {}};
    for (const core::BenchRow* row : rows) {
      ui::PlotSeries a{core::MethodName(row->run.method), {}, {}}, b = a;
      double patterns = 0, seconds = 0;
      for (const auto& l : row->run.result.levels) {
        patterns += double(l.patterns);
        seconds += l.engine_s + l.capture_s;
        if (l.relit_error < 0) continue;
        a.x.push_back(patterns);
        a.y.push_back(l.relit_error);
        b.x.push_back(seconds);
        b.y.push_back(l.relit_error);
      }
      vs_patterns.series.push_back(a);
      vs_time.series.push_back(b);
    }
    ui::WritePlotPng(dir + "/error_vs_patterns_" + scene + ".png", vs_patterns);
    ui::WritePlotPng(dir + "/error_vs_time_" + scene + ".png", vs_time);
  }
  ui::PlotSpec sweep{"Tolerance sweep (symmetric): relit error against patterns", "patterns", "relit error", true, true, 960, 600, {}};
  std::map<std::string, ui::PlotSeries> lines;
  for (const auto& p : report.sweep) {
    auto& s = lines[p.scene];
    s.name = p.scene;
    s.x.push_back(double(p.patterns));
    s.y.push_back(p.relit_error);
  }
  for (auto& [scene, s] : lines) sweep.series.push_back(s);
  if (!sweep.series.empty()) ui::WritePlotPng(dir + "/sweep.png", sweep);
}

void RunBenchCommand(const BenchArgs& args, const std::string& command_line) {
  if (args.out.empty()) throw std::runtime_error("--out: give a directory for the report");
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (!std::filesystem::is_directory(args.out))
    throw std::runtime_error("--out '" + args.out + "': cannot create the directory");

  core::BenchOptions o;
  o.methods.clear();
  for (const auto& m : args.methods) o.methods.push_back(core::ParseMethod(m));
  o.hierarchical.test.tolerance = args.tolerance;
  o.hierarchical.max_patterns = args.max_patterns;
  o.hierarchical.threads = args.threads;
  core::HierarchicalTensor::SetRenderThreads(args.threads);
  o.hierarchical.Check();
  o.lanczos_budget = args.lanczos_budget;
  o.brute_measure_max_rays = args.brute_measure_max_rays;
  o.sweep_tolerances.clear();
  std::stringstream tolerances(args.sweep);
  for (std::string item; std::getline(tolerances, item, ',');) {
    if (item.empty()) continue;
    try {
      size_t used = 0;
      o.sweep_tolerances.push_back(std::stod(item, &used));
      if (used != item.size() || !(o.sweep_tolerances.back() >= 0)) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::runtime_error("--sweep: '" + item + "' is not a tolerance >= 0");
    }
  }

  std::vector<core::BenchScene> scenes;
  const std::vector<std::string> names = args.scenes.empty() ? BuiltInSceneNames() : args.scenes;
  for (const auto& name : names) {
    SceneSpec spec;
    spec.scene = name;
    spec.size = args.size;
    spec.channels = args.channels;
    DenseNoise noise;
    if (IsNpy(name)) noise.relative = args.noise_relative;
    scenes.push_back({name, MeasurementFactory(spec, noise, args.seed)});
  }
  const auto start = std::chrono::steady_clock::now();
  const core::BenchReport report = core::RunBench(scenes, o, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Write(args.out + "/table.md", core::TableMarkdown(report));
  Write(args.out + "/table.csv", core::TableCsv(report));
  Write(args.out + "/curves.csv", core::CurvesCsv(report));
  Write(args.out + "/sweep.csv", core::SweepCsv(report));
  Write(args.out + "/savings.md", core::SavingsMarkdown(report));
  if (!args.no_plots) Plots(report, args.out);

  std::ostringstream md;
  md << "# Benchmark report\n\n"
     << "- date: " << UtcNow() << "\n- machine: " << Machine() << "\n- command: `" << command_line << "`\n"
     << "- wall time of the run: " << static_cast<long long>(wall + 0.5) << " s\n\n"
     << "## Patterns, storage, error and time per scene and method\n\n"
     << core::TableMarkdown(report)
     << "\nPatterns are captures; `capture min` is the simulated capture time; `engine s` the engine's own time "
        "(scheduling, subtraction, tests), capture excluded. A brute-force row marked `(counted)` was not "
        "measured at this size: its count and capture time are exact, its error is not known. A row marked "
        "`(budget reached)` stopped before the level that would have exceeded `--max-patterns`; its "
        "unresolved blocks kept their coarse estimates.\n\n"
     << "## Error against run time\n\n"
     << "Per step (hierarchy level, Lanczos iteration): `curves.csv`"
     << (args.no_plots ? ".\n\n" : "; plots `error_vs_patterns_<scene>.png` and `error_vs_time_<scene>.png`.\n\n")
     << "## Tolerance sweep (symmetric)\n\n| scene | tolerance | patterns | relit error | storage MB |\n|---|---|---|---|---|\n";
  for (const auto& p : report.sweep) {
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %g | %lld | %s | %.2f |\n", p.scene.c_str(), p.tolerance,
                  static_cast<long long>(p.patterns),
                  p.relit_error < 0 ? "n/a" : (std::to_string(100 * p.relit_error).substr(0, 6) + "%").c_str(),
                  double(p.storage_bytes) / 1e6);
    md << line;
  }
  md << "\n## What each scene did not need\n\n" << core::SavingsMarkdown(report);
  if (args.stability) {
    std::printf("running the stability suite\n");
    const std::string table = core::StabilityMarkdown(core::RunStabilitySuite(args.out));
    Write(args.out + "/stability.md", table);
    md << "\n## Stability on stiff and extreme cases\n\n" << table;
  }
  Write(args.out + "/report.md", md.str());
  std::printf("report written to %s/report.md\n", args.out.c_str());
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run a scenes x methods matrix and write tables, error-against-run-time curves and plots");
  cmd->add_option("--size", args->size, "Ray image size WxH of every scene")->capture_default_str();
  cmd->add_option("--scenes", args->scenes, "Scenes: built-in names or .npy files (default: every built-in scene)")
      ->delimiter(',');
  AddChannelsOption(cmd, &args->channels);
  cmd->add_option("--methods", args->methods, "Methods: brute, dual, symmetric, lanczos")
      ->delimiter(',')
      ->check(CLI::IsMember({"brute", "dual", "symmetric", "lanczos"}))
      ->capture_default_str();
  AddToleranceOption(cmd, &args->tolerance);
  cmd->add_option("--sweep", args->sweep, "Comma-separated tolerances of the sweep (\"\": no sweep)")
      ->capture_default_str();
  cmd->add_option("--lanczos-budget", args->lanczos_budget,
                  "Lanczos pattern budget (0: the symmetric run's count on the same scene)")
      ->capture_default_str();
  AddMaxPatternsOption(cmd, &args->max_patterns);
  AddThreadsOption(cmd, &args->threads);
  cmd->add_option("--brute-measure-max-rays", args->brute_measure_max_rays,
                  "Brute force measures every column up to this many rays, and only counts above")
      ->capture_default_str();
  AddNoiseRelativeOption(cmd, &args->noise_relative);
  AddNoiseSeedOption(cmd, &args->seed);
  cmd->add_option("--out", args->out, "Directory for report.md, table.md/.csv, curves.csv, sweep.csv, plots")->required();
  cmd->add_flag("--no-plots", args->no_plots, "Skip the PNG plots");
  cmd->add_flag("--stability", args->stability,
                "Also run the stability suite (stiff, extreme and invalid cases) into stability.md");
  cmd->callback([args] { RunBenchCommand(*args, CommandLine()); });
}

}  // namespace sp::app

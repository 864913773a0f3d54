#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/eval/method_runner.h"
#include "core/eval/self_validation.h"

namespace sp::core {

// A fresh measurement of a named scene (same seed every call, so all methods see the same
// noise model), with what it can tell about exposures. Made by the caller (CLI, tests).
struct BenchScene {
  std::string name;
  std::function<std::unique_ptr<Measurement>()> make;
};

// Options of a benchmark run: the scenes x methods matrix and the tolerance sweep.
struct BenchOptions {
  std::vector<Method> methods = {Method::kBrute, Method::kDual, Method::kSymmetric, Method::kLanczos};
  AcquisitionOptions hierarchical;   // symmetric and dual
  // Lanczos budget: 0 = the symmetric run's pattern count on the same scene (a fair match).
  int64_t lanczos_budget = 0;
  // Brute force measures all n columns up to this many rays; above it, it only counts them.
  int64_t brute_measure_max_rays = 4096;
  std::vector<double> sweep_tolerances = {0.4, 0.2, 0.1, 0.05, 0.02};  // empty: no sweep
  // Self-validation after every symmetric, dual and Lanczos run (captures 0: none), shown
  // beside the true error.
  ValidationOptions validation;
};

// One (scene, method) outcome.
struct BenchRow {
  std::string scene;
  int width = 0, height = 0, channels = 0;
  MethodRun run;
  int64_t exposures_taken = -1;    // -1 when the measurement does not count exposures
  int64_t exposures_skipped = -1;
  ValidationReport validation;     // captures 0 when not validated
};

// One point of the tolerance sweep (symmetric photography).
struct SweepPoint {
  std::string scene;
  double tolerance = 0;
  int64_t patterns = 0;
  double relit_error = -1;
  ErrorByClass error;
  int64_t storage_bytes = 0;
};

struct BenchReport {
  std::vector<BenchRow> rows;
  std::vector<SweepPoint> sweep;
};

// Runs every method on every scene, then the sweep; `log` receives one line per run.
BenchReport RunBench(const std::vector<BenchScene>& scenes, const BenchOptions& options,
                     const std::function<void(const std::string&)>& log = {});

// The outputs, as text: the Table-1-style tables (Markdown and CSV), the error-against-run-time
// curves (CSV, one row per step), the sweep (CSV), and "what the scene did not need" (Markdown).
// Errors are the headline (worst class of light but floodlit) with the point, line, edge, broad
// and floodlit classes beside it, and the validation estimate beside the truth.
std::string TableMarkdown(const BenchReport& report);
std::string TableCsv(const BenchReport& report);
std::string CurvesCsv(const BenchReport& report);
std::string SweepCsv(const BenchReport& report);
std::string SavingsMarkdown(const BenchReport& report);

}  // namespace sp::core

#include "app/cli/option_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/engine/acquisition.h"

namespace sp::app {

namespace {

// A finite number parsed from all of `text`, or false.
bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*value);
}

CLI::Validator NumberCheck(bool strict, const char* bound) {
  return CLI::Validator(
      [strict, bound](std::string& text) -> std::string {
        double v = 0;
        if (!ParseNumber(text, &v)) return "'" + text + "' is not a finite number";
        if (strict ? !(v > 0) : !(v >= 0)) return std::string("must be a number ") + bound + ", got " + text;
        return {};
      },
      std::string("NUMBER ") + bound);
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbours, each one edit.
int EditDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = int(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = int(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

}  // namespace

const CLI::Validator kNonNegative = NumberCheck(false, ">= 0");
const CLI::Validator kPositive = NumberCheck(true, "> 0");

std::string NearestOption(const CLI::App& command, const std::string& word) {
  const std::string key = word.substr(0, word.find('='));
  std::string best, prefixed;
  int best_d = 1 << 30, prefixes = 0;
  for (const CLI::Option* o : command.get_options()) {
    for (const std::string& name : o->get_lnames()) {
      const std::string opt = "--" + name;
      const int d = EditDistance(key, opt);
      if (d < best_d) {
        best_d = d;
        best = opt;
      }
      if (key.size() > 2 && opt.compare(0, key.size(), key) == 0) {
        ++prefixes;
        prefixed = opt;
      }
    }
  }
  if (prefixes == 1) return prefixed;
  const int letters = int(key.size()) - 2;
  return best_d > 0 && 3 * best_d <= std::max(letters, 3) ? best : std::string();
}

std::string SuggestOptions(const CLI::App& app, int argc, char** argv) {
  const CLI::App* command = &app;
  std::string lines;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (command == &app && arg.rfind("-", 0) != 0) {
      for (const CLI::App* sub : app.get_subcommands({}))
        if (sub->get_name() == arg) command = sub;
      continue;
    }
    if (arg.rfind("--", 0) != 0 || arg == "--") continue;
    const std::string key = arg.substr(0, arg.find('='));
    bool known = false;
    for (const CLI::Option* o : command->get_options())
      for (const std::string& name : o->get_lnames()) known = known || key == "--" + name;
    if (known) continue;
    const std::string near = NearestOption(*command, key);
    if (!near.empty()) lines += key + ": did you mean " + near + "?\n";
  }
  return lines;
}

CLI::Option* AddToleranceOption(CLI::App* cmd, double* tolerance) {
  return cmd
      ->add_option("--tolerance", *tolerance,
                   "Symmetric and dual, noise-aware rank-1 test: the accepted misfit relative to the "
                   "measured signal (dimensionless; smaller splits more blocks)")
      ->capture_default_str();
}

CLI::Option* AddChannelsOption(CLI::App* cmd, int* channels) {
  return cmd->add_option("--channels", *channels, "Built-in scenes: 1 (grey) or 3 (RGB)")
      ->check(CLI::IsMember({1, 3}))
      ->capture_default_str();
}

CLI::Option* AddMaxPatternsOption(CLI::App* cmd, int64_t* max_patterns) {
  return cmd
      ->add_option("--max-patterns", *max_patterns,
                   "Symmetric and dual: pattern budget of an acquisition; a level that would exceed "
                   "it is not captured and the unresolved blocks keep their coarse estimates (-1: "
                   "no budget)")
      ->capture_default_str();
}

CLI::Option* AddThreadsOption(CLI::App* cmd, int* threads) {
  return cmd
      ->add_option("--threads", *threads,
                   "Symmetric and dual: threads of the engine's tests, schedule and renders (0: one "
                   "per core; at most 8, renders at most 4); the tensor is the same on any number")
      ->check(CLI::Range(0, core::kMostThreads))
      ->capture_default_str();
}

CLI::Option* AddNoiseRelativeOption(CLI::App* cmd, double* relative) {
  return cmd
      ->add_option("--noise-relative", *relative,
                   ".npy scenes: Gaussian noise added to every capture, as a fraction of the "
                   "brightest floodlit pixel (built-in scenes use the virtual camera's noise model)")
      ->check(kNonNegative)
      ->capture_default_str();
}

CLI::Option* AddNoiseSeedOption(CLI::App* cmd, uint64_t* seed) {
  return cmd->add_option("--seed", *seed, "Noise seed: the same seed gives the same captures")
      ->capture_default_str();
}

}  // namespace sp::app

// Benchmark of self-validation's draws on the foreign scene family: for each member, one
// acquisition at the defaults, then the point-light estimate from 12 validation captures under
// many validation seeds, with point light drawn uniformly and by brightness strata. Prints, per
// member and per draw, the factor between estimate and truth (median and 90th percentile over
// the seeds) and the RMS of log(estimate / truth). Not a test: it asserts nothing.
//
//   validation_bench [--size 64x64] [--members 6] [--family-seed 101] [--noise-relative R]
//                    [--seeds 16] [--captures 12]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/eval/self_validation.h"
#include "tests/bench/bench_args.h"
#include "tests/support/foreign_scenes.h"

namespace {

using namespace sp::core;

int Usage(const char* argv0) {
  std::fprintf(
      stderr,
      "usage: %s [--size WxH] [--members N] [--family-seed S] [--noise-relative R] [--seeds K]\n"
      "          [--captures C]\n",
      argv0);
  return 2;
}

struct Spread {
  double median = 0, p90 = 0, rms_log = 0;
};

// |log(estimate / truth)| over the seeds; an estimate of 0 or none counts as a factor of 100.
Spread Factors(std::vector<double> log_factors) {
  std::sort(log_factors.begin(), log_factors.end());
  Spread s;
  const size_t n = log_factors.size();
  s.median = std::exp(log_factors[n / 2]);
  s.p90 = std::exp(log_factors[size_t(0.9 * double(n - 1) + 0.5)]);
  for (double x : log_factors) s.rms_log += x * x;
  s.rms_log = std::sqrt(s.rms_log / double(n));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int width = 64, height = 64, members = 6, seeds = 16, captures = 12;
  uint64_t family_seed = 101;
  double noise_relative = -1;  // -1: each member's drawn noise
  const bool parsed = sp::bench::ParseArgs(
      argc, argv,
      {{"--size", [&](const std::string& v) { sp::bench::ParseSize(v, width, height); }},
       {"--members", [&](const std::string& v) { members = std::stoi(v); }},
       {"--family-seed", [&](const std::string& v) { family_seed = std::stoull(v); }},
       {"--noise-relative", [&](const std::string& v) { noise_relative = std::stod(v); }},
       {"--seeds", [&](const std::string& v) { seeds = std::stoi(v); }},
       {"--captures", [&](const std::string& v) { captures = std::stoi(v); }}});
  if (!parsed) return Usage(argv[0]);
  if (members < 1 || seeds < 1 || captures < 1 || width < 1 || height < 1) return Usage(argv[0]);
  std::printf("foreign family %llu, %d members at %dx%d, %d point captures, %d validation seeds\n",
              static_cast<unsigned long long>(family_seed), members, width, height, captures,
              seeds);
  std::printf("%-6s %9s %10s | %-28s | %-28s\n", "member", "noise", "truth",
              "uniform: median p90 rms-log", "strata: median p90 rms-log");
  std::vector<double> all_uniform, all_strata;
  for (int k = 0; k < members; ++k) {
    sp::foreign::ForeignSceneParams p = sp::foreign::Draw(family_seed, k, width, height, 3);
    if (noise_relative >= 0) p.noise_relative = noise_relative;
    DenseMeasurement m = sp::foreign::MakeForeignMeasurement(p);
    const AcquisitionResult r = Acquire(m, {});
    const double truth = r.error.of(LightClass::kPoint).rms;
    Spread spread[2];
    for (int strata = 0; strata < 2; ++strata) {
      std::vector<double> logs;
      for (int s = 0; s < seeds; ++s) {
        ValidationOptions vo;
        vo.captures = captures;
        vo.classes = {LightClass::kPoint};
        vo.brightness_strata = strata == 1;
        vo.seed = 1000 + uint64_t(s);
        vo.first_sequence = r.patterns + int64_t(s) * captures;
        const ValidationReport v = SelfValidate(m, *r.tensor, vo);
        const double e = v.classes.empty() ? -1 : v.classes[0].estimate;
        logs.push_back(e > 0 && truth > 0 ? std::abs(std::log(e / truth)) : std::log(100.0));
      }
      (strata ? all_strata : all_uniform)
          .insert((strata ? all_strata : all_uniform).end(), logs.begin(), logs.end());
      spread[strata] = Factors(logs);
    }
    std::printf("%-6d %9.2g %9.2f%% | %8.2f %6.2f %9.2f    | %8.2f %6.2f %9.2f\n", k,
                p.noise_relative, 100 * truth, spread[0].median, spread[0].p90, spread[0].rms_log,
                spread[1].median, spread[1].p90, spread[1].rms_log);
    std::fflush(stdout);
  }
  const Spread u = Factors(all_uniform), s = Factors(all_strata);
  std::printf("all    %9s %10s | %8.2f %6.2f %9.2f    | %8.2f %6.2f %9.2f\n", "", "", u.median,
              u.p90, u.rms_log, s.median, s.p90, s.rms_log);
  return 0;
}

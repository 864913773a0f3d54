// Benchmark of the acquisition engine on the foreign scene family (tests/support: dense scenes
// made by a renderer of their own, drawn at random): prints, per member, the patterns against
// brute force and the error by class of light, then the distribution (median, 90th percentile,
// worst) of each class's error, of the patterns, and of the validation estimate against the truth.
// With --decompose 1, also where each member's point-light error lies: the RMS over all rays of
// the part of ||T_hat[:,j] - T[:,j]|| / ||T[:,j]|| that each kind of leaf holds (the parts add
// in quadrature to the whole). With --without-band R, each member's entries within R rays
// (Chebyshev, in the ray image) of the diagonal are taken out of the scene before it is measured,
// at the full scene's noise: the patterns the hierarchy would still take for the rest if the
// direct band were known beforehand at no cost (an oracle, for judging a band scan). Not a
// test: it asserts nothing and prints figures.
//
//   foreign_bench [--size 64x64] [--members 12] [--family-seed 1] [--channels 3]
//                 [--tolerance X] [--significance K] [--corrected 0|1] [--validate K]
//                 [--noise-relative R] [--pooled-test 0|1] [--decompose 0|1]
//                 [--keep-dim 0|1] [--shrink 0|1] [--shrink-totals 0|1] [--rescale 0|1]
//                 [--bounds 0|1]
//                 [--unlit-child never|when-needed|always] [--without-band R]

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/engine/light_classes.h"
#include "core/eval/self_validation.h"
#include "tests/bench/bench_args.h"
#include "tests/support/foreign_scenes.h"

namespace {

using namespace sp::core;

struct Row {
  double point, line, edge, broad, floodlit, entrywise, indirect;
  double patterns, ratio, estimate, truth;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[size_t(q * double(v.size() - 1) + 0.5)];
}

// Median, 90th percentile (of the worse side), worst and best; `higher_is_better` for ratios.
void Distribution(const char* what, const std::vector<Row>& rows, double Row::*field, double scale,
                  const char* unit, bool higher_is_better = false) {
  std::vector<double> v;
  for (const Row& r : rows)
    if (r.*field >= 0) v.push_back(r.*field * scale);
  if (v.empty()) return;
  const double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
  std::printf("  %-22s median %8.3f%s  p90 %8.3f%s  worst %8.3f%s  best %8.3f%s\n", what, Quantile(v, 0.5), unit,
              Quantile(v, higher_is_better ? 0.1 : 0.9), unit, higher_is_better ? lo : hi, unit,
              higher_is_better ? hi : lo, unit);
}

// The leaves by kind, for the point-error decomposition.
constexpr int kLeafKinds = 5;
constexpr const char* kLeafKindNames[kLeafKinds] = {"pixel", "rank-1 one ray wide", "rank-1 <= 4x4",
                                                    "rank-1 larger", "empty"};

int LeafKind(const Node& n, int64_t size_a, int64_t size_b) {
  if (n.kind == NodeKind::kPixel) return 0;
  if (n.kind == NodeKind::kEmpty) return 4;
  if (size_a == 1 || size_b == 1) return 1;
  return size_a <= 16 && size_b <= 16 ? 2 : 3;
}

// Per kind of leaf: the RMS over all rays j of sqrt(e_kind(j)) / ||T[:,j]||, e_kind(j) the squared
// error of column j's entries that leaves of that kind hold (mirrors included). Rays whose
// column is black are left out. Unresolved nodes (a stopped run) count as their kind's estimate.
std::array<double, kLeafKinds> PointErrorByLeaf(const HierarchicalTensor& t, const DenseTransport& exact) {
  const int64_t n = t.rays();
  const int C = t.channels(), w = t.width();
  std::vector<std::array<double, kLeafKinds>> err(static_cast<size_t>(n));
  for (auto& e : err) e.fill(0.0);
  std::vector<double> norm2(static_cast<size_t>(n), 0.0);
  for (int c = 0; c < C; ++c)
    for (int64_t j = 0; j < n; ++j) norm2[size_t(j)] += double(exact.channel[size_t(c)].col(j).squaredNorm());
  auto rays = [w](const Block& b) {
    std::vector<int64_t> r;
    for (int y = 0; y < b.h; ++y)
      for (int x = 0; x < b.w; ++x) r.push_back(int64_t(b.y + y) * w + b.x + x);
    return r;
  };
  const std::vector<float>& f = t.factors();
  for (const Node& node : t.nodes()) {
    if (node.kind == NodeKind::kSubdivided) continue;
    const std::vector<int64_t> ra = rays(t.tree().block(node.a)), rb = rays(t.tree().block(node.b));
    const int64_t na = int64_t(ra.size()), nb = int64_t(rb.size());
    const int kind = LeafKind(node, na, nb);
    for (int c = 0; c < C; ++c) {
      const Eigen::MatrixXf& x = exact.channel[size_t(c)];
      for (int64_t i = 0; i < na; ++i)
        for (int64_t j = 0; j < nb; ++j) {
          double est = 0;
          if (node.kind == NodeKind::kPixel)
            est = double(f[size_t(node.factor + c)]);
          else if (node.kind != NodeKind::kEmpty && node.factor >= 0)
            est = double(f[size_t(node.factor + c * na + i)]) * double(f[size_t(node.factor + na * C + c * nb + j)]);
          const int64_t ri = ra[size_t(i)], rj = rb[size_t(j)];
          const double d = est - double(x(ri, rj));
          err[size_t(rj)][size_t(kind)] += d * d;
          if (node.a != node.b) {
            const double dm = est - double(x(rj, ri));
            err[size_t(ri)][size_t(kind)] += dm * dm;
          }
        }
    }
  }
  std::array<double, kLeafKinds> out{};
  int64_t counted = 0;
  for (int64_t j = 0; j < n; ++j) {
    if (!(norm2[size_t(j)] > 0)) continue;
    ++counted;
    for (int k = 0; k < kLeafKinds; ++k) out[size_t(k)] += err[size_t(j)][size_t(k)] / norm2[size_t(j)];
  }
  for (double& v : out) v = counted > 0 ? std::sqrt(v / double(counted)) : 0.0;
  return out;
}

// Takes the entries of T within `radius` rays (Chebyshev, in the ray image) of the diagonal out
// of `t`; returns their share of T's energy (sum of squares) and of its total (sum).
std::pair<double, double> RemoveBand(DenseTransport& t, int radius) {
  const int W = t.width;
  double band2 = 0, all2 = 0, band = 0, all = 0;
  for (Eigen::MatrixXf& x : t.channel)
    for (Eigen::Index j = 0; j < x.cols(); ++j)
      for (Eigen::Index i = 0; i < x.rows(); ++i) {
        const double v = double(x(i, j));
        all2 += v * v;
        all += v;
        if (std::abs(int(i % W) - int(j % W)) <= radius && std::abs(int(i / W) - int(j / W)) <= radius) {
          band2 += v * v;
          band += v;
          x(i, j) = 0;
        }
      }
  return {all2 > 0 ? band2 / all2 : 0.0, all > 0 ? band / all : 0.0};
}

int Usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--size WxH] [--members N] [--family-seed S] [--channels 1|3] [--tolerance X]\n"
               "          [--significance K] [--corrected 0|1] [--validate K] [--noise-relative R]\n"
               "          [--pooled-test 0|1] [--decompose 0|1] [--keep-dim 0|1] [--shrink 0|1]\n"
               "          [--shrink-totals 0|1] [--rescale 0|1] [--bounds 0|1]\n"
               "          [--unlit-child never|when-needed|always] [--without-band R]\n",
               argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int width = 64, height = 64, members = 12, channels = 3, validate = 32, without_band = -1;
  uint64_t family_seed = 1;
  double noise_relative = -1;  // -1: each member's drawn noise
  bool decompose = false;
  AcquisitionOptions options;
  const bool parsed = sp::bench::ParseArgs(
      argc, argv,
      {{"--size", [&](const std::string& v) { sp::bench::ParseSize(v, width, height); }},
       {"--members", [&](const std::string& v) { members = std::stoi(v); }},
       {"--family-seed", [&](const std::string& v) { family_seed = std::stoull(v); }},
       {"--channels", [&](const std::string& v) { channels = std::stoi(v); }},
       {"--tolerance", [&](const std::string& v) { options.test.tolerance = std::stod(v); }},
       {"--corrected", [&](const std::string& v) { options.test.corrected = v == "1"; }},
       {"--significance", [&](const std::string& v) { options.test.significance = std::stod(v); }},
       {"--shrink", [&](const std::string& v) { options.shrink_children = v == "1"; }},
       {"--shrink-totals", [&](const std::string& v) { options.shrink_keeps_totals = v == "1"; }},
       {"--keep-dim", [&](const std::string& v) { options.keep_dim_light = v == "1"; }},
       {"--rescale", [&](const std::string& v) { options.rescale_sides = v == "1"; }},
       {"--bounds", [&](const std::string& v) { options.prune_by_bounds = v == "1"; }},
       {"--unlit-child",
        [&](const std::string& v) {
          if (v != "when-needed" && v != "always" && v != "never") throw std::invalid_argument(v);
          options.unlit_child = v == "always"  ? UnlitChild::kAlways
                                : v == "never" ? UnlitChild::kNever
                                               : UnlitChild::kWhenNeeded;
        }},
       {"--decompose", [&](const std::string& v) { decompose = v == "1"; }},
       {"--without-band", [&](const std::string& v) { without_band = std::stoi(v); }},
       {"--validate", [&](const std::string& v) { validate = std::stoi(v); }},
       {"--pooled-test", [&](const std::string& v) { options.test.per_child = v == "0"; }},
       {"--noise-relative", [&](const std::string& v) { noise_relative = std::stod(v); }}});
  if (!parsed) return Usage(argv[0]);
  try {
    options.Check();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return Usage(argv[0]);
  }
  const char* unlit = options.unlit_child == UnlitChild::kAlways       ? ", one child of each block unlit"
                      : options.unlit_child == UnlitChild::kWhenNeeded ? ", a child unlit where a level needs it"
                                                                       : "";
  std::printf("foreign family %llu, %d members at %dx%d, %d channel(s), tolerance %g, significance %g%s, %s rank-1 "
              "test%s%s%s%s\n",
              static_cast<unsigned long long>(family_seed), members, width, height, channels, options.test.tolerance,
              options.test.significance, options.test.corrected ? " (shared over images)" : "",
              options.test.per_child ? "per-child" : "pooled",
              options.keep_dim_light ? ", dim children kept together" : ", dim children culled one by one",
              !options.shrink_children         ? ""
              : options.shrink_keeps_totals ? ", children's profiles shrunk toward the parent's"
                                            : ", children shrunk toward the parent",
              options.rescale_sides ? ", sides scaled to the combined total" : "", unlit);
  if (options.prune_by_bounds) std::printf("child pairs below the noise by their bounds left out\n");
  if (without_band >= 0)
    std::printf("entries within %d rays of the diagonal taken out of each scene, noise as the whole scene's\n",
                without_band);
  std::printf("%-58s %8s %7s %8s %8s %8s %8s %8s %9s %9s %9s\n", "member", "patterns", "ratio", "point",
              "line", "edge", "broad", "floodlit", "entrywise", "estimate", "truth");
  std::vector<Row> rows;
  for (int k = 0; k < members; ++k) {
    sp::foreign::ForeignSceneParams p = sp::foreign::Draw(family_seed, k, width, height, channels);
    if (noise_relative >= 0) p.noise_relative = noise_relative;
    DenseMeasurement m = sp::foreign::MakeForeignMeasurement(p);
    if (without_band >= 0) {
      DenseTransport t = m.transport();
      const auto [energy, total] = RemoveBand(t, without_band);
      std::printf("  the band holds %.2f%% of the energy and %.2f%% of the total\n", 100 * energy, 100 * total);
      DenseMeasurementOptions mo;
      mo.noise_sigma = sp::foreign::NoiseSigma(m.transport(), p.noise_relative);
      mo.seed = p.seed;
      m = DenseMeasurement(std::move(t), mo);
    }
    const AcquisitionResult r = Acquire(m, options);
    ValidationReport v;
    if (validate > 0) {
      ValidationOptions vo;
      vo.captures = validate;
      vo.first_sequence = r.patterns;
      v = SelfValidate(m, *r.tensor, vo, &r.error);
    }
    const ErrorByClass& e = r.error;
    Row row{e.of(LightClass::kPoint).rms, e.of(LightClass::kLine).rms, e.of(LightClass::kEdge).rms, e.broad,
            e.of(LightClass::kFloodlit).rms, e.entrywise, e.indirect, double(r.patterns),
            double(r.brute_force_patterns) / double(r.patterns), v.estimate, v.truth};
    rows.push_back(row);
    // Percent, or "-" for a figure the run does not have (no validation, no ground truth).
    auto pct = [](double x) {
      char buf[32];
      if (x < 0)
        std::snprintf(buf, sizeof buf, "%9s", "-");
      else
        std::snprintf(buf, sizeof buf, "%8.2f%%", 100 * x);
      return std::string(buf);
    };
    std::printf("%-58s %8lld %6.2fx %7.2f%% %7.2f%% %7.2f%% %7.2f%% %7.2f%% %s %s %s\n",
                sp::foreign::Describe(p).c_str(), static_cast<long long>(r.patterns), row.ratio, 100 * row.point,
                100 * row.line, 100 * row.edge, 100 * row.broad, 100 * row.floodlit, pct(row.entrywise).c_str(),
                pct(row.estimate).c_str(), pct(row.truth).c_str());
    if (decompose) {
      const std::array<double, kLeafKinds> parts = PointErrorByLeaf(*r.tensor, m.transport());
      std::printf("  point error by leaf:");
      for (int i = 0; i < kLeafKinds; ++i) std::printf(" %s %.2f%%%s", kLeafKindNames[i], 100 * parts[size_t(i)], i + 1 < kLeafKinds ? "," : "");
      const TensorCounts counts = r.tensor->counts();
      std::printf(" (leaves: %lld pixel, %lld rank-1, %lld empty)\n", static_cast<long long>(counts.pixel),
                  static_cast<long long>(counts.rank1), static_cast<long long>(counts.empty));
    }
    std::fflush(stdout);
  }
  std::printf("distribution over %d members:\n", members);
  Distribution("patterns", rows, &Row::patterns, 1, "");
  Distribution("fewer than brute force", rows, &Row::ratio, 1, "x", true);
  Distribution("point error", rows, &Row::point, 100, "%");
  Distribution("line error", rows, &Row::line, 100, "%");
  Distribution("edge error", rows, &Row::edge, 100, "%");
  Distribution("broad error", rows, &Row::broad, 100, "%");
  Distribution("floodlit error", rows, &Row::floodlit, 100, "%");
  Distribution("entry-wise error", rows, &Row::entrywise, 100, "%");
  Distribution("indirect-only error", rows, &Row::indirect, 100, "%");
  std::vector<double> agreement;
  for (const Row& r : rows)
    if (r.estimate > 0 && r.truth > 0) agreement.push_back(std::max(r.estimate / r.truth, r.truth / r.estimate));
  if (!agreement.empty())
    std::printf("  validation estimate against truth: median factor %.2f, worst factor %.2f\n",
                Quantile(agreement, 0.5), *std::max_element(agreement.begin(), agreement.end()));
  return 0;
}

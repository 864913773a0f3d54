#include "core/eval/self_validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "core/base/check.h"
#include "core/base/format.h"

namespace sp::core {

void ValidationOptions::Check(int64_t rays) const {
  CheckOption(captures >= 0, "captures", ">= 0", captures);
  // With as many captures as rays, brute force would measure T exactly.
  CheckOption(
      captures <= rays, "captures",
      "at most the rays (" + std::to_string(rays) + "), where brute force measures T exactly",
      captures);
  CheckOption(captures == 0 || !classes.empty(), "classes",
              "one class of light or more when captures > 0", std::string("none"));
  for (LightClass c : classes)
    CheckOption(
        c != LightClass::kFloodlit, "classes",
        "classes other than floodlit (the acquisition's own first capture cannot validate it)",
        std::string(LightClassName(c)));
  CheckOption(first_sequence >= 0, "first_sequence", ">= 0", first_sequence);
}

namespace {

// One validation pattern's figures: relative error squared (noise removed), and the noise
// floor squared, both relative to the capture's signal energy; the share of its class that the
// pattern stands for, and its stratum.
struct Sample {
  double error2 = 0;
  double floor2 = 0;
  double weight = 1;
  int stratum = 0;
};

// The weighted RMS of the picked samples' errors (or floors).
double Rms(const std::vector<Sample>& s, const std::vector<size_t>& pick, double Sample::*field) {
  double sum = 0, weights = 0;
  for (size_t i : pick) {
    sum += s[i].weight * s[i].*field;
    weights += s[i].weight;
  }
  return weights > 0 ? std::sqrt(sum / weights) : -1;
}

// The estimate over the samples with a 5%-95% bootstrap interval that resamples within each
// stratum (fixed seed: repeatable).
void Summarise(const std::vector<Sample>& s, ClassEstimate& e) {
  e.captures = int64_t(s.size());
  if (s.empty()) return;
  std::vector<size_t> all(s.size());
  std::map<int, std::vector<size_t>> strata;
  for (size_t i = 0; i < s.size(); ++i) {
    all[i] = i;
    strata[s[i].stratum].push_back(i);
  }
  e.estimate = Rms(s, all, &Sample::error2);
  e.noise_floor = Rms(s, all, &Sample::floor2);
  // One pattern has no spread to resample: no interval.
  if (s.size() < 2) return;
  // A stratum with one scored pattern is resampled together with the next brighter one (or,
  // the brightest, with the next dimmer), so that its pattern's uncertainty shows.
  while (strata.size() > 1) {
    auto lone = std::find_if(strata.begin(), strata.end(), [](const auto& st) { return st.second.size() < 2; });
    if (lone == strata.end()) break;
    auto with = lone == strata.begin() ? std::next(lone) : std::prev(lone);
    with->second.insert(with->second.end(), lone->second.begin(), lone->second.end());
    strata.erase(lone);
  }
  std::mt19937_64 rng(7);
  std::vector<double> boot(1000);
  std::vector<size_t> pick;
  pick.reserve(s.size());
  for (double& b : boot) {
    pick.clear();
    for (const auto& [stratum, members] : strata)
      for (size_t k = 0; k < members.size(); ++k) pick.push_back(members[size_t(rng() % members.size())]);
    b = Rms(s, pick, &Sample::error2);
  }
  std::sort(boot.begin(), boot.end());
  e.low = boot[size_t(0.05 * double(boot.size()))];
  e.high = boot[size_t(0.95 * double(boot.size())) - 1];
}

// Point and line probes go out as one lit block, the others as their image.
Pattern ToPattern(const ClassPattern& probe) {
  return probe.image.size() == 0 ? Pattern::Blocks({probe.lit}) : Pattern::Full(probe.image);
}

// A validation probe with the share of its class it stands for and its stratum.
struct Draw {
  ClassPattern probe;
  double weight = 1;
  int stratum = 0;
};

// `count` point or line probes drawn by brightness strata. The candidates (rays, or rows and
// columns) are ranked by the light they send out, from the model's floodlit image; the brightest
// half forms one stratum, the next quarter another, and so on down to the dimmest, which holds
// at most half of what one uniform draw stands for. Each stratum gets one draw and the rest go
// in proportion to size, without replacement. Dim light is where a tensor's relative error is
// largest (its noise is relative to the brightest pixel of the patterns it was measured with),
// and a uniform draw of a few probes misses it when it is a few percent of the rays; each
// probe's weight (its stratum's share over the stratum's draws) keeps the estimate that of a
// uniform draw.
// Without `strata_on`, one stratum: a uniform draw.
std::vector<Draw> StratifiedDraws(LightClass cls, int count, const Image& floodlit, int W, int H, bool strata_on,
                                  std::mt19937_64& rng) {
  std::vector<Block> candidates;
  std::vector<double> light;
  auto ray_light = [&](int x, int y) { return double(floodlit.row(int64_t(y) * W + x).sum()); };
  if (cls == LightClass::kPoint) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        candidates.push_back({x, y, 1, 1});
        light.push_back(ray_light(x, y));
      }
  } else {
    for (int y = 0; y < H; ++y) {
      candidates.push_back({0, y, W, 1});
      double sum = 0;
      for (int x = 0; x < W; ++x) sum += ray_light(x, y);
      light.push_back(sum);
    }
    for (int x = 0; x < W; ++x) {
      candidates.push_back({x, 0, 1, H});
      double sum = 0;
      for (int y = 0; y < H; ++y) sum += ray_light(x, y);
      light.push_back(sum);
    }
  }
  const int64_t n = int64_t(candidates.size());
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[size_t(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return light[size_t(a)] > light[size_t(b)]; });
  // Strata from the brightest: [0, n/2), [n/2, 3n/4), ...; the last takes the rest, and holds
  // at most 1/(2 count) of the candidates: half what one uniform draw stands for. At most one
  // stratum per draw.
  std::vector<int64_t> edges{0};
  while (strata_on && int(edges.size()) < count) {
    const int64_t left = n - edges.back();
    if (left < 2 || 2 * int64_t(count) * left <= n) break;
    edges.push_back(edges.back() + left / 2);
  }
  edges.push_back(n);
  const int strata = int(edges.size()) - 1;
  // One draw per stratum, the others shared out in proportion to the strata's sizes (largest
  // remainder), so that where the error does not depend on brightness the estimate is nearly
  // as steady as a uniform draw's.
  std::vector<int> draws(size_t(strata), 1);
  {
    const int spare = count - strata;
    std::vector<std::pair<double, int>> remainders;
    int given = 0;
    for (int k = 0; k < strata; ++k) {
      const double quota = double(spare) * double(edges[size_t(k) + 1] - edges[size_t(k)]) / double(n);
      draws[size_t(k)] += int(quota);
      given += int(quota);
      remainders.push_back({-(quota - std::floor(quota)), k});
    }
    std::sort(remainders.begin(), remainders.end());
    for (int r = 0; r < spare - given; ++r) ++draws[size_t(remainders[size_t(r)].second)];
  }
  std::vector<Draw> out;
  for (int k = 0; k < strata; ++k) {
    std::vector<int64_t> members(order.begin() + edges[size_t(k)], order.begin() + edges[size_t(k) + 1]);
    const int64_t size = int64_t(members.size());
    const int taken = int(std::min<int64_t>(draws[size_t(k)], size));
    for (int d = 0; d < taken; ++d) {
      const size_t j = size_t(d) + size_t(rng() % uint64_t(size - d));
      std::swap(members[size_t(d)], members[j]);
      Draw draw;
      draw.probe.cls = cls;
      draw.probe.lit = candidates[size_t(members[size_t(d)])];
      draw.weight = double(size) / double(n) / double(taken);
      draw.stratum = k;
      out.push_back(std::move(draw));
    }
  }
  return out;
}

// The validation probes in capture order (the classes round robin, as DrawProbes), point and
// line light drawn by brightness strata, the other classes uniformly at random.
std::vector<Draw> ValidationDraws(const ValidationOptions& o, const Image& floodlit, int W, int H) {
  std::map<LightClass, int> counts;
  for (int k = 0; k < o.captures; ++k) ++counts[o.classes[size_t(k) % o.classes.size()]];
  std::mt19937_64 rng(o.seed);
  std::map<LightClass, std::vector<Draw>> drawn;
  for (const auto& [cls, count] : counts) {
    if (cls == LightClass::kPoint || cls == LightClass::kLine) {
      drawn[cls] = StratifiedDraws(cls, count, floodlit, W, H, o.brightness_strata, rng);
    } else {
      for (ClassPattern& p : DrawProbes(W, H, {cls}, count, rng())) drawn[cls].push_back({std::move(p), 1.0 / count, 0});
    }
  }
  std::map<LightClass, size_t> next;
  std::vector<Draw> out;
  for (int k = 0; k < o.captures; ++k) {
    const LightClass cls = o.classes[size_t(k) % o.classes.size()];
    std::vector<Draw>& d = drawn[cls];
    if (next[cls] < d.size()) out.push_back(std::move(d[next[cls]++]));
  }
  return out;
}

}  // namespace

// Captures `pattern` again and holds the difference from `first` against the claimed noise.
static void NoiseCheck(Measurement& m, Pattern pattern, const Capture& first, const ValidationOptions& o,
                ValidationReport& report) {
  pattern.sequence = o.first_sequence + int64_t(o.captures);
  const Capture again = m.Acquire(pattern);
  if (again.value.rows() != first.value.rows() || again.value.cols() != first.value.cols() ||
      again.variance.rows() != first.value.rows() || again.variance.cols() != first.value.cols() ||
      !AllFinite(again.value) || !AllFinite(again.variance) || (again.variance.array() < 0).any())
    throw MeasurementError("the validation's noise check capture is not finite or has the wrong size; rejected");
  ++report.noise_check_captures;
  report.capture_s += again.simulated_s;
  // The lit pixels, chosen by their light and not by the claimed noise (a claim 100 times too
  // large would otherwise leave no pixel "above the noise" to check it with).
  const double top = 0.5 * (first.value + again.value).maxCoeff();
  double diff = 0, claimed = 0;
  int64_t used = 0;
  for (Eigen::Index i = 0; i < first.value.size(); ++i) {
    const double a = first.value.data()[i], b = again.value.data()[i];
    const double va = first.variance.data()[i], vb = again.variance.data()[i];
    const bool flagged = (first.saturated.size() == first.value.size() && first.saturated.data()[i]) ||
                         (again.saturated.size() == again.value.size() && again.saturated.data()[i]);
    if (flagged || !(va > 0) || !(vb > 0) || !(0.5 * (a + b) >= 0.05 * top)) continue;
    diff += (a - b) * (a - b);
    claimed += va + vb;
    ++used;
  }
  report.noise_check_pixels = used;
  if (used < 16 || !(claimed > 0)) return;
  if (diff == 0) {
    // Bit for bit the same: the measurement repeats exactly (a screen grab, a noise-free
    // simulation). Its claimed variance is rounding, or a model's, which no repeat can show.
    report.noise_check_identical = true;
    return;
  }
  report.noise_ratio = diff / claimed;
  const double f = o.noise_check_factor;
  if (report.noise_ratio > f || report.noise_ratio < 1 / f) {
    report.suspect = true;
    report.suspect_reason = Format(
        "two captures of the same pattern differ by %.3g times the noise the measurement claims "
        "(in standard deviations; 1 is right): the camera's noise is not what the rig assumes, so "
        "the acquisition's tests rested on a wrong noise and the tensor is suspect; measure the "
        "camera's noise (the calibration's noise step) and acquire again",
        std::sqrt(report.noise_ratio));
  }
}

ValidationReport SelfValidate(Measurement& m, const HierarchicalTensor& tensor,
                              const ValidationOptions& o, const ErrorByClass* truth,
                              const std::function<void(const ValidationSample&)>& on_sample) {
  if (tensor.width() != m.width() || tensor.height() != m.height() || tensor.channels() != m.channels())
    throw std::invalid_argument("the tensor's size does not match the measurement");
  return SelfValidate(m, [&](const Image& p) { return tensor.Render(p); }, o, truth, on_sample);
}

ValidationReport SelfValidate(Measurement& m, const std::function<Image(const Image&)>& render,
                              const ValidationOptions& o, const ErrorByClass* truth,
                              const std::function<void(const ValidationSample&)>& on_sample) {
  const int W = m.width(), H = m.height(), C = m.channels();
  const int64_t n = int64_t(W) * H;
  o.Check(n);
  ValidationReport report;
  const std::vector<Draw> draws =
      o.captures > 0 ? ValidationDraws(o, render(Image::Ones(n, 1)), W, H) : std::vector<Draw>{};
  // The brightest validation capture, for the noise check.
  Pattern brightest;
  Capture brightest_capture;
  double brightest_sum = 0;
  std::map<LightClass, std::vector<Sample>> samples;
  std::map<LightClass, int64_t> below_noise;
  std::map<LightClass, double> weight_drawn, weight_unscored;
  for (LightClass c : o.classes) samples[c];
  for (size_t k = 0; k < draws.size(); ++k) {
    const ClassPattern& probe = draws[k].probe;
    const Image lit = probe.Rasterize(W, H);
    Pattern pattern = ToPattern(probe);
    pattern.sequence = o.first_sequence + int64_t(k);
    Image prediction = render(lit);
    if (prediction.rows() != n || prediction.cols() != C)
      throw std::invalid_argument("the model's image has the wrong size for the measurement");
    if (m.wants_prediction()) pattern.predicted = prediction;
    ValidationSample vs{probe, m.Acquire(pattern), std::move(prediction), draws[k].weight};
    const std::string where = "validation capture " + std::to_string(k + 1);
    if (vs.capture.value.rows() != n || vs.capture.value.cols() != C ||
        vs.capture.variance.rows() != n || vs.capture.variance.cols() != C)
      throw MeasurementError(where + ": the image has the wrong size");
    if (!AllFinite(vs.capture.value) || !AllFinite(vs.capture.variance) ||
        (vs.capture.variance.array() < 0).any())
      throw MeasurementError(where + ": non-finite values or a negative noise variance; rejected");
    ++report.captures;
    report.capture_s += vs.capture.simulated_s;
    // E ||q - m||^2 = ||q - T p||^2 + sum var, and E ||m||^2 = ||T p||^2 + sum var.
    const double noise = vs.capture.variance.sum();
    const double raw = (vs.prediction - vs.capture.value).squaredNorm();
    const double signal = vs.capture.value.squaredNorm() - noise;
    // Only patterns whose light stands clear of the noise (3 sigma of the energy) are scored.
    const double sigma_energy = std::sqrt(2 * vs.capture.variance.array().square().sum() +
                                          4 * (vs.capture.value.array().square() * vs.capture.variance.array()).sum());
    weight_drawn[probe.cls] += draws[k].weight;
    if (signal > 3 * sigma_energy && signal > 0)
      samples[probe.cls].push_back(
          {std::max(0.0, raw - noise) / signal, noise / signal, draws[k].weight, draws[k].stratum});
    else {
      ++below_noise[probe.cls];
      weight_unscored[probe.cls] += draws[k].weight;
    }
    if (o.noise_check && vs.capture.value.sum() > brightest_sum) {
      brightest_sum = vs.capture.value.sum();
      brightest = pattern;
      brightest_capture = vs.capture;
    }
    if (on_sample) on_sample(vs);
  }
  if (o.noise_check && brightest_sum > 0) NoiseCheck(m, brightest, brightest_capture, o, report);
  for (auto& [cls, s] : samples) {
    ClassEstimate e;
    e.cls = cls;
    Summarise(s, e);
    e.below_noise = below_noise[cls];
    if (weight_drawn[cls] > 0) e.unscored_share = weight_unscored[cls] / weight_drawn[cls];
    if (truth && truth->valid()) e.truth = truth->of(cls).rms;
    if (e.estimate >= 0 && e.estimate > report.estimate) {
      report.estimate = e.estimate;
      report.low = e.low;
      report.high = e.high;
      report.noise_floor = e.noise_floor;
    }
    if (e.truth >= 0) report.truth = std::max(report.truth, e.truth);
    report.classes.push_back(e);
  }
  return report;
}

}  // namespace sp::core

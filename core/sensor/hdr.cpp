#include "core/sensor/hdr.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

// The next pilot is at most this many times longer than the current one: close enough that
// the current pilot certifies it even for a dark pixel, long enough to certify the rest.
constexpr double kPilotChainRatio = 16;
constexpr int kMaxFrames = 16;

// Noise variance of one exposure's radiance estimate, with the shot-noise term evaluated at a
// measured value v that may be noisy and negative. The model is linear in the radiance, so an
// unbiased v gives an unbiased variance (clamping v at 0 would overstate the variance of dim
// pixels by several percent); the floor of half the read-noise variance only guards against
// an absurdly negative v.
double VarianceAt(double v, double exposure_us, const CameraModelOptions& o) {
  const double k = o.sensitivity_e_per_unit_us * exposure_us;
  const double floor_e2 = ElectronVariance(0, o);
  return std::max(v * k + floor_e2, 0.5 * floor_e2) / (k * k);
}

}  // namespace

std::vector<double> ExposurePlan::exposures_us(const CameraModelOptions& o) const {
  std::vector<double> t;
  for (int k : bracket_index) t.push_back(o.exposure_us(k));
  return t;
}

ExposurePlan FullBracket(const CameraModelOptions& o) {
  ExposurePlan p;
  p.bracket_index.resize(size_t(o.max_exposures));
  std::iota(p.bracket_index.begin(), p.bracket_index.end(), 0);
  p.full_bracket = true;
  return p;
}

ExposurePlan PlanExposures(double predicted_max, double predicted_min,
                           const CameraModelOptions& o) {
  if (!std::isfinite(predicted_max) || !(predicted_max > 0)) return FullBracket(o);
  const int last = o.max_exposures - 1;
  const double usable = o.usable_e();
  // The longest exposure that keeps the brightest pixel below the headroom (else the shortest).
  int need = last;
  for (int k = 0; k <= last; ++k)
    if (MeanElectrons(predicted_max, o.exposure_us(k), o) <= o.plan_headroom * usable) {
      need = k;
      break;
    }
  // The pilot: one step shorter, so that even the brightest pixel has a certified exposure that
  // is not its pilot (see MergeExposures).
  const int pilot = std::min(need + 1, last);
  // Longer exposures only as far as the dimmest pixel of interest needs.
  double dim = predicted_min;
  if (!std::isfinite(dim) || !(dim > 0) || dim > predicted_max) dim = predicted_max;
  int hi = need;
  while (hi > 0 && MeanElectrons(dim, o.exposure_us(hi), o) < o.plan_dim_fraction * usable) --hi;
  ExposurePlan p;
  for (int k = hi; k <= pilot; ++k) p.bracket_index.push_back(k);
  p.full_bracket = int(p.bracket_index.size()) == o.max_exposures;
  return p;
}

HdrImage MergeExposures(const std::vector<Frame>& frames, const CameraModelOptions& o) {
  if (frames.empty()) throw std::invalid_argument("MergeExposures needs at least one frame");
  if (frames.size() > size_t(kMaxFrames))
    throw std::invalid_argument("MergeExposures takes at most " + std::to_string(kMaxFrames) +
                                " frames, got " + std::to_string(frames.size()));
  const Eigen::Index rows = frames[0].dn.rows(), cols = frames[0].dn.cols();
  for (const Frame& f : frames) {
    if (f.dn.rows() != rows || f.dn.cols() != cols)
      throw std::invalid_argument("MergeExposures: the frames differ in size");
    if (!(f.exposure_us > 0) || !std::isfinite(f.exposure_us))
      throw std::invalid_argument("MergeExposures: an exposure time is not finite and > 0");
  }
  // Longest first.
  std::vector<size_t> order(frames.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return frames[a].exposure_us > frames[b].exposure_us; });
  const int n = int(frames.size());
  std::array<double, kMaxFrames> t{};
  std::array<const DnImage*, kMaxFrames> dn{};
  for (int j = 0; j < n; ++j) {
    t[size_t(j)] = frames[order[size_t(j)]].exposure_us;
    dn[size_t(j)] = &frames[order[size_t(j)]].dn;
    if (j > 0 && !(t[size_t(j)] < t[size_t(j - 1)]))
      throw std::invalid_argument("MergeExposures: two frames have the same exposure");
  }

  const int sat_dn = o.saturation_dn();
  const double z = o.certify_sigmas;
  // Room below saturation, less one DN so that rounding cannot reach the threshold.
  const double room_e = o.usable_e() - o.gain_e_per_dn;
  // Is an exposure of length t safe for a pixel of radiance at most `upper`?
  auto safe = [&](double upper, int j) {
    const double mean = MeanElectrons(upper, t[size_t(j)], o);
    return mean + z * std::sqrt(ElectronVariance(mean, o)) <= room_e;
  };
  // Smallest index (longest exposure) that a pilot of value `l` at index `cur` certifies;
  // certification is monotone in the exposure time, so it is a range [result, cur).
  // The pilot's upper bound takes its noise at the bound itself (shot noise grows with the
  // radiance), so that a pilot that came out low does not certify with a thin margin.
  auto certify = [&](double l, int cur) {
    const double tc = t[size_t(cur)];
    double upper = l + z * std::sqrt(RadianceVariance(l, tc, o));
    upper = l + z * std::sqrt(RadianceVariance(upper, tc, o));
    int a = cur;
    while (a > 0 && safe(upper, a - 1)) --a;
    return a;
  };

  HdrImage out;
  out.value.resize(rows, cols);
  out.variance.resize(rows, cols);
  out.saturated.setZero(rows, cols);
  std::array<double, kMaxFrames> x{};
  std::array<bool, kMaxFrames> sat{}, pilot{};
  for (Eigen::Index c = 0; c < cols; ++c) {
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (int j = 0; j < n; ++j) {
        const uint16_t d = (*dn[size_t(j)])(r, c);
        x[size_t(j)] = DnToRadiance(d, t[size_t(j)], o);
        sat[size_t(j)] = int(d) >= sat_dn;
        pilot[size_t(j)] = false;
      }
      int cur = n - 1;
      if (sat[size_t(cur)]) {
        // Saturated at every exposure: the shortest exposure's clip value is a lower bound.
        const double v = x[size_t(cur)];
        out.value(r, c) = v;
        out.variance(r, c) = v * v + RadianceVariance(v, t[size_t(cur)], o);
        out.saturated(r, c) = 1;
        ++out.saturated_count;
        continue;
      }
      // The pilot chain (see hdr.h): decisions read pilots only.
      pilot[size_t(cur)] = true;
      int best = cur;  // the longest unsaturated pilot
      double l = std::max(x[size_t(cur)], 0.0);
      int low = certify(l, cur);
      while (low > 0 && safe(l, low - 1)) {
        // A better pilot could certify longer exposures: the longest certified frame at most
        // kPilotChainRatio times longer and two frames up, leaving one certified in between.
        int next = -1;
        for (int j = low; j <= cur - 2; ++j)
          if (t[size_t(j)] <= kPilotChainRatio * t[size_t(cur)] * (1 + 1e-12)) {
            next = j;
            break;
          }
        if (next < 0) break;
        pilot[size_t(next)] = true;
        if (sat[size_t(next)]) break;  // certified yet saturated: excluded, and no better pilot
        cur = best = next;
        l = std::max(x[size_t(cur)], 0.0);
        low = std::min(low, certify(l, cur));
      }
      // Inverse-variance weights from the noise model at the pilots' combined value less one
      // deviation: a dark pixel's pilots are too noisy to tell read-noise-limited from
      // shot-noise-limited, and erring dark gives the long exposures their due weight.
      double pw = 0, px = 0;
      for (int j = 0; j < n; ++j)
        if (pilot[size_t(j)] && !sat[size_t(j)]) {
          const double wj = 1 / VarianceAt(x[size_t(j)], t[size_t(j)], o);
          pw += wj;
          px += wj * x[size_t(j)];
        }
      const double lw = std::max(px / pw - 1 / std::sqrt(pw), 0.0);
      double wsum = 0, acc = 0;
      std::array<double, kMaxFrames> w{};
      for (int j = low; j < n; ++j) {
        if (pilot[size_t(j)]) continue;
        if (sat[size_t(j)]) {
          ++out.dropped_count;
          continue;
        }
        w[size_t(j)] = 1 / RadianceVariance(lw, t[size_t(j)], o);
        wsum += w[size_t(j)];
        acc += w[size_t(j)] * x[size_t(j)];
      }
      if (wsum > 0) {
        const double v = acc / wsum;
        double var = 0;
        for (int j = low; j < n; ++j)
          if (w[size_t(j)] > 0) var += w[size_t(j)] * w[size_t(j)] * VarianceAt(v, t[size_t(j)], o);
        out.value(r, c) = v;
        out.variance(r, c) = var / (wsum * wsum);
      } else {
        // Nothing but the pilot is certified: the pixel is near saturation at the shortest
        // exposure taken, and the pilot alone is the estimate.
        const double v = x[size_t(best)];
        out.value(r, c) = v;
        out.variance(r, c) = VarianceAt(v, t[size_t(best)], o);
        ++out.pilot_only_count;
      }
    }
  }
  return out;
}

bool NeedsShorterExposure(const Frame& shortest, const CameraModelOptions& o) {
  const double threshold =
      o.dark_level_dn + o.extend_above_fraction * (o.saturation_dn() - o.dark_level_dn);
  return shortest.dn.size() > 0 && double(shortest.dn.maxCoeff()) > threshold;
}

HdrCapture CaptureHdr(const Image& radiance, const ExposurePlan& plan, const CameraModelOptions& o,
                      const NoiseSource& noise) {
  if (plan.bracket_index.empty())
    throw std::invalid_argument("CaptureHdr: the exposure plan is empty");
  for (size_t i = 0; i < plan.bracket_index.size(); ++i) {
    const int k = plan.bracket_index[i];
    if (k < 0 || k >= o.max_exposures || (i > 0 && k <= plan.bracket_index[i - 1]))
      throw std::invalid_argument(
          "CaptureHdr: the exposure plan must list distinct bracket indices in [0, " +
          std::to_string(o.max_exposures) + "), longest first");
  }
  HdrCapture cap;
  std::vector<Frame> frames;
  auto take = [&](int k) {
    NoiseStream stream = noise(k);
    frames.push_back(SimulateExposure(radiance, o.exposure_us(k), o, stream));
    cap.bracket_index.push_back(k);
  };
  for (int k : plan.bracket_index) take(k);
  cap.planned = int(plan.bracket_index.size());
  // Brighter than predicted: shorter exposures until the shortest has room, or the bracket ends.
  int last = plan.bracket_index.back();
  while (last + 1 < o.max_exposures && NeedsShorterExposure(frames.back(), o)) {
    take(++last);
    ++cap.extended;
  }
  cap.image = MergeExposures(frames, o);
  std::vector<double> times;
  for (const Frame& f : frames) times.push_back(f.exposure_us);
  cap.simulated_s = o.HdrSeconds(times);
  return cap;
}

}  // namespace sp::core

#include "core/engine/rank1_test.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/check.h"

namespace sp::core {

void Rank1TestOptions::Check() const {
  CheckOption(tolerance >= 0 && std::isfinite(tolerance), "tolerance", "a finite value >= 0",
              tolerance);
  CheckOption(rms_threshold >= 0 && std::isfinite(rms_threshold), "rms_threshold",
              "a finite value >= 0", rms_threshold);
  CheckOption(significance >= 0 && std::isfinite(significance), "significance",
              "a finite value >= 0", significance);
}

void Rank1Evidence::Add(const Image& measured, const Image& predicted, const Image& var,
                        const Image& weight, const Image& exclude) {
  const bool weighted = weight.size() == measured.size();
  const bool masked = exclude.size() == measured.size();
  for (Eigen::Index i = 0; i < measured.size(); ++i) {
    if (masked && exclude.data()[i] != 0) continue;
    const double m = measured.data()[i], d = m - predicted.data()[i], v = var.data()[i];
    const double w = weighted ? weight.data()[i] : 1.0;
    misfit2 += w * d * d;
    signal2 += w * m * m;
    // A noise-free value (variance 0) that misses is never "within noise".
    chi2 += v > 0 ? d * d / v : (d != 0 ? std::numeric_limits<double>::infinity() : 0.0);
    ++count;
  }
}

void Rank1Evidence::AddScaled(const Image& measured, const Image& var, const Image& profile,
                              const Image& profile_var, const Eigen::RowVectorXd& frac, const Image& weight,
                              const Image& exclude) {
  const bool weighted = weight.size() == measured.size();
  const bool masked = exclude.size() == measured.size();
  const Eigen::Index rows = measured.rows();
  // Column by column, as Add walks the images (column-major).
  for (Eigen::Index k = 0; k < measured.cols(); ++k) {
    const double f = frac[k], f2 = f * f;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const Eigen::Index i = k * rows + r;
      if (masked && exclude.data()[i] != 0) continue;
      const double m = measured.data()[i], d = m - profile.data()[i] * f;
      const double v = var.data()[i] + profile_var.data()[i] * f2;
      const double w = weighted ? weight.data()[i] : 1.0;
      misfit2 += w * d * d;
      signal2 += w * m * m;
      chi2 += v > 0 ? d * d / v : (d != 0 ? std::numeric_limits<double>::infinity() : 0.0);
      ++count;
    }
  }
}

double ChiSquareBound(int64_t count, double z, bool corrected) {
  const double nu = double(count);
  if (!corrected) return nu * (1.0 + z * std::sqrt(2.0 / nu));
  const double h = 2.0 / (9.0 * nu);
  const double c = 1.0 - h + z * std::sqrt(h);
  return c > 0 ? nu * c * c * c : 0.0;
}

double SharedSignificance(double significance, int64_t images) {
  if (images <= 1) return significance;
  // Q(z) = erfc(z / sqrt 2) / 2 is decreasing: bisect for Q(z) = Q(significance) / images.
  const double target = 0.5 * std::erfc(significance / std::sqrt(2.0)) / double(images);
  double lo = significance, hi = significance + 10.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

Rank1Verdict Judge(const Rank1Evidence& e, const Rank1TestOptions& o, double z) {
  Rank1Verdict v;
  if (e.count == 0) return v;
  if (o.kind == Rank1TestKind::kRms) {
    v.misfit = std::sqrt(e.misfit2 / double(e.count));
    v.accept = v.misfit <= o.rms_threshold;
    return v;
  }
  v.misfit = e.signal2 > 0 ? std::sqrt(e.misfit2 / e.signal2) : (e.misfit2 > 0 ? HUGE_VAL : 0.0);
  v.within_noise = e.chi2 <= ChiSquareBound(e.count, z, o.corrected);
  v.accept = v.misfit <= o.tolerance || v.within_noise;
  return v;
}

}  // namespace

Rank1Verdict Rank1Judge(const Rank1Evidence& e, const Rank1TestOptions& o) { return Judge(e, o, o.significance); }

Rank1Verdict Rank1JudgeAll(const std::vector<Rank1Evidence>& per_image, const Rank1TestOptions& o) {
  if (!o.per_child || o.kind != Rank1TestKind::kNoiseAware) {
    Rank1Evidence pooled;
    for (const Rank1Evidence& e : per_image) {
      pooled.misfit2 += e.misfit2;
      pooled.signal2 += e.signal2;
      pooled.chi2 += e.chi2;
      pooled.count += e.count;
    }
    return Rank1Judge(pooled, o);
  }
  Rank1Verdict all;
  all.accept = !per_image.empty();
  all.within_noise = all.accept;
  // Called for every tested node with a handful of image counts: the bisection runs once per
  // (significance, count).
  thread_local double cached_significance = -1;
  thread_local std::vector<double> cached_z;
  if (cached_significance != o.significance) {
    cached_significance = o.significance;
    cached_z.clear();
  }
  const size_t m = per_image.size();
  if (cached_z.size() <= m) cached_z.resize(m + 1, -1);
  if (cached_z[m] < 0) cached_z[m] = SharedSignificance(o.significance, int64_t(m));
  const double z = o.corrected ? cached_z[m] : o.significance;
  for (const Rank1Evidence& e : per_image) {
    const Rank1Verdict v = Judge(e, o, z);
    all.accept = all.accept && v.accept;
    all.within_noise = all.within_noise && v.within_noise;
    all.misfit = std::max(all.misfit, v.misfit);
  }
  return all;
}

}  // namespace sp::core

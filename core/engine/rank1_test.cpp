#include "core/engine/rank1_test.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sp::core {

void Rank1TestOptions::Check() const {
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("tolerance must be a finite value >= 0, got " + std::to_string(tolerance));
  if (!(rms_threshold >= 0) || !std::isfinite(rms_threshold))
    throw std::invalid_argument("rms threshold must be a finite value >= 0, got " + std::to_string(rms_threshold));
  if (!(significance >= 0) || !std::isfinite(significance))
    throw std::invalid_argument("significance must be a finite value >= 0, got " + std::to_string(significance));
}

void Rank1Evidence::Add(const Image& measured, const Image& predicted, const Image& var,
                        const Image& weight) {
  const bool weighted = weight.size() == measured.size();
  for (Eigen::Index i = 0; i < measured.size(); ++i) {
    const double m = measured.data()[i], d = m - predicted.data()[i], v = var.data()[i];
    const double w = weighted ? weight.data()[i] : 1.0;
    misfit2 += w * d * d;
    signal2 += w * m * m;
    // A noise-free value (variance 0) that misses is never "within noise".
    chi2 += v > 0 ? d * d / v : (d != 0 ? std::numeric_limits<double>::infinity() : 0.0);
  }
  count += measured.size();
}

bool Rank1Accepts(const Rank1Evidence& e, const Rank1TestOptions& o) {
  if (e.count == 0) return false;
  if (o.kind == Rank1TestKind::kRms) return std::sqrt(e.misfit2 / double(e.count)) <= o.rms_threshold;
  if (e.misfit2 <= o.tolerance * o.tolerance * e.signal2) return true;
  return e.chi2 <= double(e.count) * (1.0 + o.significance * std::sqrt(2.0 / double(e.count)));
}

}  // namespace sp::core

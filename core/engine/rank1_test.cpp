#include "core/engine/rank1_test.h"

#include <cmath>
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

void Rank1Evidence::Add(const Image& measured, const Image& predicted, const Image& var) {
  misfit2 += (measured - predicted).squaredNorm();
  signal2 += measured.squaredNorm();
  variance += var.sum();
  count += measured.size();
}

bool Rank1Accepts(const Rank1Evidence& e, const Rank1TestOptions& o) {
  if (e.count == 0) return false;
  if (o.kind == Rank1TestKind::kRms) return std::sqrt(e.misfit2 / double(e.count)) <= o.rms_threshold;
  const double noise = (1.0 + o.significance * std::sqrt(2.0 / double(e.count))) * e.variance;
  return e.misfit2 <= o.tolerance * o.tolerance * e.signal2 + noise;
}

}  // namespace sp::core

#include "core/tensor/tone_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sp::core {

namespace {

double Srgb(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }

}  // namespace

ToneCurve ParseToneCurve(const std::string& name) {
  if (name == "linear") return ToneCurve::kLinear;
  if (name == "reinhard") return ToneCurve::kReinhard;
  if (name == "log") return ToneCurve::kLog;
  throw std::invalid_argument("tone curve '" + name + "' is not one of linear, reinhard, log");
}

double ToneMapping::Map(double v) const {
  if (!std::isfinite(v) || v <= 0) return 0;
  const double gain = std::exp2(exposure_stops) / (white > 0 ? white : 1);
  double x = v * gain;
  switch (curve) {
    case ToneCurve::kLinear:
      x = std::min(1.0, x);
      break;
    case ToneCurve::kReinhard:
      x = 2 * x / (1 + 2 * x);
      break;  // white maps to 2/3, highlights roll off
    case ToneCurve::kLog: {
      constexpr double k = 1000;
      x = std::min(1.0, std::log1p(k * x) / std::log1p(k));
      break;
    }
  }
  return srgb ? Srgb(x) : x;
}

double WhiteReference(const Image& image, double quantile) {
  if (image.size() == 0) return 1;
  std::vector<double> peak(size_t(image.rows()));
  for (int64_t r = 0; r < image.rows(); ++r) peak[size_t(r)] = image.row(r).maxCoeff();
  const size_t k =
      std::min(peak.size() - 1, size_t(std::floor(quantile * double(peak.size() - 1))));
  std::nth_element(peak.begin(), peak.begin() + std::ptrdiff_t(k), peak.end());
  const double w = peak[k];
  return std::isfinite(w) && w > 0 ? w : 1;
}

Image ToneMapped(const Image& image, const ToneMapping& tm) {
  return image.unaryExpr([&tm](double v) { return tm.Map(v); });
}

}  // namespace sp::core

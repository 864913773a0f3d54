#pragma once

#include <string>

#include "core/tensor/image.h"

namespace sp::core {

// How linear radiance becomes a display value in [0, 1].
enum class ToneCurve {
  kLinear,    // v * gain, clipped
  kReinhard,  // x / (1 + x): keeps highlights (HDR)
  kLog,       // log(1 + k x) / log(1 + k): shows the dim indirect light next to the direct
};

// "linear", "reinhard" or "log"; throws std::invalid_argument naming the choices otherwise.
ToneCurve ParseToneCurve(const std::string& name);

// Tone mapping of a linear image: gain = 2^exposure_stops / white, then the curve, then the
// sRGB transfer (for a display) or none (for values that are already drive levels).
struct ToneMapping {
  double white = 1;           // linear value shown as white at 0 stops (> 0)
  double exposure_stops = 0;  // display exposure, stops
  ToneCurve curve = ToneCurve::kLinear;
  bool srgb = true;  // encode with the sRGB transfer curve

  double Map(double v) const;  // in [0, 1]; NaN -> 0
};

// The white reference of an image: the given quantile of its per-pixel maximum over channels
// (0.995 ignores a few hot pixels), or 1 when the image is black.
double WhiteReference(const Image& image, double quantile = 0.995);

// The tone-mapped values (same shape, in [0, 1]), e.g. to write a PNG of what is shown.
Image ToneMapped(const Image& image, const ToneMapping& tm);

}  // namespace sp::core

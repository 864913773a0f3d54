#pragma once

#include <QImage>

#include "core/tensor/image.h"
#include "core/tensor/ray_space.h"

namespace sp::ui {

// How linear radiance becomes a display value in [0, 1].
enum class ToneCurve {
  kLinear,    // v * gain, clipped
  kReinhard,  // x / (1 + x): keeps highlights (HDR)
  kLog,       // log(1 + k x) / log(1 + k): shows the dim indirect light next to the direct
};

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
double WhiteReference(const core::Image& image, double quantile = 0.995);

// The tone-mapped values (same shape, in [0, 1]), e.g. to write a PNG of what is shown.
core::Image ToneMapped(const core::Image& image, const ToneMapping& tm);

// An RGB32 image of `image` (width * height rows; 1 channel -> grey, 3 -> RGB), optionally only
// the pixels of `crop`.
QImage ToQImage(const core::Image& image, int width, int height, const ToneMapping& tm);
QImage ToQImage(const core::Image& image, int width, int height, const ToneMapping& tm,
                const core::Block& crop);

// A signed image (e.g. prediction - truth) on a diverging map: blue negative, white zero, red
// positive, |v| >= scale saturated. Channels are averaged.
QImage SignedToQImage(const core::Image& image, int width, int height, double scale);
QImage SignedToQImage(const core::Image& image, int width, int height, double scale,
                      const core::Block& crop);

// Crops an image over the whole ray image (width wide) to `crop`, as an image of crop.w wide.
core::Image CropImage(const core::Image& image, int width, const core::Block& crop);

}  // namespace sp::ui

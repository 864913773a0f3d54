#pragma once

#include <QImage>

#include "core/tensor/image.h"
#include "core/tensor/tone_map.h"
#include "core/tensor/ray_space.h"

namespace sp::ui {

// The tone mapping itself is Qt-free (core/tensor/tone_map.h); this adds its Qt images.
using core::ToneCurve;
using core::ToneMapping;
using core::ToneMapped;
using core::WhiteReference;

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

#pragma once

#include <QString>

#include "core/tensor/image.h"

namespace sp::ui {

// An image file as a light pattern, for the relighting view's "Load image…": a PNG, JPEG or BMP
// (through Qt's image readers) or an EXR (its linear values shown as drive levels, clipped to
// [0, 1]), resampled smoothly to `width` x `height` whatever its aspect, into `values` (width *
// height rows, row-major; 3 columns, RGB drive levels in [0, 1]). An image that cannot be read
// (missing, damaged, cut short) leaves `values` as it was and gives false with `error` naming the
// file and the fault.
//
//   core::Image values;
//   if (!ReadPatternImage(path, tile.w, tile.h, &values, &error)) ShowWarning(error);
bool ReadPatternImage(const QString& path, int width, int height, core::Image* values,
                      QString* error);

}  // namespace sp::ui

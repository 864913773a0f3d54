#pragma once

#include <vector>

#include "core/tensor/image.h"

namespace sp::core {

// Four fixed broad test patterns (rays x 1, values in [0, 1]), for showing and checking relit
// images (make-pattern, the preview, the validation view; the error itself is measured by class
// of light, core/engine/light_classes.h):
//   0 floodlit (all ones);
//   1 a vertical bar: columns [W/3, W/3 + max(1, W/8)), all rows;
//   2 random blocks: 8 rectangles, each up to a quarter of the image per side, lit at 1;
//   3 per-pixel random: independent uniform values in [0, 1].
// The random ones use a fixed seed (20061) so every run and method sees the same patterns.
std::vector<Image> RelitTestPatterns(int width, int height);

}  // namespace sp::core

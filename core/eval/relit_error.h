#pragma once

#include <vector>

#include "core/engine/measurement.h"
#include "core/tensor/hierarchical_tensor.h"

namespace sp::core {

// The fixed set of test patterns (rays x 1, values in [0, 1]) on which relit error is measured:
//   0 floodlit (all ones);
//   1 a vertical bar: columns [W/3, W/3 + max(1, W/8)), all rows;
//   2 random blocks: 8 rectangles, each up to a quarter of the image per side, lit at 1;
//   3 per-pixel random: independent uniform values in [0, 1].
// The random ones use a fixed seed (20061) so every run and method sees the same patterns.
std::vector<Image> RelitTestPatterns(int width, int height);

// Ground truth for relit error: the exact T p of each test pattern, computed once.
struct RelitReference {
  std::vector<Image> patterns;
  std::vector<Image> exact;
  static RelitReference From(const Measurement& measurement);
};

// Relative RMS error of the tensor's renderings against the exact images:
//   sqrt( sum_p ||T_hat p - T p||^2 / sum_p ||T p||^2 ).
// For an all-dark scene (sum ||T p||^2 = 0) it is 0 when the tensor renders zero too, else 1.
double RelitError(const HierarchicalTensor& tensor, const RelitReference& reference);

}  // namespace sp::core

#include "core/engine/relit_error.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace sp::core {

std::vector<Image> RelitTestPatterns(int width, int height) {
  const int64_t n = int64_t(width) * height;
  std::vector<Image> out;
  out.push_back(Image::Ones(n, 1));

  Image bar = Image::Zero(n, 1);
  const int x0 = width / 3, bw = std::max(1, width / 8);
  for (int y = 0; y < height; ++y)
    for (int x = x0; x < std::min(width, x0 + bw); ++x) bar(int64_t(y) * width + x, 0) = 1;
  out.push_back(bar);

  std::mt19937_64 rng(20061);
  Image blocks = Image::Zero(n, 1);
  for (int k = 0; k < 8; ++k) {
    const int bw2 = 1 + int(rng() % uint64_t(std::max(1, width / 4)));
    const int bh2 = 1 + int(rng() % uint64_t(std::max(1, height / 4)));
    const int bx = int(rng() % uint64_t(width)), by = int(rng() % uint64_t(height));
    for (int y = by; y < std::min(height, by + bh2); ++y)
      for (int x = bx; x < std::min(width, bx + bw2); ++x) blocks(int64_t(y) * width + x, 0) = 1;
  }
  out.push_back(blocks);

  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Image random(n, 1);
  for (int64_t i = 0; i < n; ++i) random(i, 0) = uni(rng);
  out.push_back(random);
  return out;
}

}  // namespace sp::core

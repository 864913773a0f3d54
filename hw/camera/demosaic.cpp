#include "hw/camera/demosaic.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sp::hw {

namespace {

// Kernel weight of the neighbour at offset (dx, dy) for channel c.
inline int Weight(int c, int dx, int dy) {
  if (c == 1) return (dx == 0 && dy == 0) ? 4 : (dx == 0 || dy == 0) ? 1 : 0;
  return (2 - std::abs(dx)) * (2 - std::abs(dy));
}

void CheckMosaic(int width, int height, Cfa cfa) {
  if (cfa == Cfa::kNone) throw std::invalid_argument("demosaicing needs a Bayer layout, got none");
  if (width < 2 || height < 2)
    throw std::invalid_argument("demosaicing needs a mosaic of at least 2 x 2 pixels, got " +
                                std::to_string(width) + " x " + std::to_string(height));
}

// Calls emit(pixel, channel, value, variance) for every output sample; sample(i) and var(i)
// read the mosaic.
template <class Sample, class Var, class Emit>
void Run(int width, int height, Cfa cfa, const Sample& sample, const Var& var, const Emit& emit) {
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double acc[3] = {0, 0, 0}, wsum[3] = {0, 0, 0}, vacc[3] = {0, 0, 0};
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= height) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= width) continue;
          const int c = CfaChannel(cfa, xx, yy);
          const int w = Weight(c, dx, dy);
          if (w == 0) continue;
          const size_t i = size_t(yy) * size_t(width) + size_t(xx);
          acc[c] += w * sample(i);
          vacc[c] += double(w) * w * var(i);
          wsum[c] += w;
        }
      }
      const size_t p = size_t(y) * size_t(width) + size_t(x);
      // Every 3 x 3 neighbourhood (clipped at the border) of a mosaic of at least 2 x 2 holds
      // each colour with a non-zero weight, so wsum > 0.
      for (int c = 0; c < 3; ++c) emit(p, c, acc[c] / wsum[c], vacc[c] / (wsum[c] * wsum[c]));
    }
  }
}

}  // namespace

Frame Demosaic(const Frame& mosaic) {
  if (mosaic.channels != 1)
    throw std::invalid_argument("demosaicing needs a 1-channel mosaic frame, got " +
                                std::to_string(mosaic.channels) + " channels");
  CheckMosaic(mosaic.width, mosaic.height, mosaic.cfa);
  Frame out = mosaic;
  out.channels = 3;
  out.cfa = Cfa::kNone;
  out.pixels.assign(size_t(mosaic.width) * size_t(mosaic.height) * 3, 0.0f);
  Run(
      mosaic.width, mosaic.height, mosaic.cfa, [&](size_t i) { return double(mosaic.pixels[i]); },
      [](size_t) { return 0.0; },
      [&](size_t p, int c, double v, double) { out.pixels[p * 3 + size_t(c)] = float(v); });
  return out;
}

void DemosaicImage(const core::Image& mosaic, const core::Image* variance, int width, int height,
                   Cfa cfa, core::Image* rgb, core::Image* rgb_variance) {
  CheckMosaic(width, height, cfa);
  const int64_t n = int64_t(width) * height;
  if (mosaic.rows() != n || mosaic.cols() != 1)
    throw std::invalid_argument("demosaicing: the mosaic must be " + std::to_string(n) +
                                " x 1, got " + std::to_string(mosaic.rows()) + " x " +
                                std::to_string(mosaic.cols()));
  if (variance && (variance->rows() != n || variance->cols() != 1))
    throw std::invalid_argument("demosaicing: the variance does not match the mosaic");
  core::Image value(n, 3), var(variance ? n : 0, 3);
  Run(
      width, height, cfa, [&](size_t i) { return mosaic(Eigen::Index(i), 0); },
      [&](size_t i) { return variance ? (*variance)(Eigen::Index(i), 0) : 0.0; },
      [&](size_t p, int c, double v, double vv) {
        value(Eigen::Index(p), c) = v;
        if (variance) var(Eigen::Index(p), c) = vv;
      });
  if (rgb) *rgb = std::move(value);
  if (rgb_variance && variance) *rgb_variance = std::move(var);
}

}  // namespace sp::hw

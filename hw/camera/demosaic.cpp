#include "hw/camera/demosaic.h"

#include <stdexcept>
#include <string>

#include "core/sensor/demosaic.h"

namespace sp::hw {

namespace {

void CheckMosaic(int width, int height, Cfa cfa) {
  if (cfa == Cfa::kNone) throw std::invalid_argument("demosaicing needs a Bayer layout, got none");
  if (width < 2 || height < 2)
    throw std::invalid_argument("demosaicing needs a mosaic of at least 2 x 2 pixels, got " +
                                std::to_string(width) + " x " + std::to_string(height));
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
  const Cfa cfa = mosaic.cfa;
  core::BilinearDemosaic(
      mosaic.width, mosaic.height, [cfa](int x, int y) { return CfaChannel(cfa, x, y); },
      [&](int64_t i) { return double(mosaic.pixels[size_t(i)]); }, [](int64_t) { return 0.0; },
      [&](int64_t p, int c, double v, double) { out.pixels[size_t(p) * 3 + size_t(c)] = float(v); });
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
  core::BilinearDemosaic(
      width, height, [cfa](int x, int y) { return CfaChannel(cfa, x, y); },
      [&](int64_t i) { return mosaic(i, 0); },
      [&](int64_t i) { return variance ? (*variance)(i, 0) : 0.0; },
      [&](int64_t p, int c, double v, double vv) {
        value(p, c) = v;
        if (variance) var(p, c) = vv;
      });
  if (rgb) *rgb = std::move(value);
  if (rgb_variance && variance) *rgb_variance = std::move(var);
}

}  // namespace sp::hw

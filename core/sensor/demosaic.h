#pragma once

// The bilinear demosaic of a colour-filter mosaic, shared by the virtual lab's sensor
// (core::BayerDemosaic) and the hardware layer's cameras (hw::Demosaic, hw::DemosaicImage).

#include <cassert>
#include <cstdint>
#include <cstdlib>

namespace sp::core {

// Every output sample of the demosaic of a width x height mosaic: each channel at each pixel
// is the kernel-weighted mean of that channel's samples in the pixel's 3x3 neighbourhood (a
// 1-2-1 tent for the sparse R and B, the 4-neighbour cross for G; renormalised at the image
// border), and its variance sum(w_q^2 var_q) / (sum w_q)^2 (samples independent; the
// correlation the interpolation creates between neighbours is not represented).
// `channel_of(x, y)` names the colour the sensor records at (x, y) (0 R, 1 G, 2 B);
// `sample(i)` and `variance(i)` read pixel i = y * width + x; `emit(i, channel, value,
// variance)` receives the result. Needs width, height >= 2 (the callers check), so that every
// neighbourhood holds every colour. Pure.
template <class ChannelOf, class Sample, class Variance, class Emit>
void BilinearDemosaic(int width, int height, const ChannelOf& channel_of, const Sample& sample,
                      const Variance& variance, const Emit& emit) {
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum[3] = {0, 0, 0}, wsum[3] = {0, 0, 0}, vsum[3] = {0, 0, 0};
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= height) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= width) continue;
          const int c = channel_of(xx, yy);
          const double w = c == 1 ? ((dx == 0 && dy == 0) ? 4 : (dx == 0 || dy == 0) ? 1 : 0)
                                  : (2 - std::abs(dx)) * (2 - std::abs(dy));
          if (w == 0) continue;
          const int64_t q = int64_t(yy) * width + xx;
          sum[c] += w * sample(q);
          vsum[c] += w * w * variance(q);
          wsum[c] += w;
        }
      }
      const int64_t i = int64_t(y) * width + x;
      for (int c = 0; c < 3; ++c) {
        assert(wsum[c] > 0);
        emit(i, c, sum[c] / wsum[c], vsum[c] / (wsum[c] * wsum[c]));
      }
    }
  }
}

}  // namespace sp::core

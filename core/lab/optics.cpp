#include "core/lab/optics.h"

#include <algorithm>
#include <cmath>

namespace sp::core {

std::vector<double> GaussianTaps(double sigma_px) {
  if (!(sigma_px > 0)) return {1.0};
  const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma_px)));
  std::vector<double> t(static_cast<size_t>(2 * r + 1));
  double sum = 0;
  for (int k = -r; k <= r; ++k)
    sum += t[static_cast<size_t>(k + r)] = std::exp(-0.5 * k * k / (sigma_px * sigma_px));
  for (double& v : t) v /= sum;
  return t;
}

void BlurRect(double* plane, int width, const PixelRect& rect, const std::vector<double>& taps) {
  if (taps.size() <= 1 || rect.w <= 0 || rect.h <= 0) return;
  const int r = static_cast<int>(taps.size() / 2);
  const double* tap = taps.data() + r;  // tap[k], k in [-r, r]
  std::vector<double> line(static_cast<size_t>(std::max(rect.w, rect.h)));
  // Rows.
  for (int y = rect.y0; y < rect.y0 + rect.h; ++y) {
    double* row = plane + static_cast<int64_t>(y) * width + rect.x0;
    std::copy(row, row + rect.w, line.begin());
    for (int x = 0; x < rect.w; ++x) {
      const int k0 = std::max(-r, -x), k1 = std::min(r, rect.w - 1 - x);
      double s = 0;
      for (int k = k0; k <= k1; ++k) s += tap[k] * line[static_cast<size_t>(x + k)];
      row[x] = s;
    }
  }
  // Columns.
  for (int x = rect.x0; x < rect.x0 + rect.w; ++x) {
    double* col = plane + static_cast<int64_t>(rect.y0) * width + x;
    for (int y = 0; y < rect.h; ++y)
      line[static_cast<size_t>(y)] = col[static_cast<int64_t>(y) * width];
    for (int y = 0; y < rect.h; ++y) {
      const int k0 = std::max(-r, -y), k1 = std::min(r, rect.h - 1 - y);
      double s = 0;
      for (int k = k0; k <= k1; ++k) s += tap[k] * line[static_cast<size_t>(y + k)];
      col[static_cast<int64_t>(y) * width] = s;
    }
  }
}

void BlurImage(Image& image, int width, int height, const std::vector<double>& taps) {
  for (int64_t c = 0; c < image.cols(); ++c)
    BlurRect(image.col(c).data(), width, {0, 0, width, height}, taps);
}

LensGhost::LensGhost(int width, int height) {
  splats_.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  const double cx = 0.5 * width, cy = 0.5 * height;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      // Pixel centre -> ghost position (in pixel-centre coordinates for the bilinear weights).
      const double gx = cx - 0.5 * (x + 0.5 - cx) - 0.5, gy = cy - 0.5 * (y + 0.5 - cy) - 0.5;
      const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
      const double fx = gx - ix, fy = gy - iy;
      Splat& s =
          splats_[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      const int px[4] = {ix, ix + 1, ix, ix + 1}, py[4] = {iy, iy, iy + 1, iy + 1};
      const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
      for (int k = 0; k < 4; ++k) {
        const bool inside = px[k] >= 0 && px[k] < width && py[k] >= 0 && py[k] < height;
        s.target[k] = inside ? static_cast<int64_t>(py[k]) * width + px[k] : 0;
        s.weight[k] = inside ? w[k] : 0;
      }
    }
}

void LensGhost::AddTo(Image& image, double strength) const {
  if (strength == 0 || splats_.empty()) return;
  const Image source = image;
  for (int64_t c = 0; c < image.cols(); ++c)
    for (size_t j = 0; j < splats_.size(); ++j) {
      const double v = strength * source(static_cast<int64_t>(j), c);
      if (v == 0) continue;
      const Splat& s = splats_[j];
      for (int k = 0; k < 4; ++k) image(s.target[k], c) += s.weight[k] * v;
    }
}

}  // namespace sp::core

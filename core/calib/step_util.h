#pragma once

#include <algorithm>
#include <vector>

#include "core/tensor/image.h"

namespace sp::core::calib_detail {

// The q-quantile (0..1) of the values (copied); 0 for none.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

// Per pixel, the mean over channels.
inline Eigen::VectorXd Luminance(const Image& image) { return image.rowwise().mean(); }

// The nominal coaxial map: the projector frame onto the camera frame (scaled about the
// centres), moved by `offset` camera pixels (the misalignment found).
inline Eigen::Vector2d NominalCamera(const Eigen::Vector2d& q, int pw, int ph, int cw, int ch,
                                     const Eigen::Vector2d& offset) {
  return {(q.x() - pw / 2.0) * cw / pw + cw / 2.0 + offset.x(),
          (q.y() - ph / 2.0) * ch / ph + ch / 2.0 + offset.y()};
}

// Distance (in pixels, up to `limit`) from every pixel to the nearest pixel of label `label`
// (0 inside), by a two-pass chamfer transform (3-4 weights / 3).
inline std::vector<double> DistanceTo(const std::vector<int>& labels, int label, int w, int h) {
  const double inf = 1e9;
  std::vector<double> d(labels.size(), inf);
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) d[i] = 0;
  auto at = [&](int x, int y) -> double& { return d[size_t(y) * size_t(w) + size_t(x)]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double& v = at(x, y);
      if (x > 0) v = std::min(v, at(x - 1, y) + 1);
      if (y > 0) v = std::min(v, at(x, y - 1) + 1);
      if (x > 0 && y > 0) v = std::min(v, at(x - 1, y - 1) + 4.0 / 3);
      if (x + 1 < w && y > 0) v = std::min(v, at(x + 1, y - 1) + 4.0 / 3);
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      double& v = at(x, y);
      if (x + 1 < w) v = std::min(v, at(x + 1, y) + 1);
      if (y + 1 < h) v = std::min(v, at(x, y + 1) + 1);
      if (x + 1 < w && y + 1 < h) v = std::min(v, at(x + 1, y + 1) + 4.0 / 3);
      if (x > 0 && y + 1 < h) v = std::min(v, at(x - 1, y + 1) + 4.0 / 3);
    }
  return d;
}

}  // namespace sp::core::calib_detail

#include "core/calib/view_regions.h"

#include <Eigen/Core>
#include <algorithm>
#include <numeric>

namespace sp::core {

ViewLabels LabelViews(const std::vector<uint8_t>& lit, int cw, int ch, int views_x, int views_y,
                      double min_area_share) {
  ViewLabels out;
  const size_t n = size_t(cw) * size_t(ch);
  out.label.assign(n, -1);
  if (lit.size() != n) return out;
  std::vector<int> comp(n, -1);
  std::vector<int64_t> sizes;
  std::vector<size_t> stack;
  for (size_t s = 0; s < n; ++s) {
    if (!lit[s] || comp[s] >= 0) continue;
    const int id = int(sizes.size());
    sizes.push_back(0);
    stack.push_back(s);
    comp[s] = id;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      ++sizes.back();
      const int x = int(i % size_t(cw)), y = int(i / size_t(cw));
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= cw || ny[k] >= ch) continue;
        const size_t j = size_t(ny[k]) * size_t(cw) + size_t(nx[k]);
        if (lit[j] && comp[j] < 0) {
          comp[j] = id;
          stack.push_back(j);
        }
      }
    }
  }
  out.regions = int(sizes.size());
  const int expected = views_x * views_y;
  std::vector<int> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return sizes[size_t(a)] > sizes[size_t(b)]; });
  std::vector<int> keep;
  if (!order.empty()) {
    const size_t m = size_t(std::min<int>(expected, int(order.size())));
    const double median = double(sizes[size_t(order[m / 2])]);
    for (size_t k = 0; k < m; ++k)
      if (double(sizes[size_t(order[k])]) >= min_area_share * median) keep.push_back(order[k]);
  }
  out.found = int(keep.size());
  if (out.found != expected) return out;
  std::vector<Eigen::Vector2d> centroid(sizes.size(), Eigen::Vector2d::Zero());
  for (size_t i = 0; i < n; ++i)
    if (comp[i] >= 0)
      centroid[size_t(comp[i])] += Eigen::Vector2d(double(i % size_t(cw)), double(i / size_t(cw)));
  for (size_t c = 0; c < sizes.size(); ++c) centroid[c] /= double(std::max<int64_t>(1, sizes[c]));
  std::sort(keep.begin(), keep.end(),
            [&](int a, int b) { return centroid[size_t(a)].y() < centroid[size_t(b)].y(); });
  for (int row = 0; row < views_y; ++row)
    std::sort(keep.begin() + row * views_x, keep.begin() + (row + 1) * views_x,
              [&](int a, int b) { return centroid[size_t(a)].x() < centroid[size_t(b)].x(); });
  std::vector<int> view_of(sizes.size(), -1);
  for (int v = 0; v < expected; ++v) view_of[size_t(keep[size_t(v)])] = v;
  out.pixels.assign(size_t(expected), 0);
  for (size_t i = 0; i < n; ++i)
    if (comp[i] >= 0 && view_of[size_t(comp[i])] >= 0) {
      out.label[i] = view_of[size_t(comp[i])];
      ++out.pixels[size_t(out.label[i])];
    }
  return out;
}

}  // namespace sp::core

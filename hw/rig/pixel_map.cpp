#include "hw/rig/pixel_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sp::hw {

namespace {

std::string Size(int w, int h) { return std::to_string(w) + " x " + std::to_string(h); }

}  // namespace

PixelMap PixelMap::Identity(int width, int height) {
  PixelMap m;
  m.width = width;
  m.height = height;
  return m;
}

PixelMap PixelMap::Resolved(int projector_width, int projector_height) const {
  PixelMap m = *this;
  if (m.width == 0 && m.height == 0) {
    m.width = projector_width;
    m.height = projector_height;
  }
  return m;
}

void PixelMap::Check(int pw, int ph, int cw, int ch) const {
  if (width < 1 || height < 1)
    throw std::invalid_argument("the pixel map's ray space must be at least 1 x 1, got " +
                                Size(width, height));
  const int64_t n = rays();
  if (projector_pixel.empty()) {
    if (width > pw || height > ph)
      throw std::invalid_argument("an identity map of " + Size(width, height) +
                                  " rays needs a projector at least that large, got " +
                                  Size(pw, ph));
  } else {
    if (int64_t(projector_pixel.size()) != n)
      throw std::invalid_argument("the pixel map names " + std::to_string(projector_pixel.size()) +
                                  " projector pixels for " + std::to_string(n) + " rays");
    const int64_t np = int64_t(pw) * ph;
    for (int64_t i = 0; i < n; ++i)
      if (projector_pixel[size_t(i)] < 0 || projector_pixel[size_t(i)] >= np)
        throw std::invalid_argument("ray " + std::to_string(i) + " maps to projector pixel " +
                                    std::to_string(projector_pixel[size_t(i)]) + ", outside the " +
                                    Size(pw, ph) + " projector");
  }
  if (camera_x.empty() != camera_y.empty())
    throw std::invalid_argument("the pixel map needs both camera_x and camera_y, or neither");
  if (camera_x.empty()) {
    if (width > cw || height > ch)
      throw std::invalid_argument("an identity map of " + Size(width, height) +
                                  " rays needs camera frames at least that large, got " +
                                  Size(cw, ch));
  } else {
    if (int64_t(camera_x.size()) != n || int64_t(camera_y.size()) != n)
      throw std::invalid_argument("the pixel map's camera positions are not one per ray");
    for (int64_t i = 0; i < n; ++i) {
      const float x = camera_x[size_t(i)], y = camera_y[size_t(i)];
      if (!(x >= 0 && x <= float(cw - 1) && y >= 0 && y <= float(ch - 1)))
        throw std::invalid_argument("ray " + std::to_string(i) + " maps to camera position (" +
                                    std::to_string(x) + ", " + std::to_string(y) +
                                    "), outside the " + Size(cw, ch) + " frame");
    }
  }
}

core::Image PixelMap::ToProjector(const core::Image& pattern, int pw, int ph) const {
  const int64_t np = int64_t(pw) * ph;
  if (projector_pixel.empty() && width == pw && height == ph) return pattern;
  core::Image out = core::Image::Zero(np, pattern.cols());
  for (int64_t i = 0; i < rays(); ++i) {
    const int64_t j = projector_pixel.empty() ? int64_t(i / width) * pw + (i % width)
                                              : int64_t(projector_pixel[size_t(i)]);
    out.row(j) = pattern.row(i);
  }
  return out;
}

void PixelMap::ToRays(const core::Image& camera, const core::Image& camera_variance, int cw, int ch,
                      core::Image* rays_out, core::Image* var_out) const {
  const int64_t n = rays();
  const Eigen::Index chans = camera.cols();
  core::Image v(n, chans), var(n, chans);
  if (camera_x.empty()) {
    for (int64_t i = 0; i < n; ++i) {
      const int64_t j = int64_t(i / width) * cw + (i % width);
      v.row(i) = camera.row(j);
      var.row(i) = camera_variance.row(j);
    }
  } else {
    for (int64_t i = 0; i < n; ++i) {
      const double x = double(camera_x[size_t(i)]), y = double(camera_y[size_t(i)]);
      const int x0 = std::min(int(std::floor(x)), cw - 1),
                y0 = std::min(int(std::floor(y)), ch - 1);
      const int x1 = std::min(x0 + 1, cw - 1), y1 = std::min(y0 + 1, ch - 1);
      const double fx = x - x0, fy = y - y0;
      const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
      const int64_t q[4] = {int64_t(y0) * cw + x0, int64_t(y0) * cw + x1, int64_t(y1) * cw + x0,
                            int64_t(y1) * cw + x1};
      for (Eigen::Index c = 0; c < chans; ++c) {
        double a = 0, b = 0;
        for (int k = 0; k < 4; ++k) {
          a += w[k] * camera(q[k], c);
          b += w[k] * w[k] * camera_variance(q[k], c);
        }
        v(i, c) = a;
        var(i, c) = b;
      }
    }
  }
  if (rays_out) *rays_out = std::move(v);
  if (var_out) *var_out = std::move(var);
}

}  // namespace sp::hw

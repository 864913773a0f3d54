#pragma once

// Dense transports with known structure for the engine tests.

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "core/engine/dense_measurement.h"
#include "core/engine/forwarding_measurement.h"
#include "core/lab/scenes.h"
#include "core/tensor/ray_space.h"

namespace sp::test {

// A camera that clips: every value at or above `clip` comes back as `clip` (a lower bound) with
// the variance a merge gives such a value (clip^2 + noise), flagged in Capture::saturated when
// `flag` is set.
class ClippingMeasurement : public core::ForwardingMeasurement {
 public:
  ClippingMeasurement(core::Measurement& inner, double clip, bool flag)
      : ForwardingMeasurement(inner), clip_(clip), flag_(flag) {}
  core::Capture Acquire(const core::Pattern& p) override {
    core::Capture c = inner().Acquire(p);
    const auto over = c.value.array() >= clip_;
    c.variance = over.select(clip_ * clip_ + c.variance.array(), c.variance.array()).matrix();
    c.value = c.value.cwiseMin(clip_);
    if (flag_ && over.any()) c.saturated = over.cast<uint8_t>();
    return c;
  }

 private:
  double clip_;
  bool flag_;
};

// The dense, noise-free transport of a virtual-lab scene (grey), for the engine tests.
inline core::DenseTransport LabScene(const std::string& name, int w, int h) {
  core::SceneOptions o;
  o.width = w;
  o.height = h;
  o.channels = 1;
  return core::ToDense(*core::MakeScene(name, o));
}

// T made of exactly rank-1, positive blocks on the quadrant pairs of the image (each diagonal
// quadrant block x x^T, each off-diagonal pair x y^T and its transpose).
inline core::DenseTransport RankOneQuadrants(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.2, 1.0);
  core::BlockTree tree(w, h);
  const auto quads = tree.children(0);
  core::DenseTransport t;
  t.width = w;
  t.height = h;
  const int64_t n = t.rays();
  for (int c = 0; c < channels; ++c) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (size_t qa = 0; qa < quads.size(); ++qa) {
      for (size_t qb = qa; qb < quads.size(); ++qb) {
        const core::Block a = tree.block(quads[qa]), b = tree.block(quads[qb]);
        Eigen::VectorXd x(a.size()), y(b.size());
        for (auto& v : x) v = uni(rng);
        for (auto& v : y) v = uni(rng);
        if (qa == qb) y = x;
        const double scale = qa == qb ? 1.0 : 0.05;
        int64_t p = 0;
        for (int ay = a.y; ay < a.y + a.h; ++ay)
          for (int ax = a.x; ax < a.x + a.w; ++ax, ++p) {
            int64_t q = 0;
            for (int by = b.y; by < b.y + b.h; ++by)
              for (int bx = b.x; bx < b.x + b.w; ++bx, ++q) {
                const double v = scale * x[p] * y[q] / double(a.size());
                m(tree.ray(ax, ay), tree.ray(bx, by)) = v;
                m(tree.ray(bx, by), tree.ray(ax, ay)) = v;
              }
          }
      }
    }
    t.channel.push_back(m.cast<float>());
  }
  return t;
}

// A random data-sparse T: a diagonal (direct bounce) with random albedo plus a smooth glow
// rho_i rho_j exp(-d_ij / range) between all pairs (far blocks are numerically low-rank).
inline core::DenseTransport SmoothGlow(int w, int h, double glow, double range_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.2, 0.9);
  core::DenseTransport t;
  t.width = w;
  t.height = h;
  const int64_t n = t.rays();
  Eigen::VectorXd rho(n);
  for (auto& v : rho) v = uni(rng);
  Eigen::MatrixXd m(n, n);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) {
      const double dx = double(i % w - j % w), dy = double(i / w - j / w);
      m(i, j) = glow * rho[i] * rho[j] * std::exp(-std::sqrt(dx * dx + dy * dy) / range_px) / double(n);
    }
  m.diagonal() += rho;
  t.channel.push_back(m.cast<float>());
  return t;
}

// A blurred diagonal with inter-reflection: T = B (diag(rho) + G) B^T, B a Gaussian optics blur
// of `blur_px`, G = glow rho_i rho_j exp(-d_ij / 4 px) / 16: sharp bands that broad light
// averages away, and smooth far blocks.
inline core::DenseTransport BlurredGlow(int w, int h, double blur_px, double glow, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.1, 0.9);
  core::DenseTransport t;
  t.width = w;
  t.height = h;
  const int64_t n = t.rays();
  Eigen::VectorXd rho(n);
  for (auto& v : rho) v = uni(rng);
  auto dist = [w](int64_t i, int64_t j) {
    const double dx = double(i % w - j % w), dy = double(i / w - j / w);
    return std::sqrt(dx * dx + dy * dy);
  };
  Eigen::MatrixXd m(n, n), b(n, n);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) {
      m(i, j) = glow * rho[i] * rho[j] * std::exp(-dist(i, j) / 4.0) / 16.0;
      b(i, j) = std::exp(-0.5 * dist(i, j) * dist(i, j) / (blur_px * blur_px));
    }
  m.diagonal() += rho;
  for (int64_t i = 0; i < n; ++i) b.row(i) /= b.row(i).sum();
  Eigen::MatrixXd full = b * m * b.transpose();
  full = 0.5 * (full + full.transpose()).eval();
  t.channel.push_back(full.cast<float>());
  return t;
}

// A diagonal T: a flat diffuse plane with no optics blur and no inter-reflection.
inline core::DenseTransport Diagonal(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.2, 0.9);
  core::DenseTransport t;
  t.width = w;
  t.height = h;
  Eigen::MatrixXf m = Eigen::MatrixXf::Zero(t.rays(), t.rays());
  for (int64_t i = 0; i < t.rays(); ++i) m(i, i) = float(uni(rng));
  t.channel.push_back(m);
  return t;
}

// A measurement that claims `factor` times its true noise variance (a camera model whose gain
// is off), for the checks that must find it out; from capture `from` on (Pattern::sequence).
class ClaimedNoise : public core::ForwardingMeasurement {
 public:
  ClaimedNoise(core::Measurement& inner, double factor, int64_t from = 0)
      : ForwardingMeasurement(inner), factor_(factor), from_(from) {}
  core::Capture Acquire(const core::Pattern& pattern) override {
    core::Capture c = inner().Acquire(pattern);
    if (pattern.sequence >= from_) c.variance *= factor_;
    return c;
  }

 private:
  double factor_;
  int64_t from_;
};

}  // namespace sp::test

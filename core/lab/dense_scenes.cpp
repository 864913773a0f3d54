#include "core/lab/dense_scenes.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace sp::core {

void DenseSceneOptions::Check() const {
  if (width < 1 || height < 1)
    throw std::invalid_argument("scene size must be at least 1x1, got " + std::to_string(width) +
                                "x" + std::to_string(height));
  if (int64_t(width) * height > 128 * 128)
    throw std::invalid_argument("dense scenes are limited to 16384 rays (128x128): the matrix "
                                "would not fit in memory");
  if (channels != 1 && channels != 3) throw std::invalid_argument("channels must be 1 or 3");
  if (!(psf_sigma_px >= 0) || psf_sigma_px > 8) throw std::invalid_argument("psf sigma must be in [0, 8] pixels");
}

std::vector<std::string> DenseSceneNames() { return {"plane", "groove-white", "groove-textured"}; }

std::string DenseSceneDescription(const std::string& name) {
  if (name == "plane") return "textured diffuse plane, direct bounce blurred by the optics";
  if (name == "groove-white") return "two white planes at 90 degrees with inter-reflection";
  if (name == "groove-textured") return "two textured planes at 90 degrees with inter-reflection";
  throw std::invalid_argument("unknown dense scene '" + name + "'");
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// Checker of 8-pixel cells with smooth value noise, albedo in [0.1, 0.9].
std::vector<double> Texture(int w, int h, uint64_t seed, int channel) {
  std::mt19937_64 rng(seed * 7919 + uint64_t(channel));
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const int gw = w / 4 + 2, gh = h / 4 + 2;
  std::vector<double> grid(size_t(gw) * gh);
  for (double& g : grid) g = uni(rng);
  std::vector<double> out(size_t(w) * h);
  const double tint[3] = {1.0, 0.8, 0.6};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double gx = x / 4.0, gy = y / 4.0;
      const int ix = int(gx), iy = int(gy);
      const double fx = gx - ix, fy = gy - iy;
      const double n = (1 - fy) * ((1 - fx) * grid[size_t(iy * gw + ix)] + fx * grid[size_t(iy * gw + ix + 1)]) +
                       fy * ((1 - fx) * grid[size_t((iy + 1) * gw + ix)] + fx * grid[size_t((iy + 1) * gw + ix + 1)]);
      const bool dark = ((x / 8) + (y / 8)) % 2 == 0;
      const double base = dark ? 0.25 : 0.75;
      out[size_t(y) * w + x] = std::clamp(base + 0.12 * n, 0.1, 0.9) * tint[channel % 3];
    }
  return out;
}

// Symmetric 1-D Gaussian taps (zero-padded at the border, so the blur operator is symmetric).
std::vector<double> Taps(double sigma) {
  if (sigma <= 0) return {1.0};
  const int r = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<double> t(size_t(2 * r + 1));
  double sum = 0;
  for (int k = -r; k <= r; ++k) sum += t[size_t(k + r)] = std::exp(-0.5 * k * k / (sigma * sigma));
  for (double& v : t) v /= sum;
  return t;
}

// Blurs every column of m (each an image w x h) in place with separable taps.
void BlurColumns(Eigen::MatrixXd& m, int w, int h, const std::vector<double>& taps) {
  if (taps.size() == 1) return;
  const int r = int(taps.size() / 2);
  Eigen::VectorXd tmp(m.rows());
  for (int64_t j = 0; j < m.cols(); ++j) {
    auto col = m.col(j);
    tmp.setZero();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0;
        for (int k = -r; k <= r; ++k)
          if (x + k >= 0 && x + k < w) s += taps[size_t(k + r)] * col(int64_t(y) * w + x + k);
        tmp(int64_t(y) * w + x) = s;
      }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0;
        for (int k = -r; k <= r; ++k)
          if (y + k >= 0 && y + k < h) s += taps[size_t(k + r)] * tmp(int64_t(y + k) * w + x);
        col(int64_t(y) * w + x) = s;
      }
  }
}

}  // namespace

DenseTransport MakeDenseScene(const std::string& name, const DenseSceneOptions& o) {
  o.Check();
  DenseSceneDescription(name);  // validates the name
  const int W = o.width, H = o.height;
  const int64_t n = int64_t(W) * H;
  const bool groove = name != "plane";
  const bool textured = name != "groove-white";
  // Orthographic view straight into the groove: pixel x maps to X in (-1, 1); the left face
  // (X < 0) is Z = -X, the right face Z = X: two planes at 90 degrees, each tilted 45 degrees.
  const double tilt_cos = groove ? std::sqrt(0.5) : 1.0;
  const double patch_area = (2.0 / W) * (2.0 / H) / tilt_cos;
  std::vector<double> px(static_cast<size_t>(n)), py(px), pz(px);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      px[i] = (x + 0.5) / W * 2 - 1;
      py[i] = (y + 0.5) / H * 2 - 1;
      pz[i] = groove ? std::abs(px[i]) : 0.0;
    }
  const std::vector<double> taps = Taps(o.psf_sigma_px);
  DenseTransport t;
  t.width = W;
  t.height = H;
  for (int c = 0; c < o.channels; ++c) {
    std::vector<double> rho = textured ? Texture(W, H, o.seed, c) : std::vector<double>(size_t(n), 0.8);
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (int64_t i = 0; i < n; ++i) m(i, i) = rho[size_t(i)] * tilt_cos / kPi;
    if (groove) {
      const double s = 1.0 / std::sqrt(2.0);
      for (int64_t i = 0; i < n; ++i) {
        if (px[size_t(i)] >= 0) continue;  // i on the left face, j on the right face
        const double nix = s, niz = s;     // left face normal, towards the right face
        for (int64_t j = 0; j < n; ++j) {
          if (px[size_t(j)] < 0) continue;
          const double njx = -s, njz = s;
          const double dx = px[size_t(j)] - px[size_t(i)], dy = py[size_t(j)] - py[size_t(i)],
                       dz = pz[size_t(j)] - pz[size_t(i)];
          const double r2 = std::max(dx * dx + dy * dy + dz * dz, patch_area);
          const double r = std::sqrt(r2);
          const double ci = (nix * dx + niz * dz) / r, cj = -(njx * dx + njz * dz) / r;
          if (ci <= 0 || cj <= 0) continue;
          const double f = rho[size_t(i)] * rho[size_t(j)] * ci * cj * patch_area / (kPi * r2) *
                           tilt_cos / kPi;
          m(i, j) = f;
          m(j, i) = f;
        }
      }
    }
    // K M K: blur columns, transpose (M stays symmetric), blur columns again.
    BlurColumns(m, W, H, taps);
    m.transposeInPlace();
    BlurColumns(m, W, H, taps);
    // Exact symmetry after rounding to float.
    Eigen::MatrixXf mf = m.cast<float>();
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = j + 1; i < n; ++i) mf(j, i) = mf(i, j);
    t.channel.push_back(std::move(mf));
  }
  return t;
}

}  // namespace sp::core

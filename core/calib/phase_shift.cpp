#include "core/calib/phase_shift.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

PhaseShift::PhaseShift(int projector_width, int projector_height, double period_px, int steps)
    : width_(projector_width), height_(projector_height), period_(period_px), steps_(steps) {
  if (width_ < 1 || height_ < 1)
    throw std::invalid_argument("phase shifting for a projector of " + std::to_string(width_) +
                                " x " + std::to_string(height_) + " pixels; it needs at least 1 x 1");
  if (!(period_ >= 2))
    throw std::invalid_argument("phase-shift period of " + std::to_string(period_) +
                                " px; it must be at least 2 projector pixels");
  if (steps_ < 3)
    throw std::invalid_argument("phase shifting with " + std::to_string(steps_) +
                                " steps; it needs at least 3");
}

Image PhaseShift::Pattern(int k) const {
  if (k < 0 || k >= patterns())
    throw std::invalid_argument("phase-shift pattern " + std::to_string(k) + " of " +
                                std::to_string(patterns()));
  const bool along_x = k < steps_;
  const double t = 2 * kPi * (k % steps_) / steps_;
  Image p(int64_t(width_) * height_, 1);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const double u = (along_x ? x : y) + 0.5;
      p(int64_t(y) * width_ + x) = 0.5 + 0.5 * std::cos(2 * kPi * u / period_ - t);
    }
  return p;
}

int64_t PhaseShift::Refine(const std::vector<Image>& images, double min_amplitude,
                           double max_shift_px, const std::vector<uint8_t>& valid,
                           std::vector<float>* x, std::vector<float>* y,
                           std::vector<uint8_t>* refined_pixels) const {
  if (int(images.size()) != patterns())
    throw std::invalid_argument("phase shifting needs " + std::to_string(patterns()) +
                                " images, got " + std::to_string(images.size()));
  const Eigen::Index n = images[0].rows();
  for (size_t k = 0; k < images.size(); ++k)
    if (images[k].rows() != n || images[k].cols() < 1)
      throw std::invalid_argument("phase-shift image " + std::to_string(k) + " has " +
                                  std::to_string(images[k].rows()) + " pixels, image 0 has " +
                                  std::to_string(n));
  if (valid.size() != size_t(n) || x->size() != size_t(n) || y->size() != size_t(n))
    throw std::invalid_argument("phase shifting: " + std::to_string(n) +
                                " camera pixels but coarse positions for " +
                                std::to_string(valid.size()));
  // The position (mod P) and amplitude of axis a at pixel i; false when too faint.
  const auto phase = [&](int axis, Eigen::Index i, double* position) {
    double s = 0, c = 0;
    for (int k = 0; k < steps_; ++k) {
      const double v = images[size_t(axis * steps_ + k)].row(i).mean();
      const double t = 2 * kPi * k / steps_;
      s += v * std::sin(t);
      c += v * std::cos(t);
    }
    const double amplitude = 2 * std::hypot(s, c) / steps_;
    if (!(amplitude >= min_amplitude) || amplitude <= 0) return false;
    double phi = std::atan2(s, c);
    if (phi < 0) phi += 2 * kPi;
    *position = phi / (2 * kPi) * period_;
    return true;
  };
  // The position congruent to p modulo P nearest to the coarse one, if within max_shift_px.
  const auto unwrap = [&](double p, double coarse, double* out) {
    const double refined = p + std::round((coarse - p) / period_) * period_;
    if (!(std::abs(refined - coarse) <= max_shift_px)) return false;
    *out = refined;
    return true;
  };
  if (refined_pixels) refined_pixels->assign(size_t(n), 0);
  int64_t refined = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!valid[size_t(i)]) continue;
    double px = 0, py = 0, rx = 0, ry = 0;
    if (!phase(0, i, &px) || !phase(1, i, &py)) continue;
    if (!unwrap(px, double((*x)[size_t(i)]), &rx) || !unwrap(py, double((*y)[size_t(i)]), &ry)) continue;
    (*x)[size_t(i)] = float(rx);
    (*y)[size_t(i)] = float(ry);
    if (refined_pixels) (*refined_pixels)[size_t(i)] = 1;
    ++refined;
  }
  return refined;
}

}  // namespace sp::core

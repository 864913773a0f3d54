#include "core/calib/gray_code.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

int BitsFor(int cells) {
  int b = 0;
  while ((1 << b) < cells) ++b;
  return std::max(1, b);
}

}  // namespace

uint32_t FromGray(uint32_t g) {
  uint32_t n = g;
  for (uint32_t s = 1; s < 32; s <<= 1) n ^= n >> s;
  return n;
}

GrayCode::GrayCode(int projector_width, int projector_height, int stripe_px)
    : width_(projector_width), height_(projector_height), stripe_(stripe_px) {
  if (width_ < 1 || height_ < 1)
    throw std::invalid_argument("Gray code for a projector of " + std::to_string(width_) + " x " +
                                std::to_string(height_) + " pixels; it needs at least 1 x 1");
  if (stripe_ < 1)
    throw std::invalid_argument("Gray-code stripe width " + std::to_string(stripe_) +
                                "; it must be >= 1 pixel");
  bits_x_ = BitsFor((width_ + stripe_ - 1) / stripe_);
  bits_y_ = BitsFor((height_ + stripe_ - 1) / stripe_);
}

Image GrayCode::Pattern(int k) const {
  if (k < 0 || k >= patterns())
    throw std::invalid_argument("Gray-code pattern " + std::to_string(k) + " of " +
                                std::to_string(patterns()));
  const int bit = k / 2;
  const bool inverse = k % 2 == 1;
  const bool along_x = bit < bits_x_;
  const int shift = along_x ? bits_x_ - 1 - bit : bits_y_ - 1 - (bit - bits_x_);
  Image p(int64_t(width_) * height_, 1);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const uint32_t cell = uint32_t((along_x ? x : y) / stripe_);
      const bool on = ((ToGray(cell) >> shift) & 1u) != 0;
      p(int64_t(y) * width_ + x) = (on != inverse) ? 1.0 : 0.0;
    }
  return p;
}

GrayCode::Decoded GrayCode::Decode(const std::vector<Image>& images, const DecodeOptions& o) const {
  if (int(images.size()) != patterns())
    throw std::invalid_argument("Gray-code decoding needs " + std::to_string(patterns()) +
                                " images, got " + std::to_string(images.size()));
  const Eigen::Index n = images[0].rows();
  std::vector<Eigen::VectorXd> lum;
  for (size_t k = 0; k < images.size(); ++k) {
    if (images[k].rows() != n || images[k].cols() < 1)
      throw std::invalid_argument("Gray-code image " + std::to_string(k) + " has " +
                                  std::to_string(images[k].rows()) + " pixels, image 0 has " +
                                  std::to_string(n));
    lum.push_back(images[k].rowwise().mean());
  }
  Decoded d;
  d.valid.assign(size_t(n), 0);
  d.projector_x.assign(size_t(n), -1.f);
  d.projector_y.assign(size_t(n), -1.f);
  d.direct = Image::Zero(n, 1);
  d.global = Image::Zero(n, 1);
  const double b = std::clamp(o.black_level, 0.0, 0.5);
  // The finest bits of each axis separate direct from global light (Nayar et al. 2006).
  std::vector<int> fine;
  for (int s = 0; s < o.separation_bits; ++s) {
    const int k = s + std::max(0, o.separation_skip);
    if (k < bits_x_) fine.push_back(bits_x_ - 1 - k);
    if (k < bits_y_) fine.push_back(bits_x_ + bits_y_ - 1 - k);
  }
  // The bits finer than the separation's, decided by comparison (see below).
  std::vector<int> finest = fine;
  for (int k = 0; k < std::max(0, o.separation_skip); ++k) {
    if (k < bits_x_) finest.push_back(bits_x_ - 1 - k);
    if (k < bits_y_) finest.push_back(bits_x_ + bits_y_ - 1 - k);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    double lmax = -1e300, lmin = 1e300;
    for (int bit : fine)
      for (int inv = 0; inv < 2; ++inv) {
        const double v = lum[size_t(2 * bit + inv)](i);
        lmax = std::max(lmax, v);
        lmin = std::min(lmin, v);
      }
    const double ld = (lmax - lmin) / (1 - b);
    const double lg = std::max(0.0, 2 * (lmin - b * lmax) / (1 - b * b));
    d.direct(i) = ld;
    d.global(i) = lg;
    if (!(ld > o.min_direct)) {
      ++d.dark;
      continue;
    }
    uint32_t gx = 0, gy = 0;
    bool ok = true;
    for (int bit = 0; bit < bits_x_ + bits_y_; ++bit) {
      const double p = lum[size_t(2 * bit)](i), q = lum[size_t(2 * bit + 1)](i);
      int value = -1;
      // Moreno and Taubin's rules: with more direct than global light, the brighter of pattern
      // and inverse wins; otherwise a bit is decided only when one image is at most the direct
      // light and the other at least the global light. The finest bits (those of the separation)
      // are fine enough that pattern and inverse receive the same global light, so the brighter
      // wins there too: a pixel that straddles one of their stripes' edges then lands in one of
      // the two neighbouring cells, which differ in that bit only.
      const bool fine_bit = std::find(finest.begin(), finest.end(), bit) != finest.end();
      if (ld > lg || fine_bit)
        value = p > q ? 1 : 0;
      else if (p <= ld && q >= lg)
        value = 0;
      else if (p >= lg && q <= ld)
        value = 1;
      if (value < 0) {
        ok = false;
        ++d.undecided_bits;
        continue;
      }
      if (bit < bits_x_)
        gx = (gx << 1) | uint32_t(value);
      else
        gy = (gy << 1) | uint32_t(value);
    }
    if (!ok) continue;
    const uint32_t cx = FromGray(gx), cy = FromGray(gy);
    if (int64_t(cx) * stripe_ >= width_ || int64_t(cy) * stripe_ >= height_) continue;
    // The centre of the code's cell (the last cell of a row or column may be narrower).
    const double x = 0.5 * (double(cx) * stripe_ + std::min<double>((cx + 1.0) * stripe_, width_));
    const double y = 0.5 * (double(cy) * stripe_ + std::min<double>((cy + 1.0) * stripe_, height_));
    d.valid[size_t(i)] = 1;
    d.projector_x[size_t(i)] = float(x);
    d.projector_y[size_t(i)] = float(y);
    ++d.decoded;
  }
  return d;
}

}  // namespace sp::core

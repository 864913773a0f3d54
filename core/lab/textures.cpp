#include "core/lab/textures.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <glm/geometric.hpp>
#include <utility>

namespace sp::core {

namespace {

// SplitMix64 finaliser: a well-mixed 64-bit hash.
uint64_t Mix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from lattice coordinates, a seed and a salt.
double Hash01(int64_t i, int64_t j, uint64_t seed, uint64_t salt) {
  const uint64_t h =
      Mix(Mix(Mix(seed ^ (salt * 0x632be59bd9b4e019ULL)) + static_cast<uint64_t>(i)) +
          static_cast<uint64_t>(j));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double Smooth(double f) { return f * f * (3 - 2 * f); }

double LatticeNoise(const glm::dvec2& p, uint64_t seed, uint64_t salt) {
  const double fx = std::floor(p.x), fy = std::floor(p.y);
  const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = Smooth(p.x - fx), ty = Smooth(p.y - fy);
  const double a = Hash01(ix, iy, seed, salt), b = Hash01(ix + 1, iy, seed, salt);
  const double c = Hash01(ix, iy + 1, seed, salt), d = Hash01(ix + 1, iy + 1, seed, salt);
  return (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
}

glm::dvec3 Clamp01(const glm::dvec3& v) {
  return {std::clamp(v.x, 0.0, 1.0), std::clamp(v.y, 0.0, 1.0), std::clamp(v.z, 0.0, 1.0)};
}

// Distance from p to the segment [a, b].
double SegmentDistance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b) {
  const glm::dvec2 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

}  // namespace

double LatticeRandom(int64_t i, int64_t j, uint64_t seed) { return Hash01(i, j, seed, 0x1a7); }

Texture ConstantTexture(const glm::dvec3& value) {
  return [value](const glm::dvec2&) { return value; };
}

double ValueNoise(const glm::dvec2& st, double scale, int octaves, uint64_t seed) {
  double sum = 0, norm = 0, amp = 1, freq = 1 / scale;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * LatticeNoise(st * freq, seed, static_cast<uint64_t>(o) + 1);
    norm += amp;
    amp *= 0.5;
    freq *= 2;
  }
  return norm > 0 ? sum / norm : 0.5;
}

Texture CheckerTexture(double cell, const glm::dvec3& a, const glm::dvec3& b, double noise,
                       uint64_t seed) {
  return [=](const glm::dvec2& st) {
    const auto cx = static_cast<int64_t>(std::floor(st.x / cell));
    const auto cy = static_cast<int64_t>(std::floor(st.y / cell));
    const glm::dvec3 base = ((cx + cy) % 2 == 0) ? a : b;
    const double n = ValueNoise(st, cell * 0.5, 3, seed) - 0.5;
    return Clamp01(base * (1 + 2 * noise * n));
  };
}

Texture NoiseTexture(double scale, const glm::dvec3& lo, const glm::dvec3& hi, uint64_t seed) {
  return [=](const glm::dvec2& st) {
    const glm::dvec3 n{ValueNoise(st, scale, 4, seed), ValueNoise(st, scale, 4, seed + 101),
                       ValueNoise(st, scale, 4, seed + 202)};
    return Clamp01(lo + (hi - lo) * n);
  };
}

Texture TextTexture(const TextTextureOptions& o, uint64_t seed) {
  // The stroke set of a glyph box [0,1] x [0,1] (y down): three bars, four half-stems, two
  // diagonals and an ascender.
  static const std::array<std::pair<glm::dvec2, glm::dvec2>, 10> kStrokes = {{
      {{0, 0}, {1, 0}},
      {{0, 0.5}, {1, 0.5}},
      {{0, 1}, {1, 1}},
      {{0, 0}, {0, 0.5}},
      {{0, 0.5}, {0, 1}},
      {{1, 0}, {1, 0.5}},
      {{1, 0.5}, {1, 1}},
      {{0, 1}, {1, 0}},
      {{0, 0}, {1, 1}},
      {{0, -0.45}, {0, 0.5}},
  }};
  return [o, seed](const glm::dvec2& st) {
    const glm::dvec2 p = st - glm::dvec2(o.margin);
    const glm::dvec2 body = o.page_size - glm::dvec2(2 * o.margin);
    if (p.x < 0 || p.y < 0 || p.x >= body.x || p.y >= body.y) return o.paper;
    const double lh = o.line_height;
    const auto line = static_cast<int64_t>(std::floor(p.y / lh));
    const double fy = p.y / lh - static_cast<double>(line);
    // Blank lines between paragraphs; the last line of a paragraph stops early.
    if (Hash01(line, 0, seed, 11) < 0.1) return o.paper;
    const double line_end =
        Hash01(line, 1, seed, 12) < 0.2 ? (0.3 + 0.5 * Hash01(line, 2, seed, 13)) * body.x : body.x;
    if (p.x >= line_end) return o.paper;
    const double pitch = 0.55 * lh;
    const auto glyph = static_cast<int64_t>(std::floor(p.x / pitch));
    if (Hash01(line, glyph, seed, 14) < 0.17) return o.paper;  // a space between words
    const double fx = p.x / pitch - static_cast<double>(glyph);
    // Glyph box: 60% of the pitch wide, 55% of the line high; distances in line heights.
    const double bw = 0.6 * pitch / lh, bh = 0.55;
    const glm::dvec2 q{(fx * pitch / lh - 0.2 * pitch / lh) / bw, (fy - 0.3) / bh};
    const uint64_t bits = Mix(Mix(seed ^ 0x5bd1e995ULL) + static_cast<uint64_t>(line) * 7919 +
                              static_cast<uint64_t>(glyph));
    // Each stroke is on with probability 3/8; glyphs with fewer than two get two more.
    uint32_t mask = 0;
    for (size_t k = 0; k < 9; ++k)
      if (((bits >> (3 * k)) & 7) < 3) mask |= 1u << k;
    if (((bits >> 40) & 7) == 0) mask |= 1u << 9;  // an ascender, now and then
    if (std::bitset<10>(mask).count() < 2)
      mask |= (1u << ((bits >> 44) % 9)) | (1u << ((bits >> 52) % 9));
    double nearest = 1e9;
    for (size_t k = 0; k < kStrokes.size(); ++k) {
      if (!(mask & (1u << k))) continue;
      const glm::dvec2 a{kStrokes[k].first.x * bw, kStrokes[k].first.y * bh};
      const glm::dvec2 b{kStrokes[k].second.x * bw, kStrokes[k].second.y * bh};
      nearest = std::min(nearest, SegmentDistance({q.x * bw, q.y * bh}, a, b));
    }
    const double half_width = 0.055;
    return nearest < half_width ? o.ink : o.paper;
  };
}

Texture Tinted(Texture texture, const glm::dvec3& tint) {
  return [t = std::move(texture), tint](const glm::dvec2& st) { return t(st) * tint; };
}

}  // namespace sp::core

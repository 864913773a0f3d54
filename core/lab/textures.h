#pragma once

#include <cstdint>
#include <functional>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace sp::core {

// A procedural RGB quantity over a surface (diffuse albedo, retroreflective gain), as a function of
// the surface coordinates st in scene units (metres of the scene's own scale). Pure and
// thread-safe: the seeded hashes replace random generators, so a seed gives the same texture
// everywhere.
//
//   Texture page = TextTexture({.line_height = 0.05}, 11);
//   glm::dvec3 rho = page({0.3, 0.7});
using Texture = std::function<glm::dvec3(const glm::dvec2& st)>;

// The same albedo everywhere.
Texture ConstantTexture(const glm::dvec3& value);

// A uniform pseudo-random number in [0, 1) for lattice point (i, j): a seeded hash, so layouts
// and textures need no generator state.
double LatticeRandom(int64_t i, int64_t j, uint64_t seed);

// Smooth value noise in [0, 1]: `octaves` octaves of bilinear-smoothstep lattice noise whose
// coarsest lattice has spacing `scale` (scene units). Deterministic for a seed.
double ValueNoise(const glm::dvec2& st, double scale, int octaves, uint64_t seed);

// Checkerboard of squares of side `cell` (scene units) alternating albedos a and b, modulated by
// value noise of relative amplitude `noise` (0: plain); clamped to [0, 1].
Texture CheckerTexture(double cell, const glm::dvec3& a, const glm::dvec3& b, double noise,
                       uint64_t seed);

// Coloured value noise between albedos lo and hi (blotches of size `scale`, scene units).
Texture NoiseTexture(double scale, const glm::dvec3& lo, const glm::dvec3& hi, uint64_t seed);

// Options of the text-like texture: lines of glyphs made of pen strokes.
struct TextTextureOptions {
  double line_height = 0.06;           // distance between text lines, scene units
  double margin = 0.08;                // blank margin inside the page rectangle, scene units
  glm::dvec2 page_size{1, 1};          // page rectangle [0, page_size] in st, scene units
  glm::dvec3 paper{0.85, 0.83, 0.78};  // paper albedo
  glm::dvec3 ink{0.04, 0.04, 0.05};    // ink albedo
};

// Printed-page look: lines of words whose glyphs are 2 to 5 strokes chosen from a 3x2 cell
// stroke set, so that the texture has the sharp, high-contrast edges of text. Deterministic for
// a seed.
Texture TextTexture(const TextTextureOptions& options, uint64_t seed);

// Multiplies a texture by a constant RGB tint.
Texture Tinted(Texture texture, const glm::dvec3& tint);

}  // namespace sp::core

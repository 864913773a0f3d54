#pragma once

// A family of random scenes whose dense light transport is computed by a small renderer of its
// own, independent of the project's virtual lab, so that the acquisition engine can be judged on
// transport it was not built around.
//
// A coaxial pinhole projector/camera (one centre, one pixel grid) looks into a random room of
// textured Lambertian quads with one or two objects in it. Pixel j of the projector at value 1
// emits unit radiance into its pixel cone; camera pixel i reads the flux through its pixel cone.
// With identical cones this convention is reciprocal, so T is symmetric: T = T^T exactly.

#include <cstdint>
#include <string>

#include "core/engine/dense_measurement.h"

namespace sp::foreign {

struct ForeignSceneParams {
  int width = 32, height = 32;
  int channels = 3;              // 1 or 3
  double blur_px = 1.0;          // optics blur sigma, pixels, drawn in [0.5, 1.5] by Draw
  double noise_relative = 1e-4;  // noise sigma relative to the brightest floodlit pixel, drawn
                                 // log-uniform in [1e-5, 1e-3] by Draw (reported, not applied)
  uint64_t seed = 1;             // scene geometry, textures and slab
  int kind = 0;                  // 0: textured Lambertian quads (radiosity with visibility),
                                 // 1: the same plus a translucent slab (subsurface kernel)
};

// Draws random parameters for member `index` of the family from `family_seed`. Even indices are
// kind 0, odd indices kind 1, so that any prefix of the family holds both kinds.
ForeignSceneParams Draw(uint64_t family_seed, int index, int width, int height, int channels = 3);

// Builds the dense transport: n x n per channel, n = width * height, exactly symmetric,
// non-negative and finite, scaled so that the brightest floodlit pixel (row sum) is 1.
// Throws std::invalid_argument on bad parameters. 64 x 64 takes 2-3 s and under 0.3 GB.
sp::core::DenseTransport MakeForeignScene(const ForeignSceneParams& p);

// The noise sigma in units of T for `noise_relative`: noise_relative times the maximum over
// pixels and channels of the floodlit image (the row sums of T).
double NoiseSigma(const sp::core::DenseTransport& t, double noise_relative);

// The scene of `p` behind a dense measurement whose Gaussian noise is p.noise_relative of the
// brightest floodlit pixel (NoiseSigma), seeded by p.seed.
sp::core::DenseMeasurement MakeForeignMeasurement(const ForeignSceneParams& p);

// One line: kind, size, blur, noise and seed.
std::string Describe(const ForeignSceneParams& p);

}  // namespace sp::foreign

#pragma once

#include <cstdint>

namespace sp::core {

// Options of the simulated scenes of the virtual lab (see scenes.h). Plain values; Check() says
// what is wrong in a sentence.
struct SceneOptions {
  int width = 128;   // ray image width, pixels (projector = camera, coaxial)
  int height = 128;  // ray image height, pixels
  int channels = 3;  // 1 (grey: mean of the RGB albedos) or 3 (RGB albedo)
  double psf_sigma_px =
      0.6;                // Gaussian optics blur shared by projector and camera, pixels (0: none)
  uint64_t seed = 7;      // texture and layout seed
  int supersampling = 2;  // sub-samples per pixel side when tracing rays (1..4)
  int max_patches =
      4096;  // most coarse patches carrying inter-reflection (dense kernel, 64 MB at 4096)
  double asymmetry = 0.03;  // `asymmetric`: strength of the lens ghost, share of the light (0..0.5)
  double dark_scale = 1e-4;  // `dark`: the whole transport relative to the bright scene (0..1]
  double retro_gain =
      500;  // `hdr-extreme`: retroreflective spot, x a white diffuse surface (1..1e6)
  double mirror_reflectance = 0.9;  // `mirror`, `lightfield-3x3`: reflectance of the mirrors (0..1]
  // Throws std::invalid_argument naming the first bad field and its value.
  void Check() const;
};

}  // namespace sp::core

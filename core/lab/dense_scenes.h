#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/engine/dense_measurement.h"

namespace sp::core {

// Options of the small dense scenes (a coaxial orthographic projector/camera looking at them).
struct DenseSceneOptions {
  int width = 32;            // ray image width, pixels
  int height = 32;           // ray image height, pixels
  int channels = 1;          // 1 (grey) or 3 (RGB albedo tints)
  double psf_sigma_px = 0.6; // Gaussian optics blur of projector and camera, pixels (0: none)
  uint64_t seed = 7;         // texture noise seed
  void Check() const;
};

// Names of the dense scenes ("plane", "groove-white", "groove-textured").
std::vector<std::string> DenseSceneNames();
// One-line description of a dense scene.
std::string DenseSceneDescription(const std::string& name);

// Builds the dense, exactly symmetric transport of a named scene:
//   plane            a textured diffuse plane: direct bounce only, blurred by the optics;
//   groove-white     two white diffuse planes at 90 degrees (a V-groove), one inter-reflection;
//   groove-textured  the same groove with checker-and-noise texture on both faces.
// T = K (D + R) K with D the direct bounce (albedo x cosine), R the one-bounce inter-reflection
// rho_i rho_j cos_i cos_j A / (pi r^2) between the faces, and K the symmetric optics blur.
// Throws std::invalid_argument for an unknown name or bad options.
DenseTransport MakeDenseScene(const std::string& name, const DenseSceneOptions& options);

}  // namespace sp::core

#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/image.h"

namespace sp::hw {

// The correspondence between the ray space the engine measures and the devices' pixels, from
// calibration (which is not part of hw); identity when uncalibrated. A ray is one projector
// pixel and one position in the camera image (coaxial rig: the same line of sight).
//
//   PixelMap map;                       // identity over the projector's pixels
//   PixelMap m = PixelMap::Identity(310, 350);
//   m.camera_x[ray] = 12.25f;           // calibrated: the ray's camera position
//
// Ray index: y * width + x. Immutable once handed to a rig; its functions are pure.
struct PixelMap {
  int width = 0;  // ray space size, pixels; 0 x 0: the projector's size (see Resolved)
  int height = 0;
  // Per ray, its projector pixel (py * projector width + px); empty: ray (x, y) is projector
  // pixel (x, y). Projector pixels no ray names stay black.
  std::vector<int32_t> projector_pixel;
  // Per ray, its position in the camera image (pixel centres at integer coordinates), sampled
  // bilinearly; empty: ray (x, y) is camera pixel (x, y).
  std::vector<float> camera_x;
  std::vector<float> camera_y;

  // An uncalibrated map of width x height rays.
  static PixelMap Identity(int width, int height);
  int64_t rays() const { return int64_t(width) * height; }
  bool identity() const { return projector_pixel.empty() && camera_x.empty(); }
  // The map with its size filled in from the projector when it was 0 x 0.
  PixelMap Resolved(int projector_width, int projector_height) const;
  // Throws std::invalid_argument, saying what does not fit, unless the map fits a projector
  // and a camera of these sizes (every ray's pixels inside them, tables of the right length).
  void Check(int projector_width, int projector_height, int camera_width, int camera_height) const;

  // The projector image (projector pixels x channels) that shows `pattern` (rays x channels).
  core::Image ToProjector(const core::Image& pattern, int projector_width,
                          int projector_height) const;
  // The rays' values (rays x channels) from a camera image and its variance (camera pixels x
  // channels): bilinear weights w, variance sum(w^2 var). Either output may be null.
  void ToRays(const core::Image& camera, const core::Image& camera_variance, int camera_width,
              int camera_height, core::Image* rays, core::Image* rays_variance) const;
};

}  // namespace sp::hw

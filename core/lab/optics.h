#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/image.h"

namespace sp::core {

// Normalised taps of a 1-D Gaussian of `sigma_px` pixels, radius ceil(3 sigma) (at least 1); a
// single tap {1} for sigma 0 (no blur).
std::vector<double> GaussianTaps(double sigma_px);

// A rectangle of the ray image, pixels.
struct PixelRect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
};

// Blurs, in place, the rectangle `rect` of one image plane (row-major, `width` pixels per row)
// with the separable kernel taps x taps, treating everything outside the rectangle as zero. The
// operator is a symmetric matrix (zero padding, symmetric taps): the rig's projector and camera
// share it because they share the lens. Thread-safe for distinct planes.
void BlurRect(double* plane, int width, const PixelRect& rect, const std::vector<double>& taps);

// Blurs every channel (column) of a width x height image in place.
void BlurImage(Image& image, int width, int height, const std::vector<double>& taps);

// A lens ghost: a dim, inverted, half-size copy of the camera image about the image centre
// (light arriving at image position x also lands at centre - (x - centre) / 2), as from an
// internal reflection between lens elements. The mapping is not an involution, so adding it
// breaks the symmetry of T: it models the controlled departure from reciprocity of a real rig.
class LensGhost {
 public:
  LensGhost() = default;
  LensGhost(int width, int height);
  // Adds strength * ghost(image) to image (every channel); energy-conserving bilinear splat, so
  // the ghost carries `strength` of the light in the image.
  void AddTo(Image& image, double strength) const;

 private:
  struct Splat {
    int64_t target[4];
    double weight[4];
  };
  std::vector<Splat> splats_;  // per source pixel
};

}  // namespace sp::core

#include "core/lab/scene_options.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

template <typename T>
void Require(bool ok, const char* field, T value, const char* what) {
  if (ok) return;
  std::ostringstream s;
  s << "scene option " << field << " = " << value << " is invalid: " << what << ".";
  throw std::invalid_argument(s.str());
}

}  // namespace

void SceneOptions::Check() const {
  Require(width >= 1 && width <= 8192, "width", width,
          "the ray image must be 1 to 8192 pixels wide");
  Require(height >= 1 && height <= 8192, "height", height,
          "the ray image must be 1 to 8192 pixels high");
  Require(static_cast<int64_t>(width) * height <= (int64_t{1} << 24), "width x height",
          static_cast<int64_t>(width) * height, "at most 16.7 million rays are supported");
  Require(channels == 1 || channels == 3, "channels", channels, "use 1 (grey) or 3 (RGB)");
  Require(std::isfinite(psf_sigma_px) && psf_sigma_px >= 0 && psf_sigma_px <= 8, "psf_sigma_px",
          psf_sigma_px, "the optics blur must be between 0 and 8 pixels");
  Require(supersampling >= 1 && supersampling <= 4, "supersampling", supersampling,
          "use 1 to 4 sub-samples per pixel side");
  Require(max_patches >= 16 && max_patches <= 16384, "max_patches", max_patches,
          "the inter-reflection needs 16 to 16384 patches");
  Require(std::isfinite(asymmetry) && asymmetry >= 0 && asymmetry <= 0.5, "asymmetry", asymmetry,
          "the lens ghost may carry 0 to 0.5 of the light");
  Require(std::isfinite(dark_scale) && dark_scale > 0 && dark_scale <= 1, "dark_scale", dark_scale,
          "the dark scene is scaled by a factor in (0, 1]");
  Require(std::isfinite(retro_gain) && retro_gain >= 1 && retro_gain <= 1e6, "retro_gain",
          retro_gain, "the retroreflective gain must be between 1 and 1e6");
  Require(std::isfinite(mirror_reflectance) && mirror_reflectance > 0 && mirror_reflectance <= 1,
          "mirror_reflectance", mirror_reflectance,
          "a mirror reflects a share in (0, 1] of the light");
}

}  // namespace sp::core

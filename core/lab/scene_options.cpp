#include "core/lab/scene_options.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/check.h"

namespace sp::core {

void SceneOptions::Check() const {
  CheckOption(width >= 1 && width <= 8192, "width", "1 to 8192 pixels", width);
  CheckOption(height >= 1 && height <= 8192, "height", "1 to 8192 pixels", height);
  CheckOption(static_cast<int64_t>(width) * height <= (int64_t{1} << 24), "width x height",
              "at most 16777216 rays (16.7 million)", static_cast<int64_t>(width) * height);
  CheckOption(channels == 1 || channels == 3, "channels", "1 (grey) or 3 (RGB)", channels);
  CheckOption(std::isfinite(psf_sigma_px) && psf_sigma_px >= 0 && psf_sigma_px <= 8, "psf_sigma_px",
              "an optics blur between 0 and 8 pixels", psf_sigma_px);
  CheckOption(supersampling >= 1 && supersampling <= 4, "supersampling",
              "1 to 4 sub-samples per pixel side", supersampling);
  CheckOption(max_patches >= 16 && max_patches <= 16384, "max_patches",
              "16 to 16384 patches (the inter-reflection's)", max_patches);
  CheckOption(std::isfinite(asymmetry) && asymmetry >= 0 && asymmetry <= 0.5, "asymmetry",
              "a share of the light in [0, 0.5] (the lens ghost's)", asymmetry);
  CheckOption(std::isfinite(dark_scale) && dark_scale > 0 && dark_scale <= 1, "dark_scale",
              "a factor in (0, 1] (the dark scene's)", dark_scale);
  CheckOption(std::isfinite(retro_gain) && retro_gain >= 1 && retro_gain <= 1e6, "retro_gain",
              "between 1 and 1e6", retro_gain);
  CheckOption(
      std::isfinite(mirror_reflectance) && mirror_reflectance > 0 && mirror_reflectance <= 1,
      "mirror_reflectance", "a share of the light in (0, 1]", mirror_reflectance);
}

}  // namespace sp::core

#include <algorithm>
#include <cmath>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/calib/view_regions.h"
#include "core/base/format.h"

namespace sp::core {

using calib_detail::Luminance;
using calib_detail::Quantile;

ExposureResult RunExposureStep(RawRig& rig, const ExposureOptions& o) {
  const CameraModelOptions& cam = rig.camera_model();
  const RigIdentity id = rig.identity();
  const int64_t np = int64_t(id.projector_width) * id.projector_height;
  ExposureResult r;

  // Projector off: the sensor's dark level.
  rig.SetProjectorOn(false);
  const Frame dark = rig.Expose(cam.base_exposure_us);
  r.dark_level_dn = dark.dn.cast<double>().mean();
  rig.SetProjectorOn(true);

  // Projector white: auto-exposure to put the 99th percentile at the target.
  rig.Show(Image::Ones(np, 1));
  const double usable = std::max(1.0, cam.saturation_dn() - r.dark_level_dn);
  double t = cam.base_exposure_us;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Frame f = rig.Expose(t);
    std::vector<double> v(size_t(f.dn.size()));
    int64_t sat = 0;
    for (Eigen::Index i = 0; i < f.dn.size(); ++i) {
      v[size_t(i)] = double(f.dn.data()[i]) - r.dark_level_dn;
      if (IsSaturated(f.dn.data()[i], cam)) ++sat;
    }
    const double share = double(sat) / double(std::max<Eigen::Index>(1, f.dn.size()));
    const double frac = Quantile(v, 0.99) / usable;
    if (share > 1e-3) {
      t /= 4;
      continue;
    }
    if (std::abs(frac - o.target_fraction) <= 0.2 * o.target_fraction) break;
    t *= std::clamp(o.target_fraction / std::max(frac, 1e-3), 1.0 / 16, 16.0);
  }
  const RawImage white = CaptureRaw(rig, t, r.dark_level_dn);
  r.exposure_us = t = white.exposure_us;  // as the camera applied it
  r.white = white.value;
  r.saturated_share =
      double(white.saturated) / double(std::max<Eigen::Index>(1, white.value.size()));
  {
    std::vector<double> v(white.value.data(), white.value.data() + white.value.size());
    r.white_fraction =
        Quantile(v, 0.99) * cam.sensitivity_e_per_unit_us * white.exposure_us / cam.gain_e_per_dn /
        usable;
  }
  // Projector black (its light leak) and off, both at a longer exposure: they are dim.
  const double t_dim = t * std::max(1, o.black_exposure_factor);
  rig.Show(Image::Zero(np, 1));
  r.black = CaptureRaw(rig, t_dim, r.dark_level_dn).value;
  rig.SetProjectorOn(false);
  r.off = CaptureRaw(rig, t_dim, r.dark_level_dn).value;
  rig.SetProjectorOn(true);

  const Eigen::VectorXd w = Luminance(r.white), b = Luminance(r.black), off = Luminance(r.off);
  std::vector<double> contrast(size_t(w.size()));
  for (Eigen::Index i = 0; i < w.size(); ++i) contrast[size_t(i)] = w(i) - b(i);
  const double p99 = Quantile(contrast, 0.99);
  r.lit.assign(size_t(w.size()), 0);
  double sum_white = 0, sum_black = 0;
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (p99 > 0 && w(i) - b(i) > o.lit_fraction * p99) {
      r.lit[size_t(i)] = 1;
      ++r.lit_pixels;
      sum_white += w(i) - off(i);
      sum_black += b(i) - off(i);
    }
  // Divides by the lit pixels' white signal; with none lit the black level stays 0 and fails.
  r.black_level = sum_white > 0 ? std::max(0.0, sum_black / sum_white) : 0.0;
  r.contrast = sum_black > 0 ? sum_white / sum_black : 0.0;
  r.black_level_measured = rig.projector_switchable();
  if (const RigTruth* truth = rig.truth()) r.true_black_level = truth->black_level();
  const ViewLabels views =
      LabelViews(r.lit, id.camera_width, id.camera_height, o.views_x, o.views_y, o.min_area_share);
  r.view = views.label;
  r.views_found = views.found;
  r.regions = views.regions;

  std::string why;
  if (r.lit_pixels == 0)
    why = "no camera pixel is lit by the projector";
  else if (r.views_found != o.views_x * o.views_y)
    why = Format(
        "%d lit regions of view size, expected %d: place the white target so that it fills every "
        "mirror",
        r.views_found, o.views_x * o.views_y);
  else if (r.saturated_share > 1e-3)
    why = "the white image saturates";
  else if (r.white_fraction < 0.3 || r.white_fraction > 0.9)
    why = "no exposure puts white between 30% and 90% of the range";
  else if (r.black_level > o.max_black_level)
    why = "the projector's black level is too high";
  r.report.passed = why.empty();
  const std::string black =
      r.black_level_measured
          ? Format("black level %.3f%% of white (contrast %.0f:1)", 100 * r.black_level, r.contrast)
          : std::string("black level not measured (the projector cannot be switched off: its "
                        "black counts as dark)");
  r.report.summary =
      Format("exposure %.0f us, white p99 at %.0f%% of the range, dark level %.1f DN, ",
             r.exposure_us, 100 * r.white_fraction, r.dark_level_dn) +
      black +
      Format(", %lld lit pixels in %d view%s", static_cast<long long>(r.lit_pixels),
             r.views_found, r.views_found == 1 ? "" : "s") +
      (why.empty() ? "" : ": " + why);
  r.report.preview = r.white;
  r.report.preview_width = id.camera_width;
  r.report.preview_height = id.camera_height;
  return r;
}

}  // namespace sp::core

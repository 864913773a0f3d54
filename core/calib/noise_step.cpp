#include <algorithm>
#include <cmath>
#include <vector>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/base/format.h"

namespace sp::core {

using calib_detail::Luminance;
using calib_detail::Quantile;

namespace {

// Mean and temporal variance ((A - B)^2 / 2, averaged) of the samples `use` of two frames, and
// the share of those samples at or above `clip` in either frame.
struct PairFigures {
  double mean = 0;
  double variance = 0;
  double clipped = 0;
};
PairFigures Pair(const Frame& a, const Frame& b, const std::vector<Eigen::Index>& use, int clip) {
  PairFigures f;
  if (use.empty()) return f;
  int64_t clipped = 0;
  for (Eigen::Index i : use) {
    const double x = a.dn.data()[i], y = b.dn.data()[i];
    f.mean += x + y;
    f.variance += (x - y) * (x - y);
    if (x >= clip || y >= clip) ++clipped;
  }
  const double n = double(use.size());
  f.mean /= 2 * n;
  f.variance /= 2 * n;
  f.clipped = double(clipped) / n;
  return f;
}

}  // namespace

CameraModelOptions CameraNoiseProfile::Apply(CameraModelOptions nominal) const {
  if (!measured || !(gain_dn_per_e > 0)) return nominal;
  // Photon transfer measures electrons, not radiance: the sensitivity follows the gain, so that
  // a DN stands for the same radiance as before (units of T stay the rig's).
  nominal.sensitivity_e_per_unit_us *= gain_e_per_dn() / nominal.gain_e_per_dn;
  nominal.gain_e_per_dn = gain_e_per_dn();
  nominal.read_noise_e = read_noise_e();
  nominal.dark_level_dn = dark_level_dn;
  // The clip was measured; the well is at least what the clip holds.
  nominal.full_well_e = std::max(nominal.full_well_e, (saturation_dn - dark_level_dn + 1) * gain_e_per_dn());
  return nominal;
}

NoiseResult RunNoiseStep(RawRig& rig, const ExposureResult& exposure, const NoiseOptions& o) {
  const CameraModelOptions& cam = rig.camera_model();
  const RigIdentity id = rig.identity();
  const int64_t np = int64_t(id.projector_width) * id.projector_height;
  NoiseResult r;

  // The samples measured: the lit pixels near the brightest, every channel.
  const Eigen::VectorXd white = Luminance(exposure.white);
  std::vector<double> lit_white;
  for (Eigen::Index i = 0; i < white.size(); ++i)
    if (size_t(i) < exposure.lit.size() && exposure.lit[size_t(i)]) lit_white.push_back(white(i));
  const double p99 = Quantile(lit_white, 0.99);
  std::vector<Eigen::Index> pixels;
  for (Eigen::Index i = 0; i < white.size(); ++i)
    if (size_t(i) < exposure.lit.size() && exposure.lit[size_t(i)] && p99 > 0 &&
        white(i) >= o.min_pixel_fraction * p99)
      pixels.push_back(i);
  r.pixels = int64_t(pixels.size());

  // The exposures: from far below the exposure step's to past saturation (the series ends
  // once half the samples clip, or at the camera's longest exposure).
  std::vector<Eigen::Index> use;
  auto samples = [&](const Frame& f) {
    if (!use.empty()) return;
    for (Eigen::Index c = 0; c < f.dn.cols(); ++c)
      for (Eigen::Index i : pixels) use.push_back(c * f.dn.rows() + i);  // column-major
  };
  int max_seen = 0;
  double last_t = -1;
  if (!pixels.empty()) {
    rig.Show(Image::Ones(np, 1));
    double t = exposure.exposure_us * o.first_exposure_fraction;
    for (int k = 0; k < o.max_points; ++k, t *= o.exposure_factor) {
      const Frame f1 = rig.Expose(t), f2 = rig.Expose(t);
      if (f1.exposure_us == last_t) break;  // the camera's longest exposure was reached
      last_t = f1.exposure_us;
      samples(f1);
      const PairFigures flat = Pair(f1, f2, use, cam.max_dn());
      for (Eigen::Index i : use)
        max_seen = std::max({max_seen, int(f1.dn.data()[i]), int(f2.dn.data()[i])});
      PhotonTransferPoint p;
      p.exposure_us = f1.exposure_us;
      p.mean_dn = flat.mean;
      p.variance_dn2 = flat.variance;
      p.saturated_share = flat.clipped;
      r.profile.points.push_back(p);
      if (flat.clipped >= 0.5) break;
    }
    // The dark pairs at the same exposures, in one pass with the projector black and off (a
    // projector that cannot be switched off shows black: its leak then counts as dark).
    rig.Show(Image::Zero(np, 1));
    rig.SetProjectorOn(false);
    for (PhotonTransferPoint& p : r.profile.points) {
      const Frame d1 = rig.Expose(p.exposure_us), d2 = rig.Expose(p.exposure_us);
      const PairFigures dark = Pair(d1, d2, use, cam.max_dn());
      p.dark_mean_dn = dark.mean;
      p.dark_variance_dn2 = dark.variance;
    }
    rig.SetProjectorOn(true);
  }

  CameraNoiseProfile& prof = r.profile;
  prof.camera = id.camera;
  prof.pixel_format = id.pixel_format;
  prof.camera_gain = id.camera_gain;
  prof.bits = cam.bits;
  prof.saturation_dn = max_seen;
  // Dark current (and, on a projector that cannot be switched off, its leak) grows with the
  // exposure: the dark level and the read noise are the dark figures extrapolated to zero
  // exposure (straight lines in the exposure time, EMVA 1288's dark current method).
  {
    double st = 0, stt = 0, sm = 0, smt = 0, sv = 0, svt = 0;
    for (const PhotonTransferPoint& p : prof.points) {
      st += p.exposure_us;
      stt += p.exposure_us * p.exposure_us;
      sm += p.dark_mean_dn;
      smt += p.dark_mean_dn * p.exposure_us;
      sv += p.dark_variance_dn2;
      svt += p.dark_variance_dn2 * p.exposure_us;
    }
    const double n = double(prof.points.size()), det = n * stt - st * st;
    auto intercept = [&](double sy, double syt) {
      if (n < 1) return 0.0;
      return det > 1e-12 * n * stt ? (sy * stt - st * syt) / det : sy / n;
    };
    prof.dark_level_dn = intercept(sm, smt);
    // Quantisation adds 1/12 DN^2 to every reading (EMVA 1288).
    prof.read_noise_dn = std::sqrt(std::max(0.0, intercept(sv, svt) - 1.0 / 12));
  }

  // The line through the origin, weighted by each point's noise: a temporal variance from N
  // samples has a standard deviation of sqrt(2 / N) of itself, and y is the difference of the
  // flat field's and the dark's. Fitted: unclipped points below fit_up_to of the clip where
  // shot noise is at least the dark noise (below, y is mostly the dark's noise).
  const double top = prof.dark_level_dn + o.fit_up_to * (prof.saturation_dn - prof.dark_level_dn);
  const double rel = std::sqrt(2.0 / double(std::max<size_t>(1, use.size())));
  auto sd = [&](const PhotonTransferPoint& p) {
    return rel * std::hypot(p.variance_dn2, p.dark_variance_dn2);
  };
  double sxy = 0, sxx = 0;
  int fitted = 0;
  for (PhotonTransferPoint& p : prof.points) {
    const double x = p.mean_dn - p.dark_mean_dn, y = p.variance_dn2 - p.dark_variance_dn2;
    p.fitted = p.saturated_share == 0 && x >= o.min_signal_dn && p.mean_dn <= top &&
               y >= p.dark_variance_dn2 && y > 0;
    if (!p.fitted) continue;
    const double w = 1 / (sd(p) * sd(p));
    sxy += w * x * y;
    sxx += w * x * x;
    ++fitted;
  }
  prof.gain_dn_per_e = sxx > 0 ? sxy / sxx : 0;
  // Linearity: how far a fitted point lies from the line beyond three of its deviations,
  // relative to the line.
  for (const PhotonTransferPoint& p : prof.points)
    if (p.fitted && prof.gain_dn_per_e > 0) {
      const double x = p.mean_dn - p.dark_mean_dn, y = p.variance_dn2 - p.dark_variance_dn2;
      const double off = std::max(0.0, std::abs(y - prof.gain_dn_per_e * x) - 3 * sd(p));
      prof.fit_nonlinearity = std::max(prof.fit_nonlinearity, off / (prof.gain_dn_per_e * x));
    }
  if (rig.truth()) {
    r.true_gain_e_per_dn = cam.gain_e_per_dn;
    r.true_read_noise_e = cam.read_noise_e;
  }

  std::string why;
  if (pixels.empty())
    why = "no camera pixel is lit: run the exposure step with the white target in view";
  else if (fitted < o.min_fit_points)
    why = Format("only %d exposures lie in the linear range (%d needed): the flat field is too "
                 "dim or saturates too soon",
                 fitted, o.min_fit_points);
  else if (!(prof.gain_dn_per_e > 0))
    why = "the variance does not grow with the signal";
  else if (prof.fit_nonlinearity > o.max_nonlinearity)
    why = Format("the variance is not linear in the signal (a point %.0f%% off the line): "
                 "the light or the camera changed during the series",
                 100 * prof.fit_nonlinearity);
  r.report.passed = why.empty();
  prof.measured = r.report.passed;
  r.report.summary =
      Format("gain %.4g DN/e (%.3g e/DN), read noise %.3g e (%.3g DN), dark %.1f DN, clip %.0f DN; "
             "%d of %d exposures fitted, off the line by at most %.1f%% beyond their noise, over "
             "%lld pixels",
             prof.gain_dn_per_e, prof.gain_e_per_dn(), prof.read_noise_e(), prof.read_noise_dn,
             prof.dark_level_dn, prof.saturation_dn, fitted, int(prof.points.size()),
             100 * prof.fit_nonlinearity, static_cast<long long>(r.pixels)) +
      (r.true_gain_e_per_dn > 0
           ? Format(" (true: %.3g e/DN, read noise %.3g e)", r.true_gain_e_per_dn, r.true_read_noise_e)
           : std::string()) +
      (why.empty() ? "" : ": " + why);
  r.report.preview = exposure.white;
  r.report.preview_width = id.camera_width;
  r.report.preview_height = id.camera_height;
  return r;
}

}  // namespace sp::core

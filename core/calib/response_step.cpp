#include <algorithm>
#include <cmath>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/base/format.h"

namespace sp::core {

namespace {

double Misfit(const std::vector<double>& d, const std::vector<double>& r, double gamma) {
  double s = 0;
  for (size_t k = 0; k < d.size(); ++k) {
    const double e = r[k] - std::pow(d[k], gamma);
    s += e * e;
  }
  return d.empty() ? 0.0 : std::sqrt(s / double(d.size()));
}

}  // namespace

ResponseResult RunResponseStep(RawRig& rig, const ExposureResult& exposure,
                               const ResponseOptions& o) {
  ResponseResult r;
  const RigIdentity id = rig.identity();
  const int64_t np = int64_t(id.projector_width) * id.projector_height;
  const int levels = std::max(3, o.levels);
  std::vector<double> sums;
  Image last;
  for (int k = 0; k < levels; ++k) {
    const double d = double(k) / (levels - 1);
    rig.Show(Image::Constant(np, 1, d));
    const HdrImage hdr = CaptureRawHdr(rig, FullBracket(rig.camera_model()));
    double s = 0;
    for (Eigen::Index i = 0; i < hdr.value.rows(); ++i)
      if (exposure.lit[size_t(i)]) s += hdr.value.row(i).sum();
    sums.push_back(s);
    r.response.drive.push_back(d);
    last = hdr.value;
  }
  // r(d) = (S(d) - S(0)) / (S(1) - S(0)): divides by the white signal, which the exposure step
  // has already required to be well above the noise.
  const double span = sums.back() - sums.front();
  for (double s : sums) r.response.response.push_back(span > 0 ? (s - sums.front()) / span : 0.0);
  // Golden-section search of the exponent that fits r(d) = d^gamma best (least squares).
  double lo = 0.3, hi = 5;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 80; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (Misfit(r.response.drive, r.response.response, a) <
        Misfit(r.response.drive, r.response.response, b))
      hi = b;
    else
      lo = a;
  }
  r.response.gamma = 0.5 * (lo + hi);
  r.response.fit_rms = Misfit(r.response.drive, r.response.response, r.response.gamma);
  if (const RigTruth* t = rig.truth()) r.true_gamma = t->gamma();
  std::string why;
  if (!(span > 0))
    why = "white is no brighter than black";
  else if (r.response.fit_rms > o.max_fit_rms)
    why = "the response is not a power law: check the projector's picture mode";
  r.report.passed = why.empty();
  r.report.summary = Format("%d levels; gamma %.3f, power-law misfit %.4f RMS", levels,
                            r.response.gamma, r.response.fit_rms) +
                     (r.true_gamma > 0 ? Format(" (the truth: %.3f)", r.true_gamma) : "") +
                     (why.empty() ? "" : ": " + why);
  r.report.preview = last;
  r.report.preview_width = id.camera_width;
  r.report.preview_height = id.camera_height;
  return r;
}

}  // namespace sp::core

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/calib/calibration_steps.h"
#include "core/calib/phase_shift.h"
#include "core/calib/step_util.h"
#include "core/base/format.h"

namespace sp::core {

using calib_detail::DistanceTo;
using calib_detail::Luminance;
using calib_detail::NominalCamera;
using calib_detail::Quantile;

CorrespondenceResult RunCorrespondenceStep(RawRig& rig, const ExposureResult& exposure,
                                           const AlignmentResult* alignment,
                                           const CorrespondenceOptions& o) {
  const RigIdentity id = rig.identity();
  const int pw = id.projector_width, ph = id.projector_height;
  const int cw = id.camera_width, ch = id.camera_height;
  const GrayCode code(pw, ph, o.stripe_px);
  CorrespondenceResult r;
  r.patterns = code.patterns();
  r.stripe_px = code.stripe_px();
  const Eigen::VectorXd w = Luminance(exposure.white), b = Luminance(exposure.black);
  GrayCode::DecodeOptions d;
  d.black_level = exposure.black_level;
  d.separation_bits = o.separation_bits;
  const Eigen::Vector2d offset = alignment ? alignment->offset_px : Eigen::Vector2d(0, 0);

  const size_t n = size_t(cw) * size_t(ch);
  r.decoded.valid.assign(n, 0);
  r.decoded.projector_x.assign(n, -1.f);
  r.decoded.projector_y.assign(n, -1.f);
  r.decoded.direct = Image::Zero(Eigen::Index(n), 1);
  r.decoded.global = Image::Zero(Eigen::Index(n), 1);
  r.own_white = Eigen::VectorXd::Zero(Eigen::Index(n));
  if (o.keep_images)
    r.images.assign(size_t(code.patterns()), Image::Zero(Eigen::Index(n), exposure.white.cols()));
  std::vector<Image> patterns;
  for (int k = 0; k < code.patterns(); ++k) patterns.push_back(code.Pattern(k));
  std::optional<PhaseShift> phase;
  std::vector<Image> phase_patterns;
  if (o.phase_steps > 0) {
    phase.emplace(pw, ph, o.phase_period_px, o.phase_steps);
    for (int k = 0; k < phase->patterns(); ++k) phase_patterns.push_back(phase->Pattern(k));
    r.patterns += phase->patterns();
  }
  int views = 0;
  for (int v : exposure.view) views = std::max(views, v + 1);
  for (int view = 0; view < views; ++view) {
    // This view's projector pixels: nominally in its camera region, grown by the margin.
    const std::vector<double> dist = DistanceTo(exposure.view, view, cw, ch);
    Image mask = Image::Zero(int64_t(pw) * ph, 1);
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const Eigen::Vector2d c = NominalCamera({x + 0.5, y + 0.5}, pw, ph, cw, ch, offset);
        const int cx = int(std::floor(c.x())), cy = int(std::floor(c.y()));
        if (cx < 0 || cy < 0 || cx >= cw || cy >= ch) continue;
        if (dist[size_t(cy) * size_t(cw) + size_t(cx)] <= o.margin_px)
          mask(int64_t(y) * pw + x) = 1;
      }
    // The view alone is dimmer than all views together (they light the same surface): expose
    // for its own white, and decide bits against its own direct light.
    rig.Show(mask);
    const Eigen::VectorXd own =
        Luminance(CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn).value);
    std::vector<double> own_lit, all_lit;
    for (size_t i = 0; i < n; ++i)
      if (exposure.view[i] == view) {
        own_lit.push_back(own(Eigen::Index(i)) - b(Eigen::Index(i)));
        all_lit.push_back(w(Eigen::Index(i)) - b(Eigen::Index(i)));
      }
    const double own_p99 = Quantile(own_lit, 0.99), all_p99 = Quantile(all_lit, 0.99);
    // Divides by the view's own white, which the lit region guarantees is above the noise.
    const double gain = own_p99 > 0 ? std::clamp(all_p99 / own_p99, 1.0, 16.0) : 1.0;
    d.min_direct = o.min_direct_fraction * std::max(0.0, own_p99);
    std::vector<Image> images;
    for (int k = 0; k < code.patterns(); ++k) {
      rig.Show(patterns[size_t(k)].cwiseProduct(mask));
      images.push_back(CaptureRaw(rig, exposure.exposure_us * gain, exposure.dark_level_dn).value);
    }
    GrayCode::Decoded dv = code.Decode(images, d);
    std::vector<uint8_t> refined;
    if (phase) {
      std::vector<Image> shifted;
      for (const Image& pattern : phase_patterns) {
        rig.Show(pattern.cwiseProduct(mask));
        shifted.push_back(CaptureRaw(rig, exposure.exposure_us * gain, exposure.dark_level_dn).value);
      }
      // A phase is kept only within half a pixel of its Gray-code cell: beyond, one of the two
      // is wrong (global light near a view's edge shifts the phase), and the code is kept.
      std::vector<uint8_t> direct = dv.valid;
      for (size_t i = 0; i < n; ++i)
        if (direct[i] && !(dv.global(Eigen::Index(i)) <= o.max_phase_global * dv.direct(Eigen::Index(i))))
          direct[i] = 0;
      phase->Refine(shifted, o.min_phase_amplitude_fraction * std::max(0.0, own_p99),
                    0.5 * code.stripe_px() + 0.5, direct, &dv.projector_x, &dv.projector_y,
                    &refined);
    }
    for (size_t i = 0; i < n; ++i) {
      // The view's own white also just outside its region, where the outline's pixels lie.
      if (exposure.view[i] < 0 && dist[i] <= 2)
        r.own_white(Eigen::Index(i)) = images[0].row(Eigen::Index(i)).mean() +
                                       images[1].row(Eigen::Index(i)).mean() - b(Eigen::Index(i));
      if (exposure.view[i] != view) continue;
      const Eigen::Index e = Eigen::Index(i);
      r.decoded.valid[i] = dv.valid[i];
      r.decoded.projector_x[i] = dv.projector_x[i];
      r.decoded.projector_y[i] = dv.projector_y[i];
      r.decoded.direct(e) = dv.direct(e);
      r.decoded.global(e) = dv.global(e);
      r.own_white(e) = images[0].row(e).mean() + images[1].row(e).mean() - b(e);
      if (dv.valid[i]) ++r.decoded.decoded;
      if (!refined.empty() && refined[i]) ++r.phase_refined;
      if (!(dv.direct(e) > d.min_direct)) ++r.decoded.dark;
      if (o.keep_images)
        for (size_t k = 0; k < images.size(); ++k) r.images[k].row(e) = images[k].row(e);
    }
  }

  int64_t lit_decoded = 0;
  std::vector<double> ratio;
  for (size_t i = 0; i < r.decoded.valid.size(); ++i) {
    if (!r.decoded.valid[i]) continue;
    if (exposure.lit[i]) ++lit_decoded;
    ratio.push_back(r.decoded.global(Eigen::Index(i)) /
                    std::max(1e-300, r.decoded.direct(Eigen::Index(i))));
  }
  r.decoded_share =
      exposure.lit_pixels > 0 ? double(lit_decoded) / double(exposure.lit_pixels) : 0.0;
  r.global_to_direct = Quantile(ratio, 0.5);

  if (const RigTruth* truth = rig.truth()) {
    std::vector<Homography> inverse;
    for (int v = 0; v < truth->views(); ++v) inverse.push_back(truth->camera_map(v).Inverse());
    int64_t good = 0, checked = 0;
    double sq = 0;
    const double s = code.stripe_px();
    for (int y = 0; y < ch; ++y)
      for (int x = 0; x < cw; ++x) {
        const size_t i = size_t(int64_t(y) * cw + x);
        if (!r.decoded.valid[i]) continue;
        for (int v = 0; v < truth->views(); ++v) {
          const Block t = truth->tile(v);
          const Eigen::Vector2d u = inverse[size_t(v)].Apply({x + 0.5, y + 0.5});
          if (u.x() < 0 || u.y() < 0 || u.x() >= t.w || u.y() >= t.h) continue;
          const Eigen::Vector2d p = truth->projector_map(v).Apply(u);
          ++checked;
          sq += (p - Eigen::Vector2d(r.decoded.projector_x[i], r.decoded.projector_y[i])).squaredNorm();
          if (std::abs(std::floor(p.x() / s) - std::floor(double(r.decoded.projector_x[i]) / s)) <=
                  1 &&
              std::abs(std::floor(p.y() / s) - std::floor(double(r.decoded.projector_y[i]) / s)) <=
                  1)
            ++good;
          break;
        }
      }
    r.true_within_cell = checked > 0 ? double(good) / double(checked) : 0.0;
    r.true_rms_px = checked > 0 ? std::sqrt(sq / double(checked)) : 0.0;
  }

  r.report.passed = r.decoded_share >= o.min_decoded_share;
  r.report.summary =
      Format(
          "%d patterns (%d + %d bits, stripes of %d px%s), %lld pixels decoded = %.1f%% of the "
          "lit ones%s; global / direct light %.2f (median)",
          r.patterns, code.bits_x(), code.bits_y(), r.stripe_px,
          phase ? Format("; %d phase shifts per axis, period %g px", o.phase_steps,
                         o.phase_period_px).c_str()
                : "",
          static_cast<long long>(r.decoded.decoded), 100 * r.decoded_share,
          phase ? Format(", %.1f%% of them refined by phase",
                         100.0 * double(r.phase_refined) / double(std::max<int64_t>(1, r.decoded.decoded))).c_str()
                : "",
          r.global_to_direct) +
      (r.true_rms_px >= 0 ? Format("; against the truth: %.3f px RMS", r.true_rms_px) : std::string()) +
      (r.report.passed ? ""
                       : Format(": fewer than %.0f%% decoded (too dark, or too much global light?)",
                                100 * o.min_decoded_share));
  // Preview: projector x in red, y in green, over the decoded pixels.
  r.report.preview = Image::Zero(int64_t(cw) * ch, 3);
  for (size_t i = 0; i < r.decoded.valid.size(); ++i)
    if (r.decoded.valid[i]) {
      r.report.preview(Eigen::Index(i), 0) = double(r.decoded.projector_x[i]) / id.projector_width;
      r.report.preview(Eigen::Index(i), 1) = double(r.decoded.projector_y[i]) / id.projector_height;
      r.report.preview(Eigen::Index(i), 2) = 0.35;
    }
  r.report.preview_width = cw;
  r.report.preview_height = ch;
  r.report.preview_is_radiance = false;
  return r;
}

}  // namespace sp::core

#include <algorithm>
#include <cmath>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/base/format.h"

namespace sp::core {

using calib_detail::DistanceTo;
using calib_detail::Luminance;
using calib_detail::NominalCamera;
using calib_detail::Quantile;

AlignmentResult RunAlignmentStep(RawRig& rig, const ExposureResult& exposure,
                                 const AlignmentOptions& o) {
  const RigIdentity id = rig.identity();
  const int pw = id.projector_width, ph = id.projector_height;
  const int cw = id.camera_width, ch = id.camera_height;
  const int spacing = o.spacing_px > 0 ? o.spacing_px : std::max(12, pw / 12);
  const int dot = std::clamp(o.dot_px, 1, std::max(1, spacing - 2));
  const double sx = double(cw) / pw, sy = double(ch) / ph;
  const double half = 0.5 * spacing * std::min(sx, sy);
  const double dot_area = dot * dot * sx * sy;
  const double reach =
      0.5 * dot * std::max(sx, sy) + 1.5;  // lit pixels around a dot wholly inside its view
  AlignmentResult r;
  int views = 0;
  for (int v : exposure.view) views = std::max(views, v + 1);

  std::vector<Eigen::Vector2d> centres;
  for (int y0 = (spacing - dot) / 2; y0 + dot <= ph; y0 += spacing)
    for (int x0 = (spacing - dot) / 2; x0 + dot <= pw; x0 += spacing)
      centres.emplace_back(x0 + dot / 2.0, y0 + dot / 2.0);

  const Eigen::VectorXd b = Luminance(exposure.black);
  std::vector<double> dx, dy;
  Image preview = Image::Zero(int64_t(cw) * ch, exposure.white.cols());
  for (int view = 0; view < views; ++view) {
    std::vector<int> label_in(exposure.view.size());
    for (size_t i = 0; i < label_in.size(); ++i) label_in[i] = exposure.view[i] == view ? -1 : 0;
    const std::vector<double> inside =
        DistanceTo(label_in, 0, cw, ch);  // distance to the region's outside
    auto inside_at = [&](const Eigen::Vector2d& c) {
      const int x = int(std::floor(c.x())), y = int(std::floor(c.y()));
      return x < 0 || y < 0 || x >= cw || y >= ch ? 0.0
                                                  : inside[size_t(y) * size_t(cw) + size_t(x)];
    };
    auto show_dots = [&](const std::vector<Eigen::Vector2d>& dots) {
      Image drive = Image::Zero(int64_t(pw) * ph, 1);
      for (const Eigen::Vector2d& q : dots)
        for (int y = int(q.y() - dot / 2.0); y < int(q.y() - dot / 2.0) + dot; ++y)
          for (int x = int(q.x() - dot / 2.0); x < int(q.x() - dot / 2.0) + dot; ++x)
            drive(int64_t(y) * pw + x) = 1;
      rig.Show(drive);
    };

    // A coarse offset first, from one dot at the view's nominal centre (the projector pixel whose
    // nominal camera position lies deepest inside the region), looked for over the whole region:
    // the grid's dots are periodic, so on their own they measure a displacement only up to half
    // their spacing, and a larger one would be read as a small one (matched to the neighbouring
    // dot). Without a dot seen (a region too small for one, or the dot off its view) the offset
    // stays at 0.
    Eigen::Vector2d coarse(0, 0);
    Eigen::Vector2d best(0, 0);
    {
      double deepest = -1;
      const double h = dot / 2.0;
      for (int y = 0; y + dot <= ph; ++y)
        for (int x = 0; x + dot <= pw; ++x) {
          const Eigen::Vector2d q(x + h, y + h);
          const double d = inside_at(NominalCamera(q, pw, ph, cw, ch, {0, 0}));
          if (d > deepest) deepest = d, best = q;
        }
      if (deepest >= reach) {
        show_dots({best});
        const Eigen::VectorXd lum =
            Luminance(CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn).value);
        // The dot is seen when its peak stands 10 noise deviations (robust: from the median
        // absolute deviation over the region, which the dot hardly touches) above the rest; its
        // centroid is taken over the pixels above a fifth of its peak.
        std::vector<double> values;
        for (size_t i = 0; i < exposure.view.size(); ++i)
          if (exposure.view[i] == view) values.push_back(lum(Eigen::Index(i)) - b(Eigen::Index(i)));
        const double median = Quantile(values, 0.5);
        std::vector<double> deviation;
        for (double v : values) deviation.push_back(std::abs(v - median));
        const double sigma = 1.4826 * Quantile(deviation, 0.5);
        double peak = 0;
        for (double v : values) peak = std::max(peak, v - median);
        if (peak > 10 * sigma && peak > 0) {
          double sw = 0, swx = 0, swy = 0;
          for (size_t i = 0; i < exposure.view.size(); ++i) {
            if (exposure.view[i] != view) continue;
            const double v = lum(Eigen::Index(i)) - b(Eigen::Index(i)) - median;
            if (v < 0.2 * peak) continue;
            sw += v;
            swx += v * (double(i % size_t(cw)) + 0.5);
            swy += v * (double(i / size_t(cw)) + 0.5);
          }
          if (sw > 0)
            coarse =
                Eigen::Vector2d(swx / sw, swy / sw) - NominalCamera(best, pw, ph, cw, ch, {0, 0});
        }
      }
    }

    // This view's dots: where the coarse offset puts them, well inside its camera region (by the
    // dot's reach and the tolerance).
    std::vector<Eigen::Vector2d> mine;
    for (const Eigen::Vector2d& q : centres)
      if (inside_at(NominalCamera(q, pw, ph, cw, ch, coarse)) >= reach + o.tolerance_px)
        mine.push_back(q);
    // A view too small for the grid to meet its interior is measured at its centre.
    if (mine.empty() &&
        inside_at(NominalCamera(best, pw, ph, cw, ch, coarse)) >= reach + o.tolerance_px)
      mine.push_back(best);
    if (mine.empty()) continue;
    r.dots += int(mine.size());
    // This view's own white: its projector pixels lit (where the coarse offset puts them within
    // the tolerance of its region), without the light the other views' pixels send to the same
    // surface.
    const std::vector<double> grow = DistanceTo(exposure.view, view, cw, ch);
    Image own = Image::Zero(int64_t(pw) * ph, 1);
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const Eigen::Vector2d c = NominalCamera({x + 0.5, y + 0.5}, pw, ph, cw, ch, coarse);
        const int gx = int(std::floor(c.x())), gy = int(std::floor(c.y()));
        if (gx >= 0 && gy >= 0 && gx < cw && gy < ch &&
            grow[size_t(gy) * size_t(cw) + size_t(gx)] <= o.tolerance_px + 1)
          own(int64_t(y) * pw + x) = 1;
      }
    rig.Show(own);
    const Eigen::VectorXd w =
        Luminance(CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn).value);
    show_dots(mine);
    const RawImage image = CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn);
    const Eigen::VectorXd lum = Luminance(image.value);
    for (size_t i = 0; i < exposure.view.size(); ++i)
      if (exposure.view[i] == view) preview.row(Eigen::Index(i)) = image.value.row(Eigen::Index(i));
    for (const Eigen::Vector2d& q : mine) {
      const Eigen::Vector2d e = NominalCamera(q, pw, ph, cw, ch, {0, 0});
      // The dot's centroid in a window around where the coarse offset puts it, then around the
      // centroid found until it moves less than 0.01 px, so that a displaced dot's blurred tails
      // are not cut by the window.
      Eigen::Vector2d c = e + coarse;
      double sw = 0;
      for (int pass = 0; pass < 20; ++pass) {
        const int x0 = std::max(0, int(std::floor(c.x() - half))),
                  x1 = std::min(cw - 1, int(std::ceil(c.x() + half)));
        const int y0 = std::max(0, int(std::floor(c.y() - half))),
                  y1 = std::min(ch - 1, int(std::ceil(c.y() + half)));
        double swx = 0, swy = 0;
        sw = 0;
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const size_t i = size_t(y) * size_t(cw) + size_t(x);
            if (exposure.view[i] != view) continue;
            // The share of the pixel the dot lights, whatever the scene's reflectance there.
            const double s = std::clamp((lum(Eigen::Index(i)) - b(Eigen::Index(i))) /
                                            (w(Eigen::Index(i)) - b(Eigen::Index(i))),
                                        -0.5, 1.5);
            if (s < 0.05) continue;  // the noise; the dot's blurred tails count above it
            sw += s;
            swx += s * (x + 0.5);
            swy += s * (y + 0.5);
          }
        if (sw < 0.5 * dot_area) break;
        const Eigen::Vector2d next(swx / sw, swy / sw);
        const bool settled = (next - c).norm() < 0.01;
        c = next;
        if (settled) break;
      }
      if (sw < 0.5 * dot_area) continue;
      const int cx = int(c.x()), cy = int(c.y());
      if (inside[size_t(cy) * size_t(cw) + size_t(cx)] < reach) continue;  // cut by the view's edge
      r.expected.push_back(e);
      r.measured.push_back(c);
      dx.push_back(c.x() - e.x());
      dy.push_back(c.y() - e.y());
    }
  }
  r.found = int(r.measured.size());
  if (r.found > 0) {
    r.offset_px = {Quantile(dx, 0.5), Quantile(dy, 0.5)};
    r.misalignment_px = r.offset_px.norm();
    double s = 0;
    for (size_t k = 0; k < dx.size(); ++k)
      s += (Eigen::Vector2d(dx[k], dy[k]) - r.offset_px).squaredNorm();
    r.spread_px = std::sqrt(s / double(dx.size()));
  }
  if (const RigTruth* truth = rig.truth()) {
    r.true_offset_px = truth->misalignment_px();
    r.has_truth = true;
  }
  std::string why;
  if (r.dots < 4)
    why = Format(
        "only %d dot%s fit%s in the views, 4 are needed: the views are too small on the camera "
        "(a dot needs %.1f px inside a view's outline)",
        r.dots, r.dots == 1 ? "" : "s", r.dots == 1 ? "s" : "", reach + o.tolerance_px);
  else if (r.found < std::max(4, r.dots / 2))
    why = Format(
        "only %d of %d dots were found in their views (misaligned by more than half a view, or "
        "too dark?)",
        r.found, r.dots);
  else if (r.misalignment_px > o.tolerance_px)
    why = Format(
        "misaligned by more than %.1f px: adjust the camera (or the beam splitter) and redo this "
        "step",
        o.tolerance_px);
  r.report.passed = why.empty();
  r.report.summary =
      Format(
          "%d of %d dots found; camera offset (%.2f, %.2f) px = %.2f px from coaxial, "
          "spread %.2f px RMS",
          r.found, r.dots, r.offset_px.x(), r.offset_px.y(), r.misalignment_px, r.spread_px) +
      (why.empty() ? "" : ": " + why);
  r.report.preview = preview;
  r.report.preview_width = cw;
  r.report.preview_height = ch;
  return r;
}

}  // namespace sp::core

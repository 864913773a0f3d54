#include <algorithm>
#include <cmath>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/eval/format.h"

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
  const int spacing = o.spacing_px > 0 ? o.spacing_px : std::max(8, pw / 12);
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
    // This view's dots: nominally well inside its camera region (by the tolerance and the dot).
    std::vector<int> label_in(exposure.view.size());
    for (size_t i = 0; i < label_in.size(); ++i) label_in[i] = exposure.view[i] == view ? -1 : 0;
    const std::vector<double> inside =
        DistanceTo(label_in, 0, cw, ch);  // distance to the region's outside
    Image drive = Image::Zero(int64_t(pw) * ph, 1);
    std::vector<Eigen::Vector2d> mine;
    for (const Eigen::Vector2d& q : centres) {
      const Eigen::Vector2d e = NominalCamera(q, pw, ph, cw, ch, {0, 0});
      const int ex = int(e.x()), ey = int(e.y());
      if (ex < 0 || ey < 0 || ex >= cw || ey >= ch) continue;
      if (inside[size_t(ey) * size_t(cw) + size_t(ex)] < reach + o.tolerance_px) continue;
      mine.push_back(q);
      for (int y = int(q.y() - dot / 2.0); y < int(q.y() - dot / 2.0) + dot; ++y)
        for (int x = int(q.x() - dot / 2.0); x < int(q.x() - dot / 2.0) + dot; ++x)
          drive(int64_t(y) * pw + x) = 1;
    }
    if (mine.empty()) continue;
    r.dots += int(mine.size());
    // This view's own white: its projector pixels lit (nominally within the tolerance of its
    // region), without the light the other views' pixels send to the same surface.
    const std::vector<double> grow = DistanceTo(exposure.view, view, cw, ch);
    Image own = Image::Zero(int64_t(pw) * ph, 1);
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const Eigen::Vector2d c = NominalCamera({x + 0.5, y + 0.5}, pw, ph, cw, ch, {0, 0});
        const int gx = int(std::floor(c.x())), gy = int(std::floor(c.y()));
        if (gx >= 0 && gy >= 0 && gx < cw && gy < ch &&
            grow[size_t(gy) * size_t(cw) + size_t(gx)] <= o.tolerance_px + 1)
          own(int64_t(y) * pw + x) = 1;
      }
    rig.Show(own);
    const Eigen::VectorXd w =
        Luminance(CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn).value);
    rig.Show(drive);
    const RawImage image = CaptureRaw(rig, exposure.exposure_us, exposure.dark_level_dn);
    const Eigen::VectorXd lum = Luminance(image.value);
    for (size_t i = 0; i < exposure.view.size(); ++i)
      if (exposure.view[i] == view) preview.row(Eigen::Index(i)) = image.value.row(Eigen::Index(i));
    for (const Eigen::Vector2d& q : mine) {
      const Eigen::Vector2d e = NominalCamera(q, pw, ph, cw, ch, {0, 0});
      // The dot's centroid in a window around the expected position, then around the centroid
      // found until it moves less than 0.01 px, so that a displaced dot's blurred tails are not
      // cut by the window.
      Eigen::Vector2d c = e;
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
  if (r.found < std::max(4, r.dots / 2))
    why = Format(
        "only %d of %d dots were found in their views (misaligned beyond %.1f px, or too dark?)",
        r.found, r.dots, half);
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

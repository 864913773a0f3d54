#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/calib/calibration_steps.h"
#include "core/calib/step_util.h"
#include "core/base/format.h"

namespace sp::core {

using calib_detail::DistanceTo;

namespace {

// Least-squares line b = slope * a + offset through the samples (a, b), refitted once without
// the samples more than 1 px off.
bool FitLine(const std::vector<Eigen::Vector2d>& s, double* slope, double* offset) {
  std::vector<Eigen::Vector2d> pts = s;
  for (int pass = 0; pass < 2; ++pass) {
    if (pts.size() < 2) return false;
    double sa = 0, sb = 0, saa = 0, sab = 0;
    for (const Eigen::Vector2d& p : pts) {
      sa += p.x();
      sb += p.y();
      saa += p.x() * p.x();
      sab += p.x() * p.y();
    }
    const double n = double(pts.size());
    const double den = n * saa - sa * sa;
    if (!(std::abs(den) > 1e-12)) return false;
    *slope = (n * sab - sa * sb) / den;
    *offset = (sb - *slope * sa) / n;
    std::vector<Eigen::Vector2d> kept;
    for (const Eigen::Vector2d& p : pts)
      if (std::abs(*slope * p.x() + *offset - p.y()) <= 1.0) kept.push_back(p);
    if (kept.size() == pts.size()) break;
    pts = kept;
  }
  return true;
}

// Intersection of x = a1 y + b1 (a near-vertical edge) and y = a2 x + b2 (a near-horizontal one).
Eigen::Vector2d Cross(double a1, double b1, double a2, double b2) {
  const double x = (a1 * b2 + b1) / (1 - a1 * a2);
  return {x, a2 * x + b2};
}

Eigen::Vector3d ViewColour(int v) {
  static const double c[9][3] = {{0.9, 0.3, 0.3},  {0.3, 0.8, 0.3}, {0.35, 0.5, 0.95},
                                 {0.9, 0.8, 0.2},  {0.8, 0.4, 0.9}, {0.2, 0.85, 0.85},
                                 {0.95, 0.6, 0.3}, {0.6, 0.9, 0.5}, {0.6, 0.6, 0.95}};
  const double* p = c[v % 9];
  return {p[0], p[1], p[2]};
}

}  // namespace

SegmentationResult RunSegmentationStep(const ExposureResult& exposure,
                                       const CorrespondenceResult& corr, int cw, int ch, int views,
                                       const SegmentationOptions& o) {
  SegmentationResult r;
  r.camera_width = cw;
  r.camera_height = ch;
  const size_t n = size_t(cw) * size_t(ch);
  if (exposure.view.size() != n || corr.decoded.valid.size() != n ||
      size_t(corr.own_white.size()) != n)
    throw std::invalid_argument(
        "segmentation: the exposure and correspondence results are not of a " + std::to_string(cw) +
        " x " + std::to_string(ch) + " camera");
  r.label = exposure.view;
  r.report.preview = Image::Zero(int64_t(n), 3);
  r.report.preview_width = cw;
  r.report.preview_height = ch;
  r.report.preview_is_radiance = false;
  if (exposure.views_found != views) {
    r.report.passed = false;
    r.report.summary = Format(
        "the exposure step found %d views, expected %d: redo it with the target filling "
        "every mirror",
        exposure.views_found, views);
    return r;
  }
  const Eigen::VectorXd& own = corr.own_white;
  auto label = [&](int x, int y) {
    return x < 0 || y < 0 || x >= cw || y >= ch ? -1 : r.label[size_t(y) * size_t(cw) + size_t(x)];
  };
  auto white = [&](int x, int y) {
    return x < 0 || y < 0 || x >= cw || y >= ch ? 0.0 : own(int64_t(y) * cw + x);
  };

  std::string why;
  // Per view, the pixels its camera-to-projector map was fitted to, and their projector positions.
  std::vector<std::vector<Eigen::Vector2d>> fit_from, fit_to;
  fit_from.resize(size_t(views));
  fit_to.resize(size_t(views));
  for (int v = 0; v < views; ++v) {
    ViewRegion view;
    int xmin = cw, xmax = -1, ymin = ch, ymax = -1;
    std::vector<int> outside(n);
    for (size_t i = 0; i < n; ++i) outside[i] = r.label[i] == v ? 0 : 1;
    const std::vector<double> to_outline = DistanceTo(outside, 1, cw, ch);
    std::vector<Eigen::Vector2d> from, to, inner_from, inner_to;
    for (size_t i = 0; i < n; ++i) {
      if (r.label[i] != v) continue;
      ++view.pixels;
      const int x = int(i % size_t(cw)), y = int(i / size_t(cw));
      xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y),
      ymax = std::max(ymax, y);
      if (corr.decoded.valid[i]) {
        from.emplace_back(x + 0.5, y + 0.5);
        to.emplace_back(double(corr.decoded.projector_x[i]), double(corr.decoded.projector_y[i]));
        if (to_outline[i] > o.fit_edge_margin_px) {
          inner_from.push_back(from.back());
          inner_to.push_back(to.back());
        }
      }
    }
    if (inner_from.size() >= 50) {
      from.swap(inner_from);
      to.swap(inner_to);
    }
    view.bbox = Block{xmin, ymin, xmax - xmin + 1, ymax - ymin + 1};
    view.points = int64_t(from.size());
    if (from.size() < 20) {
      if (why.empty()) why = Format("view %d has only %d decoded pixels", v + 1, int(from.size()));
      r.views.push_back(view);
      continue;
    }
    view.camera_to_projector = Homography::Fit(from, to, corr.stripe_px);
    double s2 = 0;
    for (size_t k = 0; k < from.size(); ++k)
      s2 += (view.camera_to_projector.Apply(from[k]) - to[k]).squaredNorm();
    view.fit_rms_px = std::sqrt(s2 / double(from.size()));
    fit_from[size_t(v)] = from;
    fit_to[size_t(v)] = to;

    // Sub-pixel edges. A view's outline cuts the camera pixels sharply (the mirror's edge), and
    // only the outermost lit pixel of a row or column is cut; the optics blur makes the view's
    // outermost rays dimmer, so that pixel's share is its white level over the level the next
    // two pixels extrapolate to it. The edge then lies that share away from the pixel's inner side.
    // A view that runs off the camera frame is cut by the frame, whose edge is exact: a pixel
    // on the frame's border has all of its share.
    auto share = [&](int x, int y, int dx, int dy) {
      if (x - dx < 0 || y - dy < 0 || x - dx >= cw || y - dy >= ch)
        return label(x + dx, y + dy) == v ? 1.0 : -1.0;
      const double v0 = white(x, y), v1 = white(x + dx, y + dy), v2 = white(x + 2 * dx, y + 2 * dy);
      if (label(x + dx, y + dy) != v || label(x + 2 * dx, y + 2 * dy) != v || !(v1 > 0))
        return -1.0;
      const double full = std::max(2 * v1 - v2, 0.5 * v1);
      return std::clamp(v0 / full, 0.0, 1.0);
    };
    std::vector<Eigen::Vector2d> left, right, top, bottom;
    const int trim_y = int(o.edge_trim * (ymax - ymin + 1)),
              trim_x = int(o.edge_trim * (xmax - xmin + 1));
    for (int y = ymin + trim_y; y <= ymax - trim_y; ++y) {
      int a = -1, b = -1;
      for (int x = xmin; x <= xmax; ++x)
        if (label(x, y) == v) {
          if (a < 0) a = x;
          b = x;
        }
      if (a < 0) continue;
      const double fa = share(a, y, 1, 0), fb = share(b, y, -1, 0);
      if (fa >= 0) left.emplace_back(y + 0.5, a + 1 - fa);
      if (fb >= 0) right.emplace_back(y + 0.5, b + fb);
    }
    for (int x = xmin + trim_x; x <= xmax - trim_x; ++x) {
      int a = -1, b = -1;
      for (int y = ymin; y <= ymax; ++y)
        if (label(x, y) == v) {
          if (a < 0) a = y;
          b = y;
        }
      if (a < 0) continue;
      const double fa = share(x, a, 0, 1), fb = share(x, b, 0, -1);
      if (fa >= 0) top.emplace_back(x + 0.5, a + 1 - fa);
      if (fb >= 0) bottom.emplace_back(x + 0.5, b + fb);
    }
    double al, bl, ar, br, at, bt, ab, bb;
    if (!FitLine(left, &al, &bl) || !FitLine(right, &ar, &br) || !FitLine(top, &at, &bt) ||
        !FitLine(bottom, &ab, &bb)) {
      if (why.empty()) why = Format("view %d: its outline could not be fitted", v + 1);
      r.views.push_back(view);
      continue;
    }
    view.camera_quad = {Cross(al, bl, at, bt), Cross(ar, br, at, bt), Cross(ar, br, ab, bb),
                        Cross(al, bl, ab, bb)};
    if (view.fit_rms_px > 1.5 * corr.stripe_px && why.empty())
      why = Format("view %d: the camera-to-projector fit is off by %.2f px RMS (not one plane?)",
                   v + 1, view.fit_rms_px);
    r.views.push_back(view);
  }
  // Through a beam splitter the camera and the projector share a centre of projection, so one
  // camera-to-projector map holds for every view, whatever the scene's depth: fitted to all the
  // views' pixels at once, it is far better determined than a view's own fit over its small
  // patch of the frame (whose error, a fraction of a ray, makes the calibrated transport
  // asymmetric at small ray spaces). A view keeps its own fit when the shared map departs from
  // it by more than the tolerance (parallax: the rig is not coaxial).
  int shared = 0;
  if (views > 1 && o.shared_map_tolerance_px > 0 && int(r.views.size()) == views) {
    std::vector<Eigen::Vector2d> all_from, all_to;
    for (int v = 0; v < views; ++v) {
      all_from.insert(all_from.end(), fit_from[size_t(v)].begin(), fit_from[size_t(v)].end());
      all_to.insert(all_to.end(), fit_to[size_t(v)].begin(), fit_to[size_t(v)].end());
    }
    bool fitted = all_from.size() >= 20;
    Homography common;
    if (fitted) {
      try {
        common = Homography::Fit(all_from, all_to, corr.stripe_px);
      } catch (const std::invalid_argument&) {
        fitted = false;  // degenerate: every view keeps its own fit
      }
    }
    for (int v = 0; v < views && fitted; ++v) {
      ViewRegion& view = r.views[size_t(v)];
      const std::vector<Eigen::Vector2d>& from = fit_from[size_t(v)];
      if (from.size() < 20 ||
          RmsDistance(common, view.camera_to_projector, from) > o.shared_map_tolerance_px)
        continue;
      double s2 = 0;
      for (size_t k = 0; k < from.size(); ++k)
        s2 += (common.Apply(from[k]) - fit_to[size_t(v)][k]).squaredNorm();
      view.camera_to_projector = common;
      view.fit_rms_px = std::sqrt(s2 / double(from.size()));
      view.shared_map = true;
      ++shared;
    }
  }
  r.shared_views = shared;
  double worst = 0;
  for (const ViewRegion& v : r.views) worst = std::max(worst, v.fit_rms_px);
  for (size_t i = 0; i < n; ++i)
    if (r.label[i] >= 0) r.report.preview.row(Eigen::Index(i)) = ViewColour(r.label[i]).transpose();
  r.report.passed = why.empty();
  r.report.summary =
      Format("%d view%s outlined; camera-to-projector fits within %.2f px RMS (worst view)",
             int(r.views.size()), r.views.size() == 1 ? "" : "s", worst) +
      (shared > 0 ? Format(", %d of %d views on one map (coaxial)", shared, views) : "") +
      (why.empty() ? "" : ": " + why);
  return r;
}

void AdjustViewOutline(SegmentationResult& s, int view,
                       const std::array<Eigen::Vector2d, 4>& quad) {
  if (view < 0 || view >= int(s.views.size()))
    throw std::invalid_argument("view " + std::to_string(view + 1) +
                                " does not exist; the segmentation has " +
                                std::to_string(s.views.size()));
  const std::array<Eigen::Vector2d, 4> unit = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0),
                                               Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 1)};
  (void)Homography::FromQuad(unit, quad);  // throws for a degenerate outline
  s.views[size_t(view)].camera_quad = quad;
  s.views[size_t(view)].adjusted = true;
}

}  // namespace sp::core

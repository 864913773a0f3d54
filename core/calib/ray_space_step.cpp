#include <algorithm>
#include <cmath>

#include "core/calib/calibration_steps.h"
#include "core/base/format.h"

namespace sp::core {

Block ViewTile(int width, int height, int views_x, int views_y, int tx, int ty) {
  const int x0 = tx * width / views_x, x1 = (tx + 1) * width / views_x;
  const int y0 = ty * height / views_y, y1 = (ty + 1) * height / views_y;
  return Block{x0, y0, x1 - x0, y1 - y0};
}

RaySpaceResult RunRaySpaceStep(const SegmentationResult& seg, const RigIdentity& rig,
                               const RaySpaceOptions& o, const RigTruth* truth) {
  RaySpaceResult r;
  const int expected = o.views_x * o.views_y;
  if (o.ray_width < o.views_x || o.ray_height < o.views_y) {
    r.report.summary = Format("a ray space of %d x %d rays cannot hold %d x %d views", o.ray_width,
                              o.ray_height, o.views_x, o.views_y);
    return r;
  }
  if (int(seg.views.size()) != expected || !seg.report.passed) {
    r.report.summary = "the segmentation did not find every view: redo it first";
    return r;
  }
  std::string why;
  for (int ty = 0; ty < o.views_y; ++ty)
    for (int tx = 0; tx < o.views_x; ++tx) {
      const ViewRegion& region = seg.views[size_t(ty * o.views_x + tx)];
      ViewCalibration v;
      v.tile = ViewTile(o.ray_width, o.ray_height, o.views_x, o.views_y, tx, ty);
      const std::array<Eigen::Vector2d, 4> rect = {
          Eigen::Vector2d(0, 0), Eigen::Vector2d(v.tile.w, 0), Eigen::Vector2d(v.tile.w, v.tile.h),
          Eigen::Vector2d(0, v.tile.h)};
      v.camera = Homography::FromQuad(rect, region.camera_quad);
      v.projector = region.camera_to_projector.After(v.camera);
      v.camera_quad = region.camera_quad;
      v.fit_rms_px = region.fit_rms_px;
      for (const Eigen::Vector2d& c : rect) {
        const Eigen::Vector2d p = v.projector.Apply(c), q = v.camera.Apply(c);
        if (p.x() < -1 || p.y() < -1 || p.x() > rig.projector_width + 1 ||
            p.y() > rig.projector_height + 1 || q.x() < -1 || q.y() < -1 ||
            q.x() > rig.camera_width + 1 || q.y() > rig.camera_height + 1)
          if (why.empty())
            why = Format("view %d reaches outside the projector or the camera",
                         ty * o.views_x + tx + 1);
      }
      r.views.push_back(v);
    }

  // Which rays own projector pixels (the pixel's centre falls in the ray's cell).
  std::vector<Homography> inverse;
  for (const ViewCalibration& v : r.views) inverse.push_back(v.projector.Inverse());
  std::vector<int> owned(size_t(int64_t(o.ray_width) * o.ray_height), 0);
  int64_t assigned = 0;
  for (int y = 0; y < rig.projector_height; ++y)
    for (int x = 0; x < rig.projector_width; ++x) {
      int claims = 0;
      for (size_t k = 0; k < r.views.size(); ++k) {
        const Block& t = r.views[k].tile;
        const Eigen::Vector2d u = inverse[k].Apply({x + 0.5, y + 0.5});
        if (u.x() < 0 || u.y() < 0 || u.x() >= t.w || u.y() >= t.h) continue;
        if (claims++ == 0) {
          ++owned[size_t(int64_t(t.y + int(u.y())) * o.ray_width + t.x + int(u.x()))];
          ++assigned;
        }
      }
      if (claims > 1) ++r.contested_pixels;
    }
  int64_t rays = 0, covered = 0;
  for (const ViewCalibration& v : r.views)
    for (int j = 0; j < v.tile.h; ++j)
      for (int i = 0; i < v.tile.w; ++i) {
        ++rays;
        if (owned[size_t(int64_t(v.tile.y + j) * o.ray_width + v.tile.x + i)] > 0) ++covered;
      }
  r.coverage = rays > 0 ? double(covered) / double(rays) : 0.0;
  r.projector_px_per_ray = rays > 0 ? double(assigned) / double(rays) : 0.0;

  if (truth && truth->ray_width() == o.ray_width && truth->ray_height() == o.ray_height &&
      truth->views() == expected) {
    double sp = 0, sc = 0, worst = 0;
    int64_t count = 0;
    for (int k = 0; k < expected; ++k) {
      const ViewCalibration& v = r.views[size_t(k)];
      const Block t = truth->tile(k);
      if (!(t == v.tile)) continue;
      const std::vector<Eigen::Vector2d> pts = PixelCentres(0, 0, t.w, t.h);
      const double ep = RmsDistance(v.projector, truth->projector_map(k), pts);
      const double ec = RmsDistance(v.camera, truth->camera_map(k), pts);
      sp += ep * ep * double(pts.size());
      sc += ec * ec * double(pts.size());
      count += int64_t(pts.size());
      worst = std::max({worst, ep, ec});
    }
    if (count > 0) {
      r.projector_error_px = std::sqrt(sp / double(count));
      r.camera_error_px = std::sqrt(sc / double(count));
      r.worst_view_error_px = worst;
    }
  }
  if (why.empty() && r.contested_pixels > 0)
    why = Format("%lld projector pixels fall in two views: the outlines overlap",
                 static_cast<long long>(r.contested_pixels));
  if (why.empty() && r.coverage < o.min_coverage)
    why = Format("only %.1f%% of the rays own a projector pixel: choose fewer rays",
                 100 * r.coverage);
  r.report.passed = why.empty();
  r.report.summary =
      Format("%d x %d rays in %d view%s; %.2f projector pixels per ray, %.1f%% of the rays own one",
             o.ray_width, o.ray_height, expected, expected == 1 ? "" : "s", r.projector_px_per_ray,
             100 * r.coverage) +
      (r.projector_error_px >= 0
           ? Format("; against the truth: projector %.3f px, camera %.3f px RMS",
                    r.projector_error_px, r.camera_error_px)
           : std::string()) +
      (why.empty() ? "" : ": " + why);

  // Preview: the ray grid drawn on the camera image, a checkerboard of rays per view.
  r.report.preview = Image::Zero(int64_t(seg.camera_width) * seg.camera_height, 3);
  r.report.preview_width = seg.camera_width;
  r.report.preview_height = seg.camera_height;
  r.report.preview_is_radiance = false;
  std::vector<Homography> cam_inverse;
  for (const ViewCalibration& v : r.views) cam_inverse.push_back(v.camera.Inverse());
  for (int y = 0; y < seg.camera_height; ++y)
    for (int x = 0; x < seg.camera_width; ++x)
      for (size_t k = 0; k < r.views.size(); ++k) {
        const Block& t = r.views[k].tile;
        const Eigen::Vector2d u = cam_inverse[k].Apply({x + 0.5, y + 0.5});
        if (u.x() < 0 || u.y() < 0 || u.x() >= t.w || u.y() >= t.h) continue;
        const bool odd = ((int(u.x()) + int(u.y())) & 1) != 0;
        const double g = odd ? 0.85 : 0.45;
        r.report.preview.row(int64_t(y) * seg.camera_width + x) << g * (k % 3 == 0 ? 1 : 0.6),
            g * (k % 3 == 1 ? 1 : 0.6), g * (k % 3 == 2 ? 1 : 0.6);
        break;
      }
  return r;
}

}  // namespace sp::core

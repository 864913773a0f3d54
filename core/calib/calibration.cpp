#include "core/calib/calibration.h"

#include <algorithm>
#include <cmath>

#include "core/base/format.h"

namespace sp::core {

namespace {

std::string Describe(const std::string& name, int w, int h, int channels = 0) {
  std::string s = "'" + name + "' (" + std::to_string(w) + "x" + std::to_string(h);
  if (channels > 0)
    s += ", " + std::to_string(channels) + (channels == 1 ? " channel" : " channels");
  return s + ")";
}

}  // namespace

double ProjectorResponse::Linearise(double linear) const {
  const double l = std::clamp(linear, 0.0, 1.0);
  if (l <= 0) return 0;
  return std::clamp(std::pow(l, 1 / gamma), 0.0, 1.0);
}

void Calibration::CheckFits(const RigIdentity& r, const std::string& source) const {
  const std::string redo =
      "; calibrate this rig again (symphoto-cli calibrate, or the calibration wizard)";
  if (version != kVersion && version != 1)
    throw CalibrationError(source + " is a calibration of format version " +
                           std::to_string(version) + "; this build reads versions 1 to " +
                           std::to_string(kVersion) + redo);
  const std::string rays =
      " (its ray space: " + std::to_string(ray_width) + "x" + std::to_string(ray_height) + " rays)";
  if (r.camera != rig.camera)
    throw CalibrationError(
        source + " was made for the camera " +
        Describe(rig.camera, rig.camera_width, rig.camera_height, rig.camera_channels) +
        ", but this rig's camera is " +
        Describe(r.camera, r.camera_width, r.camera_height, r.camera_channels) +
        ": use the camera it was made for, or calibrate this one (symphoto-cli calibrate, or the "
        "calibration wizard)");
  // The same camera in another mode: say what differs, in its pixels, and how to get back.
  if (r.camera_width != rig.camera_width || r.camera_height != rig.camera_height)
    throw CalibrationError(
        source + " was made for the camera '" + rig.camera + "' at " +
        std::to_string(rig.camera_width) + "x" + std::to_string(rig.camera_height) + " pixels" +
        rays + ", but that camera now gives " + std::to_string(r.camera_width) + "x" +
        std::to_string(r.camera_height) +
        " pixels: set its image back to that size (region of interest, binning), or calibrate "
        "again at this one");
  if (r.camera_channels != rig.camera_channels)
    throw CalibrationError(
        source + " was made for the camera '" + rig.camera + "' with " +
        std::to_string(rig.camera_channels) +
        (rig.camera_channels == 1 ? " channel" : " channels") + ", but that camera now gives " +
        std::to_string(r.camera_channels) + ": set its pixel format back (" +
        (rig.camera_channels == 1 ? "monochrome" : "colour") + "), or calibrate again");
  if (r.projector != rig.projector)
    throw CalibrationError(source + " was made for the projector " +
                           Describe(rig.projector, rig.projector_width, rig.projector_height) +
                           ", but this rig's projector is " +
                           Describe(r.projector, r.projector_width, r.projector_height) +
                           ": use the projector (screen) it was made for, or calibrate this one "
                           "(symphoto-cli calibrate, or the calibration wizard)");
  if (r.projector_width != rig.projector_width || r.projector_height != rig.projector_height)
    throw CalibrationError(source + " was made for the projector '" + rig.projector + "' at " +
                           std::to_string(rig.projector_width) + "x" +
                           std::to_string(rig.projector_height) + " pixels" + rays +
                           ", but that projector is now at " + std::to_string(r.projector_width) +
                           "x" + std::to_string(r.projector_height) +
                           ": set the screen's resolution back, or calibrate again at this one");
  // The camera's noise was measured at one pixel format and gain: at another it is another.
  const std::string differs = noise.measured ? noise.SettingsDiffer(r) : std::string();
  if (!differs.empty())
    throw CalibrationError(source + ": the noise of the camera '" + rig.camera + "' was measured " +
                           differs + ": set it back, or calibrate again");
}

std::string CameraNoiseProfile::SettingsDiffer(const RigIdentity& r) const {
  if (!pixel_format.empty() && !r.pixel_format.empty() && r.pixel_format != pixel_format)
    return "in " + pixel_format + ", and it is now set to " + r.pixel_format + " (--pixel-format " +
           pixel_format + " sets it back)";
  if (camera_gain >= 0 && r.camera_gain >= 0 &&
      std::abs(r.camera_gain - camera_gain) > 1e-6 * std::max(1.0, std::abs(camera_gain)))
    return "at gain " + ShortNumber(camera_gain) + ", and its gain is now " + ShortNumber(r.camera_gain);
  return "";
}

int Calibration::ViewOf(int x, int y) const {
  for (size_t v = 0; v < views.size(); ++v)
    if (views[v].tile.contains(x, y)) return int(v);
  return -1;
}

void Calibration::CheckConsistent(const std::string& source) const {
  if (ray_width < 1 || ray_height < 1)
    throw CalibrationError(source + ": the ray space is " + std::to_string(ray_width) + " x " +
                           std::to_string(ray_height) + "; it must be at least 1 x 1");
  if (views.empty()) throw CalibrationError(source + ": the calibration has no views");
  if (!(black_level >= 0 && black_level < 0.5))
    throw CalibrationError(source + ": projector black level " + Format("%g", black_level) +
                           " is outside [0, 0.5)");
  if (!(response.gamma >= 0.2 && response.gamma <= 5))
    throw CalibrationError(source + ": projector gamma " + Format("%g", response.gamma) +
                           " is outside [0.2, 5]");
  if (!(exposure_us > 0) || !std::isfinite(exposure_us))
    throw CalibrationError(source + ": exposure " + Format("%g", exposure_us) +
                           " us is not positive");
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewCalibration& vc = views[v];
    const Block& t = vc.tile;
    const std::string where = source + ": view " + std::to_string(v + 1);
    if (t.w < 1 || t.h < 1 || t.x < 0 || t.y < 0 || int64_t(t.x) + t.w > ray_width ||
        int64_t(t.y) + t.h > ray_height)
      throw CalibrationError(where + ": tile (" + std::to_string(t.x) + ", " + std::to_string(t.y) +
                             ", " + std::to_string(t.w) + " x " + std::to_string(t.h) +
                             ") leaves the " + std::to_string(ray_width) + " x " +
                             std::to_string(ray_height) + " ray space");
    for (size_t u = 0; u < v; ++u)
      if (views[u].tile.intersects(t))
        throw CalibrationError(where + ": its tile overlaps the tile of view " +
                               std::to_string(u + 1));
    if (!vc.projector.Valid() || !vc.camera.Valid())
      throw CalibrationError(where + ": a homography is singular or not finite");
    const std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(0, 0), Eigen::Vector2d(t.w, 0),
                                                    Eigen::Vector2d(t.w, t.h),
                                                    Eigen::Vector2d(0, t.h)};
    for (const Eigen::Vector2d& c : corners) {
      bool ok1 = false, ok2 = false;
      const Eigen::Vector2d p = vc.projector.Apply(c, &ok1), q = vc.camera.Apply(c, &ok2);
      const double slack = 1.0;  // a corner may touch the frame's edge
      if (!ok1 || p.x() < -slack || p.y() < -slack || p.x() > rig.projector_width + slack ||
          p.y() > rig.projector_height + slack)
        throw CalibrationError(where + ": the tile's corner (" + Format("%g", c.x()) + ", " +
                               Format("%g", c.y()) + ") falls outside the projector at (" +
                               Format("%.1f", p.x()) + ", " + Format("%.1f", p.y()) + ")");
      if (!ok2 || q.x() < -slack || q.y() < -slack || q.x() > rig.camera_width + slack ||
          q.y() > rig.camera_height + slack)
        throw CalibrationError(where + ": the tile's corner (" + Format("%g", c.x()) + ", " +
                               Format("%g", c.y()) + ") falls outside the camera at (" +
                               Format("%.1f", q.x()) + ", " + Format("%.1f", q.y()) + ")");
    }
  }
}

RayMaps BuildRayMaps(const Calibration& c) {
  RayMaps m;
  m.width = c.ray_width;
  m.height = c.ray_height;
  const size_t n = size_t(c.rays());
  m.projector_x.assign(n, -1.f);
  m.projector_y.assign(n, -1.f);
  m.camera_x.assign(n, -1.f);
  m.camera_y.assign(n, -1.f);
  m.view.assign(n, -1);
  for (size_t v = 0; v < c.views.size(); ++v) {
    const ViewCalibration& vc = c.views[v];
    for (int j = 0; j < vc.tile.h; ++j)
      for (int i = 0; i < vc.tile.w; ++i) {
        const size_t r = size_t(int64_t(vc.tile.y + j) * c.ray_width + vc.tile.x + i);
        const Eigen::Vector2d p = vc.projector.Apply({i + 0.5, j + 0.5});
        const Eigen::Vector2d q = vc.camera.Apply({i + 0.5, j + 0.5});
        m.projector_x[r] = float(p.x());
        m.projector_y[r] = float(p.y());
        m.camera_x[r] = float(q.x());
        m.camera_y[r] = float(q.y());
        m.view[r] = int(v);
      }
  }
  return m;
}

}  // namespace sp::core

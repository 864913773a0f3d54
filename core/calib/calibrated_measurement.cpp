#include "core/calib/calibrated_measurement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/engine/relit_error.h"

namespace sp::core {

CalibratedMeasurement::CalibratedMeasurement(RawRig& rig, Calibration calibration,
                                             const std::string& source)
    : profiled_(calibration.noise.measured
                    ? std::make_unique<ModelledRawRig>(rig, calibration.noise.Apply(rig.camera_model()))
                    : nullptr),
      rig_(profiled_ ? *profiled_ : rig),
      calibration_(std::move(calibration)),
      identity_(rig.identity()) {
  calibration_.CheckFits(identity_, source);
  calibration_.CheckConsistent(source);
  const int pw = identity_.projector_width, ph = identity_.projector_height;
  const int cw = identity_.camera_width, ch = identity_.camera_height;
  const int w = calibration_.ray_width;
  ray_of_pixel_.assign(size_t(int64_t(pw) * ph), -1);
  std::vector<Homography> inverse, cam_inverse;
  for (const ViewCalibration& v : calibration_.views) {
    inverse.push_back(v.projector.Inverse());
    cam_inverse.push_back(v.camera.Inverse());
  }
  // A projector pixel belongs to the ray whose cell holds its centre; a pixel on a tile's edge
  // whose centre falls just outside (by less than half a pixel) still lights the outermost ray,
  // so it takes that ray's value.
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x)
      for (size_t k = 0; k < inverse.size(); ++k) {
        const Block& t = calibration_.views[k].tile;
        const Eigen::Vector2d u = inverse[k].Apply({x + 0.5, y + 0.5});
        const Eigen::Vector2d ux = inverse[k].Apply({x + 1.0, y + 0.5}),
                              uy = inverse[k].Apply({x + 0.5, y + 1.0});
        const double mx = 0.5 * (ux - u).norm(),
                     my = 0.5 * (uy - u).norm();  // half a pixel, in rays
        const double m = std::max(mx, my);
        if (u.x() < -m || u.y() < -m || u.x() >= t.w + m || u.y() >= t.h + m) continue;
        const int i = std::clamp(int(std::floor(u.x())), 0, t.w - 1),
                  j = std::clamp(int(std::floor(u.y())), 0, t.h - 1);
        ray_of_pixel_[size_t(int64_t(y) * pw + x)] = int64_t(t.y + j) * w + t.x + i;
        break;
      }
  // The footprint of every projector pixel in ray space: 4 x 4 points of its area mapped into
  // its view's tile, each carrying a sixteenth of the pixel's area (in rays) to the ray cell it
  // falls in (points outside the tile carry nothing). E(r', q) = the area of pixel q over the
  // cell of ray r'.
  const int64_t rays = calibration_.rays();
  struct Share {
    int64_t cell;
    double area;
  };
  std::vector<std::vector<Share>> footprint(ray_of_pixel_.size());
  std::vector<int> view_of_pixel(ray_of_pixel_.size(), -1);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const size_t q = size_t(int64_t(y) * pw + x);
      const int64_t ray = ray_of_pixel_[q];
      if (ray < 0) continue;
      const int rx = int(ray % w), ry = int(ray / w);
      const int k = calibration_.ViewOf(rx, ry);
      if (k < 0) continue;
      view_of_pixel[q] = k;
      const Block& t = calibration_.views[size_t(k)].tile;
      const Eigen::Vector2d u = inverse[size_t(k)].Apply({x + 0.5, y + 0.5});
      const Eigen::Vector2d ex = inverse[size_t(k)].Apply({x + 1.0, y + 0.5}) - u,
                            ey = inverse[size_t(k)].Apply({x + 0.5, y + 1.0}) - u;
      const double area = 4 * std::abs(ex.x() * ey.y() - ex.y() * ey.x()) / 16;
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          const Eigen::Vector2d s =
              inverse[size_t(k)].Apply({x + (a + 0.5) / 4, y + (b + 0.5) / 4});
          if (!(s.x() >= 0 && s.y() >= 0 && s.x() < t.w && s.y() < t.h)) continue;
          const int64_t cell =
              int64_t(t.y + int(std::floor(s.y()))) * w + t.x + int(std::floor(s.x()));
          bool merged = false;
          for (Share& sh : footprint[q])
            if (sh.cell == cell) {
              sh.area += area;
              merged = true;
            }
          if (!merged) footprint[q].push_back({cell, area});
        }
    }
  // Per-pixel gains g (linear, in [0, 1]) that normalise every ray's photometric footprint: the
  // pixels of ray r emit E(., r) = sum over its pixels of g_q times their areas, and with
  // g_q = k / (footprint of r), every ray emits the same total k into ray space, k being the
  // smallest footprint (no gain above 1).
  gain_.assign(ray_of_pixel_.size(), 0.0);
  std::vector<double> col(size_t(rays), 0.0);
  for (size_t q = 0; q < footprint.size(); ++q)
    for (const Share& sh : footprint[q]) col[size_t(ray_of_pixel_[q])] += sh.area;
  level_ = 0;
  for (double c : col)
    if (c > 0) level_ = level_ > 0 ? std::min(level_, c) : c;
  for (size_t q = 0; q < footprint.size(); ++q)
    if (ray_of_pixel_[q] >= 0 && col[size_t(ray_of_pixel_[q])] > 0)
      gain_[q] = level_ / col[size_t(ray_of_pixel_[q])];
  for (int64_t r = 0; r < rays; ++r)
    if (col[size_t(r)] > 0) col[size_t(r)] = level_;

  // Camera pixels wholly inside their view (all four corners in the tile): the outline's pixels
  // are partly dark and are left out of the readout.
  std::vector<int> inside(size_t(int64_t(cw) * ch), -1);
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x)
      for (size_t k = 0; k < cam_inverse.size(); ++k) {
        const Block& t = calibration_.views[k].tile;
        bool all = true;
        for (int c = 0; c < 4 && all; ++c) {
          const Eigen::Vector2d u = cam_inverse[k].Apply({x + double(c & 1), y + double(c >> 1)});
          all = u.x() >= 0 && u.y() >= 0 && u.x() <= t.w && u.y() <= t.h;
        }
        if (all) {
          inside[size_t(int64_t(y) * cw + x)] = int(k);
          break;
        }
      }
  // The readout is the transpose of the emission: ray r reads the camera image over the
  // footprint of its own projector pixels (4 x 4 points of every camera pixel inside a view,
  // mapped through the view's homographies onto the projector and its label map), each point
  // weighted by that pixel's gain; the weights are normalised to sum to 1 / k (the ray's
  // emitted total k over k^2), so that the measured transport is (E / k)^T T (E / k): symmetric,
  // with every column of E / k summing to 1.
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> raw(size_t(rays), 0.0);
  std::vector<Eigen::Triplet<double>> pending;
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) {
      const int k = inside[size_t(int64_t(y) * cw + x)];
      if (k < 0) continue;
      const Block& t = calibration_.views[size_t(k)].tile;
      const Homography& hp = calibration_.views[size_t(k)].projector;
      const Eigen::Index px = Eigen::Index(int64_t(y) * cw + x);
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          const Eigen::Vector2d u = cam_inverse[size_t(k)].Apply({x + (a + 0.5) / 4, y + (b + 0.5) / 4});
          if (!(u.x() >= 0 && u.y() >= 0 && u.x() < t.w && u.y() < t.h)) continue;
          const Eigen::Vector2d p = hp.Apply(u);
          const int qx = int(std::floor(p.x())), qy = int(std::floor(p.y()));
          if (qx < 0 || qy < 0 || qx >= pw || qy >= ph) continue;
          const size_t q = size_t(int64_t(qy) * pw + qx);
          if (ray_of_pixel_[q] < 0 || view_of_pixel[q] != k || gain_[q] <= 0) continue;
          pending.emplace_back(Eigen::Index(ray_of_pixel_[q]), px, gain_[q]);
          raw[size_t(ray_of_pixel_[q])] += gain_[q];
        }
    }
  std::vector<uint8_t> covered(size_t(rays), 0);
  for (const auto& e : pending) {
    const size_t r = size_t(e.row());
    if (raw[r] <= 0 || level_ <= 0 || col[r] <= 0) continue;
    trip.emplace_back(e.row(), e.col(), e.value() / raw[r] * col[r] / (level_ * level_));
    covered[r] = 1;
  }
  // A ray with no footprint on the camera (none of its pixels seen whole) reads the camera at
  // 2 x 2 points of its cell, bilinearly between the centres of the pixels wholly inside its
  // view (the nearest such pixel when none).
  for (const ViewCalibration& v : calibration_.views)
    for (int j = 0; j < v.tile.h; ++j)
      for (int i = 0; i < v.tile.w; ++i) {
        const Eigen::Index ray = Eigen::Index(int64_t(v.tile.y + j) * w + v.tile.x + i);
        if (covered[size_t(ray)]) continue;
        for (int b = 0; b < 2; ++b)
          for (int a = 0; a < 2; ++a) {
            const Eigen::Vector2d c = v.camera.Apply({i + 0.25 + 0.5 * a, j + 0.25 + 0.5 * b});
            const double fx = std::clamp(c.x() - 0.5, 0.0, cw - 1.0),
                         fy = std::clamp(c.y() - 0.5, 0.0, ch - 1.0);
            const int x0 = std::min(cw - 1, int(fx)), y0 = std::min(ch - 1, int(fy));
            const double ax = fx - x0, ay = fy - y0;
            double total = 0;
            std::vector<std::pair<Eigen::Index, double>> taps;
            for (int dy = 0; dy < 2; ++dy)
              for (int dx = 0; dx < 2; ++dx) {
                const double wgt = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
                const int x = std::min(cw - 1, x0 + dx), y = std::min(ch - 1, y0 + dy);
                const int64_t px = int64_t(y) * cw + x;
                if (wgt <= 0 || inside[size_t(px)] < 0) continue;
                taps.emplace_back(Eigen::Index(px), wgt);
                total += wgt;
              }
            if (taps.empty()) {
              const int x = std::clamp(int(std::lround(c.x() - 0.5)), 0, cw - 1);
              const int y = std::clamp(int(std::lround(c.y() - 0.5)), 0, ch - 1);
              taps.emplace_back(Eigen::Index(int64_t(y) * cw + x), 1.0);
              total = 1;
            }
            for (const auto& [px, wgt] : taps) trip.emplace_back(ray, px, 0.25 * wgt / total);
          }
      }
  readout_.resize(Eigen::Index(calibration_.rays()), Eigen::Index(int64_t(cw) * ch));
  readout_.setFromTriplets(trip.begin(), trip.end());
  readout_sq_ = readout_.cwiseProduct(readout_);
  // What the rig's camera sees of the black projector image, for Exact(): the same for every
  // pattern.
  if (const RigTruth* t = rig_.truth(); t && has_ground_truth())
    exact_black_ = t->CameraRadiance(ToProjector(Image::Zero(calibration_.rays(), 1)));
}

bool CalibratedMeasurement::has_ground_truth() const {
  const RigTruth* t = rig_.truth();
  return t && t->ray_width() == calibration_.ray_width &&
         t->ray_height() == calibration_.ray_height;
}

Image CalibratedMeasurement::Exact(const Image& pattern) const {
  const RigTruth* t = rig_.truth();
  if (!t || !has_ground_truth()) return Measurement::Exact(pattern);
  // What this measurement reads without noise: the rig's exact camera radiance of the projector
  // image, the black image subtracted, through the readout.
  const Image lit = t->CameraRadiance(ToProjector(pattern));
  return readout_ * (lit - exact_black_) / (1 - calibration_.black_level);
}

double CalibratedMeasurement::RaySpaceError() const {
  const RigTruth* t = rig_.truth();
  if (!t || !has_ground_truth()) return -1;
  double num = 0, den = 0;
  for (const Image& p : RelitTestPatterns(width(), height())) {
    const Image exact = t->ExactRays(p);
    num += (Exact(p) - exact).squaredNorm();
    den += exact.squaredNorm();
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

Image CalibratedMeasurement::ToProjector(const Image& pattern) const {
  Image drive = Image::Zero(Eigen::Index(ray_of_pixel_.size()), pattern.cols());
  for (size_t q = 0; q < ray_of_pixel_.size(); ++q) {
    const int64_t ray = ray_of_pixel_[q];
    if (ray < 0) continue;
    for (Eigen::Index c = 0; c < pattern.cols(); ++c)
      drive(Eigen::Index(q), c) = calibration_.response.Linearise(gain_[q] * pattern(ray, c));
  }
  return drive;
}

void CalibratedMeasurement::TakeBlackFrame() {
  const CameraModelOptions& o = rig_.camera_model();
  rig_.Show(Image::Zero(Eigen::Index(ray_of_pixel_.size()), 1));
  const int m = std::max(1, o.black_frame_captures);
  black_s_ = 0;
  for (int i = 0; i < m; ++i) {
    double s = 0;
    const HdrImage h = CaptureRawHdr(rig_, FullBracket(o), &s);
    if (i == 0) {
      black_ = h.value;
      black_var_ = h.variance;
    } else {
      black_ += h.value;
      black_var_ += h.variance;
    }
    black_s_ += s;
  }
  black_ /= double(m);
  black_var_ /= double(m) * double(m);
  have_black_ = true;
}

Capture CalibratedMeasurement::Acquire(const Pattern& pattern) {
  const int w = width(), h = height();
  for (const Block& b : pattern.lit)
    if (b.w < 0 || b.h < 0 || b.x < 0 || b.y < 0 || b.x + b.w > w || b.y + b.h > h)
      throw std::invalid_argument("lit block (" + std::to_string(b.x) + ", " + std::to_string(b.y) +
                                  ", " + std::to_string(b.w) + " x " + std::to_string(b.h) +
                                  ") leaves the " + std::to_string(w) + " x " + std::to_string(h) +
                                  " ray space");
  const Image p = pattern.Rasterize(w, h);
  if (p.rows() != calibration_.rays() || (p.cols() != 1 && p.cols() != channels()))
    throw std::invalid_argument(
        "pattern of " + std::to_string(p.rows()) + " x " + std::to_string(p.cols()) +
        " does not fit the calibrated ray space of " + std::to_string(calibration_.rays()) +
        " rays x " + std::to_string(channels()) + " channels");
  RequireProjectorRange(p);
  const bool first = !have_black_;
  if (first) TakeBlackFrame();
  const CameraModelOptions& o = rig_.camera_model();
  const double b = calibration_.black_level;

  // Exposures from the prediction (rays, units of T) plus the black frame, as the virtual lab
  // plans.
  ExposurePlan plan = FullBracket(o);
  if (pattern.predicted.size() > 0 && pattern.predicted.rows() == calibration_.rays() &&
      AllFinite(pattern.predicted)) {
    const double pmax = pattern.predicted.maxCoeff();
    if (pmax > 0) {
      const double floor = o.plan_ignore_below * pmax, black_max = std::max(0.0, black_.maxCoeff());
      double pmin = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < pattern.predicted.size(); ++i)
        if (pattern.predicted.data()[i] > floor) pmin = std::min(pmin, pattern.predicted.data()[i]);
      plan = PlanExposures((1 - b) * pmax + black_max, (1 - b) * pmin, o);
    }
  }
  rig_.Show(ToProjector(p));
  double seconds = 0;
  int taken = 0;
  const HdrImage hdr = CaptureRawHdr(rig_, plan, &seconds, &taken);

  const double gain = 1 / (1 - b);
  const Image value = (hdr.value - black_) * gain;
  const Image variance = (hdr.variance + black_var_) * (gain * gain);
  Capture cap;
  cap.value = readout_ * value;
  cap.variance = readout_sq_ * variance;
  if (hdr.saturated_count > 0) {
    // A ray is saturated when any camera pixel it reads (weights > 0) is.
    const Image flags = readout_sq_ * Image(hdr.saturated.cast<double>());
    cap.saturated = (flags.array() > 0).cast<uint8_t>();
  }
  if (!AllFinite(cap.value) || !AllFinite(cap.variance) || (cap.variance.array() < 0).any())
    throw MeasurementError(
        "calibrated measurement: the capture has a non-finite value or variance");
  cap.simulated_s = seconds + (first ? black_s_ : 0.0);
  pattern_s_ += seconds;
  exposures_taken_ += taken;
  exposures_skipped_ += std::max(0, o.max_exposures - taken);
  return cap;
}

}  // namespace sp::core

#include "core/calib/mirror_rig.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/base/check.h"
#include "core/calib/calibration_steps.h"
#include "core/lab/scenes.h"
#include "core/lab/surface_transport.h"
#include "core/lab/textures.h"

namespace sp::core {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Throws unless lo <= v <= hi, naming the field.
// A uniform variate in [0, 1) from a 64-bit Mersenne twister, the same with every library.
double Uniform(std::mt19937_64& g) { return double(g() >> 11) * (1.0 / 9007199254740992.0); }

int TileSide(int n) { return (n + 2) / 3; }

// The ray-space basis: at tile-local point u of tile t (ray space of width w), calls
// f(ray, weight) for the rays whose basis functions cover u, bilinear between the ray centres
// and clamped to the tile (the weights sum to 1). The projector lights the rays and the camera
// sees them through the same basis functions, so the rig's transport is reciprocal.
template <class F>
void ForBasis(const Block& t, int w, const Eigen::Vector2d& u, F&& f) {
  const double fx = u.x() - 0.5, fy = u.y() - 0.5;
  const int i0 = int(std::floor(fx)), j0 = int(std::floor(fy));
  const double ax = fx - i0, ay = fy - j0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const double wgt = (di ? ax : 1 - ax) * (dj ? ay : 1 - ay);
      if (wgt <= 0) continue;
      const int i = std::clamp(i0 + di, 0, t.w - 1), j = std::clamp(j0 + dj, 0, t.h - 1);
      f(int64_t(t.y + j) * w + t.x + i, wgt);
    }
}

// Points per side with which the projector side integrates over a projector pixel.
constexpr int kEmitPoints = 4;

}  // namespace

void MirrorRigOptions::Check() const {
  CheckOption(projector_width >= 0, "projector_width", ">= 0", projector_width);
  CheckOption(projector_height >= 0, "projector_height", ">= 0", projector_height);
  CheckOption(camera_width >= 0, "camera_width", ">= 0", camera_width);
  CheckOption(camera_height >= 0, "camera_height", ">= 0", camera_height);
  CheckOption(projector_px_per_ray >= 0.5 && projector_px_per_ray <= 8, "projector_px_per_ray",
              "in [0.5, 8]", projector_px_per_ray);
  CheckOption(camera_px_per_ray >= 0.5 && camera_px_per_ray <= 8, "camera_px_per_ray",
              "in [0.5, 8]", camera_px_per_ray);
  CheckOption(view_fill >= 0.3 && view_fill <= 0.95, "view_fill", "in [0.3, 0.95]", view_fill);
  CheckOption(keystone >= 0 && keystone <= 0.2, "keystone", "in [0, 0.2]", keystone);
  CheckOption(std::abs(view_rotation_deg) <= 10, "view_rotation_deg", "in [-10, 10]",
              view_rotation_deg);
  CheckOption(std::isfinite(misalignment_x_px) && std::abs(misalignment_x_px) <= 50,
              "misalignment_x_px", "in [-50, 50]", misalignment_x_px);
  CheckOption(std::isfinite(misalignment_y_px) && std::abs(misalignment_y_px) <= 50,
              "misalignment_y_px", "in [-50, 50]", misalignment_y_px);
  CheckOption(std::isfinite(misalignment_deg) && std::abs(misalignment_deg) <= 10,
              "misalignment_deg", "in [-10, 10]", misalignment_deg);
  CheckOption(vignetting >= 0 && vignetting <= 0.8, "vignetting", "in [0, 0.8]", vignetting);
  CheckOption(gamma >= 0.5 && gamma <= 4, "gamma", "in [0.5, 4]", gamma);
  CheckOption(projector_black_level >= 0 && projector_black_level < 0.2, "projector_black_level",
              "in [0, 0.2)", projector_black_level);
  CheckOption(ghost >= 0 && ghost <= 0.5, "ghost", "in [0, 0.5]", ghost);
  CheckOption(global_illumination >= 0 && global_illumination <= 20, "global_illumination",
              "in [0, 20]", global_illumination);
  CheckOption(global_radius_rays >= 1 && global_radius_rays <= 100, "global_radius_rays",
              "in [1, 100]", global_radius_rays);
  camera.Check();
}

MirrorRigOptions MirrorRig::Resolve(MirrorRigOptions o, int width, int height) {
  const double tw = TileSide(width), th = TileSide(height);
  if (o.projector_width == 0)
    o.projector_width = int(std::ceil(3 * o.projector_px_per_ray * tw / o.view_fill));
  if (o.projector_height == 0)
    o.projector_height = int(std::ceil(3 * o.projector_px_per_ray * th / o.view_fill));
  if (o.camera_width == 0)
    o.camera_width = int(std::ceil(3 * o.camera_px_per_ray * tw / o.view_fill));
  if (o.camera_height == 0)
    o.camera_height = int(std::ceil(3 * o.camera_px_per_ray * th / o.view_fill));
  return o;
}

MirrorRig::MirrorRig(std::shared_ptr<const SceneTransport> scene, MirrorRigOptions options)
    : scene_(std::move(scene)) {
  if (!scene_) throw std::invalid_argument("MirrorRig needs a scene, got a null pointer");
  if (scene_->width() < 3 || scene_->height() < 3)
    throw std::invalid_argument(
        "MirrorRig needs a scene of at least 3 x 3 rays (3 x 3 views), got " +
        std::to_string(scene_->width()) + " x " + std::to_string(scene_->height()));
  options.Check();
  options_ = Resolve(options, scene_->width(), scene_->height());
  const int w = scene_->width(), h = scene_->height();
  const int pw = options_.projector_width, ph = options_.projector_height;

  // The views: the scene's 3 x 3 tiles (as in lightfield-3x3), each in its cell of the frame.
  std::mt19937_64 g(options_.seed * 0x9e3779b97f4a7c15ULL + 17);
  for (int ty = 0; ty < 3; ++ty)
    for (int tx = 0; tx < 3; ++tx) {
      const Block t = ViewTile(w, h, 3, 3, tx, ty);
      tiles_.push_back(t);
      const double s = options_.projector_px_per_ray;
      const double hx = s * t.w / 2, hy = s * t.h / 2;
      const double kx = options_.keystone * (2 * Uniform(g) - 1);
      const double ky = options_.keystone * (2 * Uniform(g) - 1);
      const double sign = Uniform(g) < 0.5 ? -1 : 1;
      const double theta = sign * options_.view_rotation_deg * (0.5 + 0.5 * Uniform(g)) * kPi / 180;
      Homography k;
      k.m << 1, 0, 0, 0, 1, 0, kx / hx, ky / hy, 1;
      const Homography centred =
          Homography::Scaling(s, s).After(Homography::Translation(-t.w / 2.0, -t.h / 2.0));
      const Homography p = Homography::Translation((tx + 0.5) * pw / 3.0, (ty + 0.5) * ph / 3.0)
                               .After(Homography::Rotation(theta, 0, 0))
                               .After(k)
                               .After(centred);
      projector_maps_.push_back(p);
    }

  // Vignetting and the projector side: the light a ray receives is the projector's light
  // weighted by the ray's basis function, integrated over every projector pixel's area
  // (kEmitPoints^2 points per pixel, mapped into the view's tile).
  const int64_t n = scene_->rays();
  vignetting_.resize(n);
  flip_.resize(size_t(n));
  const Eigen::Vector2d centre(pw / 2.0, ph / 2.0);
  for (int view = 0; view < 9; ++view) {
    const Block& t = tiles_[size_t(view)];
    const Homography& hp = projector_maps_[size_t(view)];
    for (int j = 0; j < t.h; ++j)
      for (int i = 0; i < t.w; ++i) {
        const double rho = (hp.Apply({i + 0.5, j + 0.5}) - centre).norm() / centre.norm();
        vignetting_(int64_t(t.y + j) * w + t.x + i) = 1 - options_.vignetting * rho * rho;
      }
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(size_t(pw) * ph * kEmitPoints * kEmitPoints);
  std::vector<Homography> inverse;
  for (const Homography& hp : projector_maps_) inverse.push_back(hp.Inverse());
  int last_view = 0;
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const Eigen::Index col = Eigen::Index(int64_t(y) * pw + x);
      for (int b = 0; b < kEmitPoints; ++b)
        for (int a = 0; a < kEmitPoints; ++a) {
          const Eigen::Vector2d q(x + (a + 0.5) / kEmitPoints, y + (b + 0.5) / kEmitPoints);
          for (int k = 0; k < 9; ++k) {
            const int view = (last_view + k) % 9;  // neighbouring points mostly share a view
            const Block& t = tiles_[size_t(view)];
            bool ok = false;
            const Eigen::Vector2d u = inverse[size_t(view)].Apply(q, &ok);
            if (!ok || u.x() < 0 || u.y() < 0 || u.x() >= t.w || u.y() >= t.h) continue;
            // The point's share of the pixel's area, in rays (the map's local Jacobian).
            const Eigen::Vector2d ux = inverse[size_t(view)].Apply({q.x() + 1e-3, q.y()}) - u,
                                  uy = inverse[size_t(view)].Apply({q.x(), q.y() + 1e-3}) - u;
            const double area =
                std::abs(ux.x() * uy.y() - ux.y() * uy.x()) * 1e6 / (kEmitPoints * kEmitPoints);
            ForBasis(t, w, u, [&](int64_t ray, double wgt) {
              trip.emplace_back(Eigen::Index(ray), col, vignetting_(ray) * wgt * area);
            });
            last_view = view;
            break;
          }
        }
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      flip_[size_t(int64_t(y) * w + x)] = int64_t(h - 1 - y) * w + (w - 1 - x);
  emit_.resize(Eigen::Index(n), Eigen::Index(int64_t(pw) * ph));
  emit_.setFromTriplets(trip.begin(), trip.end());

  drive_ = Image::Zero(int64_t(pw) * ph, 1);
  BuildCamera();
}

void MirrorRig::BuildCamera() {
  const int w = scene_->width();
  const int pw = options_.projector_width, ph = options_.projector_height;
  const int cw = options_.camera_width, ch = options_.camera_height;
  // Nominal coaxial alignment: the projector frame onto the camera frame; then the misalignment.
  const Homography nominal = Homography::Translation(cw / 2.0, ch / 2.0)
                                 .After(Homography::Scaling(double(cw) / pw, double(ch) / ph))
                                 .After(Homography::Translation(-pw / 2.0, -ph / 2.0));
  const Homography mis =
      Homography::Translation(options_.misalignment_x_px, options_.misalignment_y_px)
          .After(Homography::Rotation(options_.misalignment_deg * kPi / 180, cw / 2.0, ch / 2.0));
  camera_maps_.clear();
  std::vector<Homography> inverse;
  for (int v = 0; v < 9; ++v) {
    camera_maps_.push_back(mis.After(nominal).After(projector_maps_[size_t(v)]));
    inverse.push_back(camera_maps_.back().Inverse());
  }
  // Each camera pixel averages 3 x 3 points of its area, each bilinear between the ray centres
  // of the view it falls in (clamped to the tile): pixels on a view's outline are partly lit.
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(size_t(cw) * ch * 36);
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) {
      const Eigen::Index row = Eigen::Index(int64_t(y) * cw + x);
      for (int sy = 0; sy < 3; ++sy)
        for (int sx = 0; sx < 3; ++sx) {
          const Eigen::Vector2d c(x + (sx + 0.5) / 3, y + (sy + 0.5) / 3);
          for (int v = 0; v < 9; ++v) {
            const Block& t = tiles_[size_t(v)];
            bool ok = false;
            const Eigen::Vector2d u = inverse[size_t(v)].Apply(c, &ok);
            if (!ok || u.x() < 0 || u.y() < 0 || u.x() >= t.w || u.y() >= t.h) continue;
            ForBasis(t, w, u, [&](int64_t ray, double wgt) {
              trip.emplace_back(row, Eigen::Index(ray), wgt / 9);
            });
            break;
          }
        }
    }
  sample_.resize(Eigen::Index(int64_t(cw) * ch), Eigen::Index(scene_->rays()));
  sample_.setFromTriplets(trip.begin(), trip.end());
  Show(drive_);
}

RigIdentity MirrorRig::identity() const {
  RigIdentity id;
  id.camera = "virtual mirror-rig camera " + options_.camera_serial;
  id.projector = "virtual mirror-rig projector " + options_.projector_serial;
  id.camera_width = options_.camera_width;
  id.camera_height = options_.camera_height;
  id.camera_channels = scene_->channels();
  id.projector_width = options_.projector_width;
  id.projector_height = options_.projector_height;
  return id;
}

Image MirrorRig::BoxBlur(const Image& rays) const {
  const int w = scene_->width(), h = scene_->height(), r = options_.global_radius_rays;
  const double norm = 1.0 / double((2 * r + 1) * (2 * r + 1));
  Image out = Image::Zero(rays.rows(), rays.cols());
  for (Eigen::Index c = 0; c < rays.cols(); ++c) {
    // Summed-area table, zero outside the image, so the operator is symmetric.
    Eigen::MatrixXd sat = Eigen::MatrixXd::Zero(h + 1, w + 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        sat(y + 1, x + 1) = rays(int64_t(y) * w + x, c) + sat(y, x + 1) + sat(y + 1, x) - sat(y, x);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int x0 = std::max(0, x - r), x1 = std::min(w, x + r + 1);
        const int y0 = std::max(0, y - r), y1 = std::min(h, y + r + 1);
        out(int64_t(y) * w + x, c) = norm * (sat(y1, x1) - sat(y0, x1) - sat(y1, x0) + sat(y0, x0));
      }
  }
  return out;
}

Image MirrorRig::CameraSide(const Image& emitted) const {
  const int chans = scene_->channels();
  Image l = scene_->Apply(emitted);
  if (options_.global_illumination > 0) {
    const Image glow = options_.global_illumination * BoxBlur(emitted);
    l += glow.cols() == chans ? glow : Image(glow.col(0).replicate(1, chans));
  }
  Image m = vignetting_.asDiagonal() * l;
  if (options_.ghost > 0) {
    Image ghost(m.rows(), m.cols());
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      ghost.row(r) = m.row(Eigen::Index(flip_[size_t(r)]));
    m += options_.ghost * ghost;
  }
  return m;
}

void MirrorRig::CheckDrive(const Image& drive) const {
  const int64_t np = int64_t(options_.projector_width) * options_.projector_height;
  if (drive.rows() != np || (drive.cols() != 1 && drive.cols() != scene_->channels()))
    throw std::invalid_argument("projector image of " + std::to_string(drive.rows()) + " x " +
                                std::to_string(drive.cols()) + " does not fit the " +
                                std::to_string(options_.projector_width) + " x " +
                                std::to_string(options_.projector_height) + " projector (" +
                                std::to_string(np) + " pixels x 1 or " +
                                std::to_string(scene_->channels()) + " channels)");
  for (Eigen::Index c = 0; c < drive.cols(); ++c)
    for (Eigen::Index i = 0; i < drive.rows(); ++i)
      if (!(drive(i, c) >= 0 && drive(i, c) <= 1))
        throw std::invalid_argument("projector pixel " + std::to_string(i) + ", channel " +
                                    std::to_string(c) + " is " + std::to_string(drive(i, c)) +
                                    "; drive levels are in [0, 1]");
}

Image MirrorRig::RadianceOf(const Image& drive, bool lamp_on) const {
  Image emitted_px = Image::Zero(drive.rows(), drive.cols());
  if (lamp_on) {
    const double b = options_.projector_black_level;
    emitted_px = (b + (1 - b) * drive.array().pow(options_.gamma)).matrix();
  }
  return sample_ * CameraSide(emit_ * emitted_px);
}

Image MirrorRig::CameraRadiance(const Image& drive) const {
  CheckDrive(drive);
  return RadianceOf(drive, true);
}

void MirrorRig::Show(const Image& drive) {
  CheckDrive(drive);
  if (&drive != &drive_) drive_ = drive;
  radiance_ = RadianceOf(drive_, projector_on_);
  elapsed_s_ += 0.05;  // projector settling
}

void MirrorRig::SetProjectorOn(bool on) {
  projector_on_ = on;
  Show(drive_);
}

Frame MirrorRig::Expose(double exposure_us) {
  if (!(exposure_us > 0) || !std::isfinite(exposure_us))
    throw std::invalid_argument("exposure of " + std::to_string(exposure_us) +
                                " us; it must be positive and finite");
  NoiseStream noise(options_.seed, 7, uint64_t(frames_), 0);
  Frame f = SimulateExposure(radiance_, exposure_us, options_.camera, noise);
  ++frames_;
  elapsed_s_ += exposure_us * 1e-6 + options_.camera.overhead_per_exposure_s;
  return f;
}

Block MirrorRig::tile(int view) const { return tiles_.at(size_t(view)); }
Homography MirrorRig::projector_map(int view) const { return projector_maps_.at(size_t(view)); }
Homography MirrorRig::camera_map(int view) const { return camera_maps_.at(size_t(view)); }

Eigen::Vector2d MirrorRig::misalignment_px() const {
  return {options_.misalignment_x_px, options_.misalignment_y_px};
}

Image MirrorRig::ExactRays(const Image& pattern) const {
  if (pattern.rows() != scene_->rays() ||
      (pattern.cols() != 1 && pattern.cols() != scene_->channels()))
    throw std::invalid_argument("ray pattern of " + std::to_string(pattern.rows()) + " x " +
                                std::to_string(pattern.cols()) + " does not fit the rig's " +
                                std::to_string(scene_->rays()) + " rays");
  return CameraSide(vignetting_.asDiagonal() * pattern);
}

void MirrorRig::SetScene(std::shared_ptr<const SceneTransport> scene) {
  if (!scene || scene->width() != scene_->width() || scene->height() != scene_->height() ||
      scene->channels() != scene_->channels())
    throw std::invalid_argument(
        "MirrorRig::SetScene needs a scene of " + std::to_string(scene_->width()) + " x " +
        std::to_string(scene_->height()) + " rays and " + std::to_string(scene_->channels()) +
        " channels, like the one in place");
  scene_ = std::move(scene);
  Show(drive_);
}

std::unique_ptr<SceneTransport> MakeMirrorArrayTarget(int width, int height, int channels) {
  SceneOptions o;
  o.width = width;
  o.height = height;
  o.channels = channels;
  o.Check();
  SceneSetup s;
  s.name = "mirror-array-target";
  s.description = "a white diffuse board filling the nine views of the 3x3 mirror array";
  Material m;
  m.albedo = ConstantTexture(glm::dvec3(0.8));
  s.geometry.Add(Surface::Quad({-30, -30, 0}, {60, 0, 0}, {0, 60, 0}, m));
  s.views = MirrorArrayViews(width, height, o.mirror_reflectance);  // those of lightfield-3x3
  s.interreflection = false;
  return std::make_unique<SurfaceTransport>(std::move(s), o);
}

void MirrorRig::SetGhost(double ghost) {
  MirrorRigOptions o = options_;
  o.ghost = ghost;
  o.Check();
  options_ = o;
  Show(drive_);
}

void MirrorRig::SetMisalignment(double dx_px, double dy_px, double degrees) {
  MirrorRigOptions o = options_;
  o.misalignment_x_px = dx_px;
  o.misalignment_y_px = dy_px;
  o.misalignment_deg = degrees;
  o.Check();
  options_ = o;
  BuildCamera();
}

}  // namespace sp::core

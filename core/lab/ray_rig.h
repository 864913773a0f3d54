#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "core/lab/scene_geometry.h"

namespace sp::core {

// One view of the coaxial projector/camera: a rectangle (tile) of the ray image looking at the
// scene through an orthographic or a pinhole model, possibly via one mirror of a mirror array
// (weight = its reflectance, met once on the way out and once on the way back).
struct RigView {
  enum class Model { kOrthographic, kPinhole };
  Model model = Model::kOrthographic;
  int x0 = 0, y0 = 0, w = 1, h = 1;  // the tile in the ray image, pixels
  glm::dvec3 position{0, 0, 10};     // orthographic: centre of the image plane; pinhole: the eye
  glm::dvec3 forward{0, 0, -1};      // viewing direction (unit)
  glm::dvec3 right{1, 0, 0};         // image +x (unit, orthogonal to forward)
  glm::dvec3 up{0, 1, 0};            // image -y (unit, orthogonal to forward and right)
  double pitch = 0.01;            // orthographic: scene units per pixel; pinhole: tangent per pixel
  double reference_distance = 1;  // pinhole: distance at which a ray's irradiance is nominal
  double weight = 1;              // reflectance of the array mirror in front of the view
};

// An orthographic view of a whole W x H ray image along `forward`, centred on `centre`, with
// `up` giving image -y (projected orthogonal to forward); pitch in scene units per pixel.
RigView OrthographicView(int width, int height, const glm::dvec3& centre, const glm::dvec3& forward,
                         const glm::dvec3& up, double pitch);
// A pinhole view of the tile (x0, y0, w, h) from `eye` towards `target`; `fov_rad` spans the
// larger side of the tile.
RigView PinholeView(int x0, int y0, int w, int h, const glm::dvec3& eye, const glm::dvec3& target,
                    const glm::dvec3& up, double fov_rad);

// The rays of the coaxial rig: which view a ray belongs to and where its sub-samples go.
// Pinhole pixels are treated as having equal solid angles (no vignetting), which keeps T exactly
// symmetric without a flat-field correction. Immutable; thread-safe.
class RayRig {
 public:
  RayRig(int width, int height, std::vector<RigView> views);
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<RigView>& views() const { return views_; }
  // The view whose tile holds ray (x, y), or -1.
  int ViewOf(int x, int y) const;
  // The ray through the point (fx, fy) in [0, 1)^2 of pixel (x, y) of `view`.
  Ray Generate(int view, int x, int y, double fx, double fy) const;
  // Side of the beam cross-section of one pixel after `distance` scene units.
  double BeamWidth(int view, double distance) const;
  // Reference beam area a_ref (scene units^2): a white diffuse plane facing a ray whose beam has
  // this cross-section returns 1/pi.
  double reference_area() const { return reference_area_; }

 private:
  int width_, height_;
  std::vector<RigView> views_;
  std::vector<int> view_of_;  // per ray
  double reference_area_ = 1;
};

}  // namespace sp::core

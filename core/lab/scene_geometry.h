#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <vector>

#include "core/lab/textures.h"

namespace sp::core {

// How a surface reflects light. Diffuse surfaces are Lambertian with a textured albedo and may in
// addition be retroreflective (a gain relative to a white Lambertian surface, seen only along the
// coaxial ray that lit them) or translucent (light entering at one point leaves at nearby points
// of the same object). A mirror surface reflects perfectly and is never itself seen diffusely.
struct Material {
  Texture albedo = ConstantTexture({0.8, 0.8, 0.8});  // diffuse albedo per channel, [0, 1]
  Texture retro;                          // optional retroreflective gain per channel, >= 0
  glm::dvec3 subsurface{0, 0, 0};         // albedo of subsurface scattering per channel, [0, 1]
  glm::dvec3 subsurface_sigma{0, 0, 0};   // widths of the three Gaussian lobes, scene units
  glm::dvec3 subsurface_weight{0, 0, 0};  // weights of the lobes (they sum to 1)
  double mirror = 0;                      // mirror reflectance (> 0 makes the surface a mirror)
  bool translucent() const { return subsurface.x + subsurface.y + subsurface.z > 0; }
};

// A rectangle (corner + two edges, front side towards cross(edge_u, edge_v)) or a sphere (front
// side outwards). Surface coordinates: uv in [0, 1]^2; st = uv scaled to scene units (for
// textures and cell sizes); for a sphere u is the azimuth and v the polar angle from +z.
struct Surface {
  enum class Shape { kQuad, kSphere };
  Shape shape = Shape::kQuad;
  glm::dvec3 origin{0, 0, 0};  // quad corner or sphere centre, scene units
  glm::dvec3 edge_u{1, 0, 0};  // quad edges, scene units
  glm::dvec3 edge_v{0, 1, 0};
  double radius = 1;  // sphere radius, scene units
  Material material;
  int object = 0;  // objects that share subsurface transport have the same id

  static Surface Quad(const glm::dvec3& corner, const glm::dvec3& edge_u, const glm::dvec3& edge_v,
                      Material material);
  static Surface Sphere(const glm::dvec3& centre, double radius, Material material);
  // Extent of st: the edge lengths of a quad, (2 pi r, pi r) for a sphere.
  glm::dvec2 extent() const;
  glm::dvec3 Point(const glm::dvec2& uv) const;
  glm::dvec3 Normal(const glm::dvec2& uv) const;
  // Area of the uv rectangle [u0, u1] x [v0, v1], scene units squared.
  double Area(const glm::dvec2& uv0, const glm::dvec2& uv1) const;
};

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit length
};

// The first surface a ray meets.
struct Hit {
  int surface = -1;
  double t = 0;  // distance along the ray, scene units
  glm::dvec3 point{0};
  glm::dvec3 normal{0};  // front-side normal
  glm::dvec2 uv{0};
  bool front = false;  // the ray arrives on the front side
};

// A diffuse hit at the end of a path through mirrors.
struct PathHit {
  Hit hit;
  double weight = 1;    // product of the mirror reflectances on the way
  double distance = 0;  // total path length, scene units
  double cosine = 0;    // cosine between the arriving ray and the surface normal
  int mirror_path = 0;  // 0: seen directly; otherwise 1 + index of the last mirror (a view id)
};

// A static set of surfaces with ray queries. Immutable after construction, so queries may run on
// several threads at once.
class SceneGeometry {
 public:
  // Adds a surface and returns its index.
  int Add(Surface surface);
  // Adds the faces of the axis-aligned box [lo, hi] except its bottom (z = lo.z), outward facing.
  void AddBox(const glm::dvec3& lo, const glm::dvec3& hi, const Material& material);
  const std::vector<Surface>& surfaces() const { return surfaces_; }

  // Nearest intersection with t in (t_min, t_max).
  std::optional<Hit> Intersect(const Ray& ray, double t_min = 1e-9, double t_max = 1e30) const;
  // True when any surface lies strictly between a and b (endpoints excluded by `eps` scene units).
  bool Occluded(const glm::dvec3& a, const glm::dvec3& b, double eps) const;
  // Follows a ray through up to `max_mirrors` mirror reflections to its first diffuse front-side
  // hit; nothing when it escapes, reaches the back of a surface, or bounces too often.
  std::optional<PathHit> Trace(Ray ray, int max_mirrors = 8) const;

 private:
  std::vector<Surface> surfaces_;
};

}  // namespace sp::core

#include "core/lab/scene_geometry.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <utility>

namespace sp::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Surface Surface::Quad(const glm::dvec3& corner, const glm::dvec3& edge_u, const glm::dvec3& edge_v,
                      Material material) {
  Surface s;
  s.shape = Shape::kQuad;
  s.origin = corner;
  s.edge_u = edge_u;
  s.edge_v = edge_v;
  s.material = std::move(material);
  return s;
}

Surface Surface::Sphere(const glm::dvec3& centre, double radius, Material material) {
  Surface s;
  s.shape = Shape::kSphere;
  s.origin = centre;
  s.radius = radius;
  s.material = std::move(material);
  return s;
}

glm::dvec2 Surface::extent() const {
  if (shape == Shape::kQuad) return {glm::length(edge_u), glm::length(edge_v)};
  return {2 * kPi * radius, kPi * radius};
}

glm::dvec3 Surface::Point(const glm::dvec2& uv) const {
  if (shape == Shape::kQuad) return origin + uv.x * edge_u + uv.y * edge_v;
  return origin + radius * Normal(uv);
}

glm::dvec3 Surface::Normal(const glm::dvec2& uv) const {
  if (shape == Shape::kQuad) return glm::normalize(glm::cross(edge_u, edge_v));
  const double phi = 2 * kPi * uv.x, theta = kPi * uv.y;
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

double Surface::Area(const glm::dvec2& uv0, const glm::dvec2& uv1) const {
  if (shape == Shape::kQuad)
    return (uv1.x - uv0.x) * (uv1.y - uv0.y) * glm::length(glm::cross(edge_u, edge_v));
  return radius * radius * 2 * kPi * (uv1.x - uv0.x) *
         (std::cos(kPi * uv0.y) - std::cos(kPi * uv1.y));
}

int SceneGeometry::Add(Surface surface) {
  surfaces_.push_back(std::move(surface));
  return static_cast<int>(surfaces_.size()) - 1;
}

void SceneGeometry::AddBox(const glm::dvec3& lo, const glm::dvec3& hi, const Material& material) {
  const glm::dvec3 d = hi - lo;
  const glm::dvec3 ex{d.x, 0, 0}, ey{0, d.y, 0}, ez{0, 0, d.z};
  Add(Surface::Quad({lo.x, lo.y, hi.z}, ex, ey, material));  // top, +z
  Add(Surface::Quad(lo, ez, ey, material));                  // -x
  Add(Surface::Quad({hi.x, lo.y, lo.z}, ey, ez, material));  // +x
  Add(Surface::Quad(lo, ex, ez, material));                  // -y
  Add(Surface::Quad({lo.x, hi.y, lo.z}, ez, ex, material));  // +y
}

std::optional<Hit> SceneGeometry::Intersect(const Ray& ray, double t_min, double t_max) const {
  std::optional<Hit> best;
  double best_t = t_max;
  for (size_t k = 0; k < surfaces_.size(); ++k) {
    const Surface& s = surfaces_[k];
    if (s.shape == Surface::Shape::kQuad) {
      const glm::dvec3 n = glm::cross(s.edge_u, s.edge_v);
      const double denom = glm::dot(n, ray.direction);
      if (denom == 0) continue;
      const double t = glm::dot(n, s.origin - ray.origin) / denom;
      if (!(t > t_min && t < best_t)) continue;
      const glm::dvec3 rel = ray.origin + t * ray.direction - s.origin;
      // Coordinates in the (possibly non-orthogonal) edge basis.
      const double uu = glm::dot(s.edge_u, s.edge_u), uv = glm::dot(s.edge_u, s.edge_v),
                   vv = glm::dot(s.edge_v, s.edge_v);
      const double ru = glm::dot(rel, s.edge_u), rv = glm::dot(rel, s.edge_v);
      const double det = uu * vv - uv * uv;
      const double u = (ru * vv - rv * uv) / det, v = (rv * uu - ru * uv) / det;
      if (u < 0 || u >= 1 || v < 0 || v >= 1) continue;
      best_t = t;
      Hit h;
      h.surface = static_cast<int>(k);
      h.t = t;
      h.point = ray.origin + t * ray.direction;
      h.normal = glm::normalize(n);
      h.uv = {u, v};
      h.front = denom < 0;
      best = h;
    } else {
      const glm::dvec3 oc = ray.origin - s.origin;
      const double b = glm::dot(oc, ray.direction);
      const double c = glm::dot(oc, oc) - s.radius * s.radius;
      const double disc = b * b - c;
      if (disc < 0) continue;
      const double root = std::sqrt(disc);
      double t = -b - root;
      if (!(t > t_min)) t = -b + root;
      if (!(t > t_min && t < best_t)) continue;
      best_t = t;
      Hit h;
      h.surface = static_cast<int>(k);
      h.t = t;
      h.point = ray.origin + t * ray.direction;
      h.normal = glm::normalize(h.point - s.origin);
      const double phi = std::atan2(h.normal.y, h.normal.x);
      h.uv = {(phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi),
              std::acos(std::clamp(h.normal.z, -1.0, 1.0)) / kPi};
      if (h.uv.x >= 1) h.uv.x = 0;
      h.front = glm::dot(h.normal, ray.direction) < 0;
      best = h;
    }
  }
  return best;
}

bool SceneGeometry::Occluded(const glm::dvec3& a, const glm::dvec3& b, double eps) const {
  const glm::dvec3 d = b - a;
  const double len = glm::length(d);
  if (len <= 2 * eps) return false;
  return Intersect({a, d / len}, eps, len - eps).has_value();
}

std::optional<PathHit> SceneGeometry::Trace(Ray ray, int max_mirrors) const {
  PathHit out;
  for (int bounce = 0; bounce <= max_mirrors; ++bounce) {
    const std::optional<Hit> h = Intersect(ray, bounce == 0 ? 1e-9 : 1e-7);
    if (!h || !h->front) return std::nullopt;
    const Surface& s = surfaces_[static_cast<size_t>(h->surface)];
    out.distance += h->t;
    if (s.material.mirror > 0) {
      out.weight *= s.material.mirror;
      out.mirror_path = h->surface + 1;
      ray.origin = h->point;
      ray.direction =
          glm::normalize(ray.direction - 2 * glm::dot(ray.direction, h->normal) * h->normal);
      continue;
    }
    out.hit = *h;
    out.cosine = -glm::dot(ray.direction, h->normal);
    return out;
  }
  return std::nullopt;
}

}  // namespace sp::core

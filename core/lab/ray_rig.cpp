#include "core/lab/ray_rig.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

// Completes a right-handed image frame from a forward direction and an approximate up.
void Frame(const glm::dvec3& forward, const glm::dvec3& up_hint, RigView& v) {
  v.forward = glm::normalize(forward);
  glm::dvec3 up = up_hint - glm::dot(up_hint, v.forward) * v.forward;
  if (glm::length(up) < 1e-9)
    throw std::invalid_argument("view up vector is parallel to the viewing direction");
  v.up = glm::normalize(up);
  v.right = glm::cross(v.forward, v.up);
}

}  // namespace

RigView OrthographicView(int width, int height, const glm::dvec3& centre, const glm::dvec3& forward,
                         const glm::dvec3& up, double pitch) {
  RigView v;
  v.model = RigView::Model::kOrthographic;
  v.x0 = 0;
  v.y0 = 0;
  v.w = width;
  v.h = height;
  Frame(forward, up, v);
  v.position = centre - 20.0 * v.forward;  // far enough in front of every scene
  v.pitch = pitch;
  return v;
}

RigView PinholeView(int x0, int y0, int w, int h, const glm::dvec3& eye, const glm::dvec3& target,
                    const glm::dvec3& up, double fov_rad) {
  RigView v;
  v.model = RigView::Model::kPinhole;
  v.x0 = x0;
  v.y0 = y0;
  v.w = w;
  v.h = h;
  Frame(target - eye, up, v);
  v.position = eye;
  v.pitch = 2 * std::tan(fov_rad / 2) / std::max(1, std::max(w, h));
  v.reference_distance = glm::length(target - eye);
  return v;
}

RayRig::RayRig(int width, int height, std::vector<RigView> views)
    : width_(width),
      height_(height),
      views_(std::move(views)),
      view_of_(static_cast<size_t>(width) * static_cast<size_t>(height), -1) {
  if (views_.empty()) throw std::invalid_argument("a ray rig needs at least one view");
  for (size_t k = 0; k < views_.size(); ++k) {
    const RigView& v = views_[k];
    for (int y = v.y0; y < v.y0 + v.h; ++y)
      for (int x = v.x0; x < v.x0 + v.w; ++x)
        if (x >= 0 && x < width && y >= 0 && y < height)
          view_of_[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)] =
              static_cast<int>(k);
  }
  const RigView& v0 = views_.front();
  const double side =
      v0.model == RigView::Model::kOrthographic ? v0.pitch : v0.pitch * v0.reference_distance;
  reference_area_ = side * side;
}

int RayRig::ViewOf(int x, int y) const {
  return view_of_[static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)];
}

Ray RayRig::Generate(int view, int x, int y, double fx, double fy) const {
  const RigView& v = views_[static_cast<size_t>(view)];
  const double lx = (x - v.x0 + fx - 0.5 * v.w) * v.pitch;
  const double ly = (y - v.y0 + fy - 0.5 * v.h) * v.pitch;
  if (v.model == RigView::Model::kOrthographic)
    return {v.position + lx * v.right - ly * v.up, v.forward};
  return {v.position, glm::normalize(v.forward + lx * v.right - ly * v.up)};
}

double RayRig::BeamWidth(int view, double distance) const {
  const RigView& v = views_[static_cast<size_t>(view)];
  return v.model == RigView::Model::kOrthographic ? v.pitch : v.pitch * distance;
}

}  // namespace sp::core

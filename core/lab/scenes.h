#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/lab/scene_options.h"
#include "core/lab/scene_transport.h"
#include "core/lab/surface_transport.h"

namespace sp::core {

// A scene of the catalogue: its name (as given to MakeScene) and a one-line description.
struct SceneInfo {
  std::string name;
  std::string description;
};

// The simulated scenes, analogues of the paper's (Garg et al. 2006) and a few stiff ones:
//   white, plane, groove-white, groove-mixed, groove-textured, book, blocker, subsurface, mirror,
//   lightfield-3x3, hdr-extreme, dark, asymmetric.
std::vector<SceneInfo> SceneCatalog();

// The nine views of lightfield-3x3 through a 3 x 3 mirror array: tile (tx, ty) covers rays
// [tx W / 3, (tx + 1) W / 3) x [ty H / 3, (ty + 1) H / 3); the eye circles the point (0, 0, 0.2)
// in azimuth (columns) and elevation (rows); each view is weighted by the mirrors' reflectance.
std::vector<RigView> MirrorArrayViews(int width, int height, double mirror_reflectance);

// Builds a scene of the catalogue at options.width x options.height rays. Construction traces the
// rays and precomputes the operator (seconds at 310 x 350); the result is immutable and its
// Apply() is thread-safe. Throws std::invalid_argument for an unknown name or bad options.
//
//   std::unique_ptr<SceneTransport> s = MakeScene("book", {.width = 310, .height = 350});
std::unique_ptr<SceneTransport> MakeScene(const std::string& name, const SceneOptions& options);

// The same, with the concrete type, for callers that want the operator's summary (tests, tools).
std::unique_ptr<SurfaceTransport> MakeSurfaceScene(const std::string& name,
                                                   const SceneOptions& options);

}  // namespace sp::core

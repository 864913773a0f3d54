#pragma once

#include <string>
#include <vector>

#include "core/tensor/ray_space.h"

namespace sp::core {

// How the ray image divides into views. Most scenes have one view (the whole image); the
// lightfield-3x3 scene sees the scene through a 3 x 3 mirror array, so its ray image holds nine
// tiles, each at once one camera view and one projector tile (the paper's Fig. 7).
//
//   ViewLayout l = ViewLayout::ForScene("lightfield-3x3", 390, 600);
//   const core::Block& centre = l.tiles[4];   // the middle mirror
//
// A plain value; any thread.
struct ViewLayout {
  int width = 0;                   // ray image width, pixels
  int height = 0;                  // ray image height, pixels
  int rows = 1;                    // tiles down
  int cols = 1;                    // tiles across
  std::vector<core::Block> tiles;  // row-major; a single view is one tile covering the image

  // One view over a width x height image.
  static ViewLayout Single(int width, int height);
  // The nine tiles of the mirror array, split as the lightfield-3x3 scene splits them:
  // tile (tx, ty) spans columns [tx W / 3, (tx + 1) W / 3) and rows [ty H / 3, (ty + 1) H / 3).
  static ViewLayout Grid3x3(int width, int height);
  // The layout of a built-in scene (3 x 3 for lightfield-3x3, else one view).
  static ViewLayout ForScene(const std::string& scene, int width, int height);

  bool tiled() const { return tiles.size() > 1; }
  int views() const { return static_cast<int>(tiles.size()); }
  // The tile holding pixel (x, y), or -1 outside the image.
  int TileAt(int x, int y) const;
  // A short name of view k: "all views" for -1, "view 5 (row 2, column 2)" for k = 4.
  std::string ViewName(int k) const;
};

}  // namespace sp::core

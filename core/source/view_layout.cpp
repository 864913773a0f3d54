#include "core/source/view_layout.h"

namespace sp::core {

ViewLayout ViewLayout::Single(int width, int height) {
  ViewLayout l;
  l.width = width;
  l.height = height;
  l.tiles = {core::Block{0, 0, width, height}};
  return l;
}

ViewLayout ViewLayout::Grid3x3(int width, int height) {
  ViewLayout l;
  l.width = width;
  l.height = height;
  l.rows = 3;
  l.cols = 3;
  for (int ty = 0; ty < 3; ++ty)
    for (int tx = 0; tx < 3; ++tx) {
      const int x0 = tx * width / 3, x1 = (tx + 1) * width / 3;
      const int y0 = ty * height / 3, y1 = (ty + 1) * height / 3;
      l.tiles.push_back(core::Block{x0, y0, x1 - x0, y1 - y0});
    }
  return l;
}

ViewLayout ViewLayout::ForScene(const std::string& scene, int width, int height) {
  if (scene == "lightfield-3x3" && width >= 3 && height >= 3) return Grid3x3(width, height);
  return Single(width, height);
}

int ViewLayout::TileAt(int x, int y) const {
  for (size_t k = 0; k < tiles.size(); ++k)
    if (tiles[k].contains(x, y)) return static_cast<int>(k);
  return -1;
}

std::string ViewLayout::ViewName(int k) const {
  if (k < 0 || !tiled()) return tiled() ? "all views" : "the view";
  return "view " + std::to_string(k + 1) + " (row " + std::to_string(k / cols + 1) + ", column " +
         std::to_string(k % cols + 1) + ")";
}

}  // namespace sp::core

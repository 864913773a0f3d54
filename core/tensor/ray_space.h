#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sp::core {

// An axis-aligned rectangle of the ray image, in pixels: columns [x, x+w), rows [y, y+h).
struct Block {
  int x = 0;
  int y = 0;
  int w = 0;
  int h = 0;

  int64_t size() const { return int64_t(w) * h; }
  bool is_pixel() const { return w == 1 && h == 1; }
  bool contains(int px, int py) const { return px >= x && px < x + w && py >= y && py < y + h; }
  bool intersects(const Block& o) const {
    return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h;
  }
  bool operator==(const Block& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

using BlockId = int32_t;

// The quadtree of blocks over a W x H ray image. Block 0 is the whole image; a block splits into
// its 2x2 quadrants at the midpoints (the first half takes the extra row or column of an odd
// size), a block one pixel wide or high splits in 2, and a single pixel does not split: its only
// "child" is itself, so that blocks of one level always partition the image.
//
//   BlockTree tree(310, 350);
//   for (BlockId c : tree.children(0)) { const Block& b = tree.block(c); ... }
//
// Immutable after construction; safe to read from any thread.
class BlockTree {
 public:
  BlockTree() = default;
  BlockTree(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int64_t rays() const { return int64_t(width_) * height_; }
  size_t block_count() const { return blocks_.size(); }
  const Block& block(BlockId id) const { return blocks_[size_t(id)]; }
  // Depth of a block below the root (a pixel keeps the depth at which it was created).
  int depth(BlockId id) const { return depth_[size_t(id)]; }
  // The blocks a block splits into: 4, 2, or (for a pixel) the block itself.
  std::vector<BlockId> children(BlockId id) const;
  // Number of levels needed to reach single pixels everywhere (0 for a 1x1 image).
  int max_depth() const { return max_depth_; }
  // Ray index of pixel (px, py): py * width + px.
  int64_t ray(int px, int py) const { return int64_t(py) * width_ + px; }

 private:
  int width_ = 0;
  int height_ = 0;
  int max_depth_ = 0;
  std::vector<Block> blocks_;
  std::vector<int> depth_;
  std::vector<BlockId> first_child_;  // -1 for pixels
  std::vector<int8_t> child_count_;
};

}  // namespace sp::core

#include "core/tensor/ray_space.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

// Halves of a length: the first takes the extra unit of an odd length.
void Halves(int start, int len, int out_start[2], int out_len[2], int* count) {
  if (len <= 1) {
    out_start[0] = start;
    out_len[0] = len;
    *count = 1;
    return;
  }
  out_len[0] = (len + 1) / 2;
  out_len[1] = len - out_len[0];
  out_start[0] = start;
  out_start[1] = start + out_len[0];
  *count = 2;
}

}  // namespace

BlockTree::BlockTree(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1) {
    throw std::invalid_argument("BlockTree: the ray image must be at least 1x1, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  blocks_.push_back(Block{0, 0, width, height});
  depth_.push_back(0);
  // Breadth-first, so that children of one block are contiguous.
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const Block b = blocks_[i];
    if (b.is_pixel()) {
      first_child_.push_back(-1);
      child_count_.push_back(0);
      continue;
    }
    int xs[2], ws[2], nx, ys[2], hs[2], ny;
    Halves(b.x, b.w, xs, ws, &nx);
    Halves(b.y, b.h, ys, hs, &ny);
    first_child_.push_back(BlockId(blocks_.size()));
    child_count_.push_back(int8_t(nx * ny));
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        blocks_.push_back(Block{xs[ix], ys[iy], ws[ix], hs[iy]});
        depth_.push_back(depth_[i] + 1);
        max_depth_ = std::max(max_depth_, depth_[i] + 1);
      }
    }
  }
}

std::vector<BlockId> BlockTree::children(BlockId id) const {
  const size_t i = size_t(id);
  if (first_child_[i] < 0) return {id};
  std::vector<BlockId> out(static_cast<size_t>(child_count_[i]));
  for (size_t k = 0; k < out.size(); ++k) out[k] = first_child_[i] + BlockId(k);
  return out;
}

}  // namespace sp::core

#include "core/tensor/image.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace sp::core {

Image CropToBlock(const Image& full, int width, const Block& block) {
  Image out(block.size(), full.cols());
  int64_t q = 0;
  for (int yy = 0; yy < block.h; ++yy) {
    const int64_t row0 = int64_t(block.y + yy) * width + block.x;
    for (int xx = 0; xx < block.w; ++xx, ++q) out.row(q) = full.row(row0 + xx);
  }
  return out;
}

Image CropSubBlock(const Image& over_outer, const Block& outer, const Block& inner) {
  assert(inner.x >= outer.x && inner.y >= outer.y && inner.x + inner.w <= outer.x + outer.w &&
         inner.y + inner.h <= outer.y + outer.h);
  Image out(inner.size(), over_outer.cols());
  int64_t q = 0;
  for (int yy = 0; yy < inner.h; ++yy) {
    const int64_t row0 = int64_t(inner.y - outer.y + yy) * outer.w + (inner.x - outer.x);
    for (int xx = 0; xx < inner.w; ++xx, ++q) out.row(q) = over_outer.row(row0 + xx);
  }
  return out;
}

Eigen::RowVectorXd SumSubBlock(const Image& over_outer, const Block& outer, const Block& inner) {
  Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(over_outer.cols());
  for (int yy = 0; yy < inner.h; ++yy) {
    const int64_t row0 = int64_t(inner.y - outer.y + yy) * outer.w + (inner.x - outer.x);
    sum += over_outer.middleRows(row0, inner.w).colwise().sum();
  }
  return sum;
}

void RequireProjectorRange(const Image& p) {
  for (Eigen::Index c = 0; c < p.cols(); ++c)
    for (Eigen::Index r = 0; r < p.rows(); ++r)
      if (!(p(r, c) >= 0 && p(r, c) <= 1))
        throw std::invalid_argument("pattern value at ray " + std::to_string(r) + ", channel " +
                                    std::to_string(c) + " is " + std::to_string(p(r, c)) +
                                    "; a projector shows values in [0, 1]");
}

bool AllFinite(const Image& image, int64_t* bad_row, int* bad_channel) {
  for (int c = 0; c < image.cols(); ++c) {
    for (int64_t r = 0; r < image.rows(); ++r) {
      if (!std::isfinite(image(r, c))) {
        if (bad_row) *bad_row = r;
        if (bad_channel) *bad_channel = c;
        return false;
      }
    }
  }
  return true;
}

Coverage::Coverage(const uint8_t* mask, int width, int height)
    : width_(width), height_(height), table_(int64_t(width + 1) * (height + 1)) {
  table_.setZero();
  const int64_t stride = width + 1;
  for (int y = 0; y < height; ++y) {
    int64_t row = 0;
    for (int x = 0; x < width; ++x) {
      row += mask[int64_t(y) * width + x] != 0;
      table_[(y + 1) * stride + x + 1] = table_[y * stride + x + 1] + row;
    }
  }
}

Coverage Coverage::Everywhere(int width, int height) {
  Coverage c;
  c.width_ = width;
  c.height_ = height;
  c.everywhere_ = true;
  return c;
}

Coverage Coverage::NonZero(const Image& image, int width, int height) {
  std::vector<uint8_t> mask(size_t(image.rows()));
  for (int64_t r = 0; r < image.rows(); ++r) mask[size_t(r)] = (image.row(r).array() != 0).any();
  return Coverage(mask.data(), width, height);
}

int64_t Coverage::count(const Block& b) const {
  if (everywhere_) return b.size();
  const int64_t s = width_ + 1;
  const int64_t x0 = b.x, y0 = b.y, x1 = b.x + b.w, y1 = b.y + b.h;
  return table_[y1 * s + x1] - table_[y0 * s + x1] - table_[y1 * s + x0] + table_[y0 * s + x0];
}

bool Coverage::any(const Block& b) const {
  return everywhere_ || count(b) > 0;
}

}  // namespace sp::core

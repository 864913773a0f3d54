#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/format.h"
#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_steps.h"

namespace sp::core {

namespace {

double BlockSum(const Image& rays, int width, const Block& b) {
  double s = 0;
  for (int y = b.y; y < b.y + b.h; ++y)
    for (int x = b.x; x < b.x + b.w; ++x) s += rays.row(int64_t(y) * width + x).sum();
  return s;
}

// The residual sqrt(sum (a_ij - a_ji)^2 / sum ((a_ij + a_ji) / 2)^2) over the pairs.
double Residual(const Eigen::MatrixXd& a, const std::vector<std::pair<int, int>>& pairs) {
  double num = 0, den = 0;
  for (const auto& [i, j] : pairs) {
    const double d = a(i, j) - a(j, i), m = 0.5 * (a(i, j) + a(j, i));
    num += d * d;
    den += m * m;
  }
  // A pair enters only when its mean is significantly positive, so den > 0 with any pair.
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

// The mean side of a ray on the camera, camera pixels: over the views, the square root of the
// outline's area over the tile's.
double CameraPixelsPerRay(const Calibration& c) {
  double sum = 0;
  int views = 0;
  for (const ViewCalibration& v : c.views) {
    double area = 0;
    for (size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d& p = v.camera_quad[k];
      const Eigen::Vector2d& q = v.camera_quad[(k + 1) % 4];
      area += p.x() * q.y() - q.x() * p.y();
    }
    const double rays = double(v.tile.w) * v.tile.h;
    if (rays > 0 && std::abs(area) > 0) {
      sum += std::sqrt(0.5 * std::abs(area) / rays);
      ++views;
    }
  }
  return views > 0 ? sum / views : 0.0;
}

}  // namespace

std::vector<Block> SymmetryBlocks(const std::vector<Block>& tiles, int w, int h,
                                  const SymmetryOptions& o) {
  auto view_of = [&](int x, int y) {
    for (size_t v = 0; v < tiles.size(); ++v)
      if (tiles[v].contains(x, y)) return int(v);
    return -1;
  };
  // Blocks on each tile's diagonal, and their point reflections through the ray space's centre
  // (a camera ghost couples a ray to its reflection, so both members of such pairs are sampled).
  // A plain coaxial rig has one view, whose reflection is its own diagonal: its blocks are put
  // on the other diagonal too, so that neighbouring blocks make pairs. A block that would overlap
  // one already chosen is left out: with tiles of unequal sides (a ray space not a multiple of
  // the views) a view's own diagonal blocks and the reflections of its opposite view's fall one
  // ray apart, and such near twins add pairs that weigh the mapping's residual error (a fraction
  // of a ray), not the rig's asymmetry.
  const bool single_view = tiles.size() == 1;
  std::vector<Block> chosen;
  auto add = [&](const Block& b) {
    for (const Block& c : chosen)
      if (c.intersects(b)) return false;
    chosen.push_back(b);
    return true;
  };
  auto add_with_reflection = [&](const Block& b) {
    if (!add(b)) return;
    const Block flip{w - b.x - b.w, h - b.y - b.h, b.w, b.h};
    if (view_of(flip.x, flip.y) == view_of(flip.x + b.w - 1, flip.y + b.h - 1) &&
        view_of(flip.x, flip.y) >= 0)
      add(flip);
  };
  for (const Block& tile : tiles) {
    const int side = o.block_rays > 0 ? o.block_rays : std::max(1, std::min(tile.w, tile.h) / 3);
    const int bw = std::min(side, tile.w), bh = std::min(side, tile.h);
    for (int k = 0; k < o.blocks_per_view; ++k) {
      const double f = (k + 1.0) / (o.blocks_per_view + 1.0);
      const int x = tile.x + std::clamp(int(std::lround(f * tile.w - bw / 2.0)), 0, tile.w - bw);
      const int y = tile.y + std::clamp(int(std::lround(f * tile.h - bh / 2.0)), 0, tile.h - bh);
      add_with_reflection(Block{x, y, bw, bh});
      if (single_view) add_with_reflection(Block{x, tile.y + tile.h - bh - (y - tile.y), bw, bh});
    }
  }
  std::set<std::tuple<int, int, int, int>> unique;
  for (const Block& b : chosen) unique.insert({b.x, b.y, b.w, b.h});
  std::vector<Block> blocks;
  for (const auto& [x, y, bw, bh] : unique) blocks.push_back(Block{x, y, bw, bh});
  return blocks;
}

SymmetryResult MeasureSymmetry(Measurement& m, const std::vector<Block>& blocks,
                               const SymmetryOptions& o, double camera_pixels_per_ray) {
  SymmetryResult r;
  const int w = m.width(), h = m.height();
  r.blocks = blocks;
  const int n = int(r.blocks.size());
  r.transfer = Eigen::MatrixXd::Zero(n, n);
  r.transfer_sigma = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd exact = Eigen::MatrixXd::Zero(n, n);
  Image all_lit;
  for (int j = 0; j < n; ++j) {
    Pattern p = Pattern::Blocks({r.blocks[size_t(j)]});
    const Capture c = m.Acquire(p);
    all_lit = j == 0 ? c.value : Image(all_lit + c.value);
    Image e;
    if (m.has_ground_truth()) e = m.Exact(p.Rasterize(w, h));
    for (int i = 0; i < n; ++i) {
      r.transfer(i, j) = BlockSum(c.value, w, r.blocks[size_t(i)]);
      r.transfer_sigma(i, j) =
          std::sqrt(std::max(0.0, BlockSum(c.variance, w, r.blocks[size_t(i)])));
      if (e.size()) exact(i, j) = BlockSum(e, w, r.blocks[size_t(i)]);
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double mean = 0.5 * (r.transfer(i, j) + r.transfer(j, i));
      const double sigma = 0.5 * std::hypot(r.transfer_sigma(i, j), r.transfer_sigma(j, i));
      if (mean > o.min_snr * sigma && mean > 0) pairs.emplace_back(i, j);
    }
  r.pairs = int(pairs.size());
  r.asymmetry = Residual(r.transfer, pairs);
  if (m.has_ground_truth()) r.true_asymmetry = Residual(exact, pairs);

  std::string why;
  if (r.pairs < 3)
    why = "fewer than 3 block pairs carry light above the noise: the scene couples too little";
  else if (r.asymmetry > o.max_asymmetry) {
    why = Format(
        "T is not symmetric within %.0f%%: cover any lens flare and check the coaxial alignment, "
        "then redo",
        100 * o.max_asymmetry);
    // Small blocks weigh the mapping's own residual error (a few tenths of a projector pixel)
    // more: with few camera pixels per ray it alone can exceed the tolerance.
    int smallest = 0;
    for (const Block& b : r.blocks) smallest = smallest ? std::min(smallest, b.w) : b.w;
    if (camera_pixels_per_ray > 0 && smallest > 0 && smallest <= 3)
      why += Format(
          "; its blocks are %d rays, %.0f camera pixels across: on so few, the calibration's "
          "mapping error alone can do this (blocks across more camera pixels, from larger views "
          "or fewer rays over them, lessen it)",
          smallest, smallest * camera_pixels_per_ray);
  }
  r.report.passed = why.empty();
  r.report.summary =
      Format("%d blocks, %d pairs above %.0f sigma; asymmetry residual %.2f%%", n, r.pairs,
             o.min_snr, 100 * r.asymmetry) +
      (r.true_asymmetry >= 0 ? Format(" (the truth: %.2f%%)", 100 * r.true_asymmetry) : "") +
      (why.empty() ? "" : ": " + why);
  r.report.preview = all_lit;
  r.report.preview_width = w;
  r.report.preview_height = h;
  return r;
}

SymmetryResult RunSymmetryStep(RawRig& rig, const Calibration& calibration,
                               const SymmetryOptions& o) {
  CalibratedMeasurement m(rig, calibration);
  std::vector<Block> tiles;
  for (const ViewCalibration& v : calibration.views) tiles.push_back(v.tile);
  return MeasureSymmetry(m, SymmetryBlocks(tiles, calibration.ray_width, calibration.ray_height, o),
                         o, CameraPixelsPerRay(calibration));
}

}  // namespace sp::core

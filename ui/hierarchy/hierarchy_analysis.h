#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/tensor/hierarchical_tensor.h"

namespace sp::ui {

// The nodes of one hierarchy level by kind (the paper's Fig. 9 counts).
struct LevelCounts {
  int level = 0;
  int64_t rank1 = 0;
  int64_t empty = 0;
  int64_t pixel = 0;
  int64_t subdivided = 0;
  int64_t unresolved = 0;
  int64_t total() const { return rank1 + empty + pixel + subdivided + unresolved; }
};

// Counts every node of the tensor by level and kind; the sums over levels equal
// HierarchicalTensor::counts(). Levels 0 .. deepest, none skipped.
std::vector<LevelCounts> CountNodesByLevel(const core::HierarchicalTensor& tensor);

// One leaf's (or unresolved node's) share of a scanline slice: a rectangle of slice entries.
struct SliceRect {
  int cam_x = 0;   // first camera column (slice row)
  int proj_x = 0;  // first projector column (slice column)
  int cam_w = 0;   // camera columns covered
  int proj_w = 0;  // projector columns covered
  int32_t node = -1;
  bool mirrored = false;  // the entries come from the node's mirror (b, a)
};

// The paper's Fig. 2 rows (c) and (d): the 2D slice of T between the rays of one scanline,
// T[(i, y), (j, y)] for camera column i and projector column j, with, for every entry, the node
// that holds it (and so the level at which it became a leaf).
struct ScanlineSlice {
  int y = 0;      // the scanline (ray row)
  int width = 0;  // W: the slice is W x W
  int channels = 0;
  core::Image value;             // (W * W) x channels: entry (i, j) at row i * W + j, units of T
  std::vector<int32_t> node;     // W * W: the covering node, -1 if none
  std::vector<SliceRect> rects;  // the covering nodes' rectangles (leaves and unresolved)
  // The node at slice entry (camera column i, projector column j), or -1.
  int32_t NodeAt(int i, int j) const;
};

// Extracts the slice of scanline y (0 <= y < height) by descending the sedectree through the
// nodes whose two blocks both meet row y. Rank-1 and unresolved nodes give u_i v_j per channel,
// pixel nodes their value, empty ones zero.
ScanlineSlice SliceScanline(const core::HierarchicalTensor& tensor, int y);

// A multi-line description of node i: level, kind, blocks, factor energy.
std::string DescribeNode(const core::HierarchicalTensor& tensor, int32_t node);

}  // namespace sp::ui

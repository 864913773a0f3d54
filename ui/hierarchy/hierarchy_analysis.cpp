#include "ui/hierarchy/hierarchy_analysis.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace sp::ui {

std::vector<LevelCounts> CountNodesByLevel(const core::HierarchicalTensor& t) {
  std::vector<LevelCounts> out;
  for (const core::Node& n : t.nodes()) {
    if (n.level < 0) continue;
    while (int(out.size()) <= n.level) {
      out.emplace_back();
      out.back().level = int(out.size()) - 1;
    }
    LevelCounts& c = out[size_t(n.level)];
    switch (n.kind) {
      case core::NodeKind::kRank1:
        ++c.rank1;
        break;
      case core::NodeKind::kEmpty:
        ++c.empty;
        break;
      case core::NodeKind::kPixel:
        ++c.pixel;
        break;
      case core::NodeKind::kSubdivided:
        ++c.subdivided;
        break;
      case core::NodeKind::kUnresolved:
        ++c.unresolved;
        break;
    }
  }
  return out;
}

int32_t ScanlineSlice::NodeAt(int i, int j) const {
  if (i < 0 || j < 0 || i >= width || j >= width) return -1;
  return node[size_t(int64_t(i) * width + j)];
}

namespace {

bool MeetsRow(const core::Block& b, int y) { return y >= b.y && y < b.y + b.h; }

void Fill(const core::HierarchicalTensor& t, int32_t i, const core::Block& cam,
          const core::Block& proj, bool mirrored, int y, ScanlineSlice& s) {
  const core::Node& n = t.node(i);
  const int W = s.width, C = s.channels;
  SliceRect r;
  r.cam_x = cam.x;
  r.proj_x = proj.x;
  r.cam_w = cam.w;
  r.proj_w = proj.w;
  r.node = i;
  r.mirrored = mirrored;
  s.rects.push_back(r);
  const bool factored =
      (n.kind == core::NodeKind::kRank1 || n.kind == core::NodeKind::kUnresolved) && n.factor >= 0;
  core::Image u, v;
  if (factored) {
    u = t.U(i);  // over block a
    v = t.V(i);  // over block b
  }
  const core::Block& a = t.tree().block(n.a);
  const core::Block& b = t.tree().block(n.b);
  for (int ci = 0; ci < cam.w; ++ci)
    for (int pj = 0; pj < proj.w; ++pj) {
      const int cx = cam.x + ci, px = proj.x + pj;
      const int64_t e = int64_t(cx) * W + px;
      s.node[size_t(e)] = i;
      for (int c = 0; c < C; ++c) {
        double val = 0;
        if (factored) {
          // Forward: camera ray in a, projector ray in b: u[a] v[b]. Mirror: u[proj] v[cam].
          const int64_t ua =
              mirrored ? int64_t(y - a.y) * a.w + (px - a.x) : int64_t(y - a.y) * a.w + (cx - a.x);
          const int64_t vb =
              mirrored ? int64_t(y - b.y) * b.w + (cx - b.x) : int64_t(y - b.y) * b.w + (px - b.x);
          val = u(ua, c) * v(vb, c);
        } else if (n.kind == core::NodeKind::kPixel) {
          val = t.PixelValue(i)[c];
        }
        s.value(e, c) = val;
      }
    }
}

void Descend(const core::HierarchicalTensor& t, int32_t i, int y, ScanlineSlice& s) {
  const core::Node& n = t.node(i);
  const core::Block& a = t.tree().block(n.a);
  const core::Block& b = t.tree().block(n.b);
  if (!MeetsRow(a, y) || !MeetsRow(b, y)) return;
  if (n.kind == core::NodeKind::kSubdivided) {
    for (int32_t k = 0; k < n.child_count; ++k) Descend(t, n.first_child + k, y, s);
    return;
  }
  const core::Block cam_a{a.x, y, a.w, 1}, proj_b{b.x, y, b.w, 1};
  Fill(t, i, cam_a, proj_b, false, y, s);
  if (!n.diagonal()) Fill(t, i, proj_b, cam_a, true, y, s);
}

}  // namespace

ScanlineSlice SliceScanline(const core::HierarchicalTensor& t, int y) {
  if (y < 0 || y >= t.height())
    throw std::invalid_argument("SliceScanline: row " + std::to_string(y) + " is outside 0.." +
                                std::to_string(t.height() - 1));
  ScanlineSlice s;
  s.y = y;
  s.width = t.width();
  s.channels = t.channels();
  s.value = core::Image::Zero(int64_t(s.width) * s.width, s.channels);
  s.node.assign(size_t(int64_t(s.width) * s.width), -1);
  if (!t.nodes().empty()) Descend(t, 0, y, s);
  return s;
}

std::string DescribeNode(const core::HierarchicalTensor& t, int32_t i) {
  if (i < 0 || size_t(i) >= t.nodes().size()) return "no node";
  const core::Node& n = t.node(i);
  const core::Block& a = t.tree().block(n.a);
  const core::Block& b = t.tree().block(n.b);
  char buf[512];
  int len = std::snprintf(
      buf, sizeof buf,
      "node %d \u00b7 level %d \u00b7 %s\ncamera block a: %dx%d at (%d, %d)\n"
      "projector block b: %dx%d at (%d, %d)%s",
      i, n.level, core::NodeKindName(n.kind), a.w, a.h, a.x, a.y, b.w, b.h, b.x, b.y,
      n.diagonal() ? "\ndiagonal node (a = b)" : "\nalso stands for its mirror (b, a)");
  std::string out(buf, size_t(std::max(0, len)));
  if ((n.kind == core::NodeKind::kRank1 || n.kind == core::NodeKind::kUnresolved) &&
      n.factor >= 0) {
    const core::Image u = t.U(i), v = t.V(i);
    double total = 0;
    for (int c = 0; c < t.channels(); ++c) total += u.col(c).sum() * v.col(c).sum();
    std::snprintf(
        buf, sizeof buf,
        "\nrank-1: T[a,b] = u v\u1d40 per channel\nblock sum 1\u1d40T[a,b]1 = %.4g (all channels)",
        total);
    out += buf;
  } else if (n.kind == core::NodeKind::kPixel) {
    const Eigen::RowVectorXd v = t.PixelValue(i);
    std::snprintf(buf, sizeof buf, "\nvalue %.4g%s", v[0], t.channels() == 3 ? " (R)" : "");
    out += buf;
  } else if (n.kind == core::NodeKind::kEmpty) {
    out += "\nempty: below the noise floor, T[a,b] = 0";
  }
  return out;
}

}  // namespace sp::ui

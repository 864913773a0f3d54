#include "core/tensor/hierarchical_tensor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sp::core {

const char* NodeKindName(NodeKind kind) {
  switch (kind) {
    case NodeKind::kUnresolved: return "unresolved";
    case NodeKind::kRank1: return "rank1";
    case NodeKind::kEmpty: return "empty";
    case NodeKind::kPixel: return "pixel";
    case NodeKind::kSubdivided: return "subdivided";
  }
  return "?";
}

namespace {

// Dot product of a factor (block-local, one channel) with the pattern over that block.
double DotBlock(const float* f, const Block& b, const Image& p, int width, int channel) {
  double sum = 0;
  int64_t q = 0;
  for (int yy = 0; yy < b.h; ++yy) {
    const int64_t row0 = int64_t(b.y + yy) * width + b.x;
    for (int xx = 0; xx < b.w; ++xx, ++q) sum += double(f[q]) * p(row0 + xx, channel);
  }
  return sum;
}

// out[block] += scale * f (one channel).
void AddBlock(const float* f, double scale, const Block& b, int width, int channel, Image& out) {
  if (scale == 0) return;
  int64_t q = 0;
  for (int yy = 0; yy < b.h; ++yy) {
    const int64_t row0 = int64_t(b.y + yy) * width + b.x;
    for (int xx = 0; xx < b.w; ++xx, ++q) out(row0 + xx, channel) += scale * double(f[q]);
  }
}

}  // namespace

HierarchicalTensor::HierarchicalTensor(int width, int height, int channels)
    : tree_(width, height), channels_(channels) {
  if (channels != 1 && channels != 3) {
    throw std::invalid_argument("HierarchicalTensor: channels must be 1 or 3, got " +
                                std::to_string(channels));
  }
  nodes_.push_back(Node{});
}

int64_t HierarchicalTensor::FactorSize(const Node& n) const {
  switch (n.kind) {
    case NodeKind::kRank1:
    case NodeKind::kUnresolved:
      return n.factor < 0 ? 0 : (tree_.block(n.a).size() + tree_.block(n.b).size()) * channels_;
    case NodeKind::kPixel: return channels_;
    default: return 0;
  }
}

Image HierarchicalTensor::U(int32_t i) const {
  const Node& n = node(i);
  const int64_t na = tree_.block(n.a).size();
  Image u(na, channels_);
  for (int c = 0; c < channels_; ++c)
    for (int64_t q = 0; q < na; ++q) u(q, c) = double(factors_[size_t(n.factor + c * na + q)]);
  return u;
}

Image HierarchicalTensor::V(int32_t i) const {
  const Node& n = node(i);
  const int64_t na = tree_.block(n.a).size(), nb = tree_.block(n.b).size();
  Image v(nb, channels_);
  const int64_t base = n.factor + na * channels_;
  for (int c = 0; c < channels_; ++c)
    for (int64_t q = 0; q < nb; ++q) v(q, c) = double(factors_[size_t(base + c * nb + q)]);
  return v;
}

Eigen::RowVectorXd HierarchicalTensor::PixelValue(int32_t i) const {
  const Node& n = node(i);
  Eigen::RowVectorXd v(channels_);
  for (int c = 0; c < channels_; ++c) v[c] = double(factors_[size_t(n.factor + c)]);
  return v;
}

int32_t HierarchicalTensor::Subdivide(int32_t parent,
                                      const std::vector<std::pair<BlockId, BlockId>>& children) {
  const int32_t first = int32_t(nodes_.size());
  const int32_t level = nodes_[size_t(parent)].level + 1;
  for (const auto& [a, b] : children) {
    Node n;
    n.a = a;
    n.b = b;
    n.level = level;
    n.parent = parent;
    nodes_.push_back(n);
  }
  Node& p = nodes_[size_t(parent)];
  garbage_ += FactorSize(p);
  p.kind = NodeKind::kSubdivided;
  p.factor = -1;
  p.first_child = first;
  p.child_count = int32_t(children.size());
  return first;
}

void HierarchicalTensor::SetRank1(int32_t i, const Image& u, const Image& v, NodeKind kind) {
  Node& n = nodes_[size_t(i)];
  const int64_t na = tree_.block(n.a).size(), nb = tree_.block(n.b).size();
  if (u.rows() != na || v.rows() != nb || u.cols() != channels_ || v.cols() != channels_) {
    throw std::invalid_argument("SetRank1: factor sizes do not match the node's blocks");
  }
  garbage_ += FactorSize(n);
  n.kind = kind;
  n.factor = int64_t(factors_.size());
  for (int c = 0; c < channels_; ++c)
    for (int64_t q = 0; q < na; ++q) factors_.push_back(float(u(q, c)));
  for (int c = 0; c < channels_; ++c)
    for (int64_t q = 0; q < nb; ++q) factors_.push_back(float(v(q, c)));
}

void HierarchicalTensor::Resolve(int32_t i) {
  Node& n = nodes_[size_t(i)];
  if (n.kind != NodeKind::kUnresolved || n.factor < 0)
    throw std::logic_error("Resolve: node " + std::to_string(i) + " has no estimate to keep");
  n.kind = NodeKind::kRank1;
}

void HierarchicalTensor::SetPixel(int32_t i, const Eigen::RowVectorXd& value) {
  Node& n = nodes_[size_t(i)];
  garbage_ += FactorSize(n);
  n.kind = NodeKind::kPixel;
  n.factor = int64_t(factors_.size());
  for (int c = 0; c < channels_; ++c) factors_.push_back(float(value[c]));
}

void HierarchicalTensor::SetEmpty(int32_t i) {
  Node& n = nodes_[size_t(i)];
  garbage_ += FactorSize(n);
  n.kind = NodeKind::kEmpty;
  n.factor = -1;
}

void HierarchicalTensor::Assign(std::vector<Node> nodes, std::vector<float> factors) {
  nodes_ = std::move(nodes);
  factors_ = std::move(factors);
  garbage_ = 0;
}

void HierarchicalTensor::Validate() const {
  auto fail = [](int64_t i, const std::string& what) {
    throw std::runtime_error("tensor node " + std::to_string(i) + ": " + what);
  };
  if (nodes_.empty()) throw std::runtime_error("tensor has no root node");
  const Node& root = nodes_[0];
  if (root.a != 0 || root.b != 0 || root.parent != -1) fail(0, "the root is not (image, image)");
  const int64_t nblocks = int64_t(tree_.block_count());
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (n.a < 0 || n.a >= nblocks || n.b < 0 || n.b >= nblocks) fail(int64_t(i), "block id out of range");
    if (int(n.kind) > int(NodeKind::kSubdivided)) fail(int64_t(i), "unknown node kind");
    if (n.kind == NodeKind::kSubdivided) {
      if (n.first_child <= int32_t(i) || n.child_count < 1 ||
          int64_t(n.first_child) + n.child_count > int64_t(nodes_.size()))
        fail(int64_t(i), "children out of range");
      // The children must be the block pairs of the two blocks' splits (mirrors stored once).
      int64_t covered = 0;
      const int64_t want = tree_.block(n.a).size() * tree_.block(n.b).size();
      for (int32_t k = 0; k < n.child_count; ++k) {
        const Node& c = nodes_[size_t(n.first_child + k)];
        if (c.parent != int32_t(i)) fail(n.first_child + k, "parent link broken");
        if (c.a < 0 || c.a >= nblocks || c.b < 0 || c.b >= nblocks) fail(n.first_child + k, "block id out of range");
        const Block &ca = tree_.block(c.a), &cb = tree_.block(c.b);
        const Block &pa = tree_.block(n.a), &pb = tree_.block(n.b);
        const bool inside = (pa.intersects(ca) && pb.intersects(cb)) ||
                            (n.diagonal() && pa.intersects(cb) && pb.intersects(ca));
        if (!inside) fail(n.first_child + k, "child lies outside its parent");
        covered += ca.size() * cb.size() * ((n.diagonal() && !c.diagonal()) ? 2 : 1);
      }
      if (covered != want) fail(int64_t(i), "children do not cover the node");
    } else if (n.kind == NodeKind::kPixel) {
      if (!tree_.block(n.a).is_pixel() || !tree_.block(n.b).is_pixel()) fail(int64_t(i), "pixel leaf on a block larger than one ray");
    }
    if ((n.kind == NodeKind::kRank1 || n.kind == NodeKind::kPixel) && n.factor < 0)
      fail(int64_t(i), "leaf without factors");
    const int64_t size = FactorSize(n);
    if (size > 0) {
      if (n.factor < 0 || n.factor + size > int64_t(factors_.size())) fail(int64_t(i), "factor offset out of range");
      for (int64_t q = 0; q < size; ++q) {
        if (!std::isfinite(factors_[size_t(n.factor + q)])) fail(int64_t(i), "non-finite factor value");
      }
    }
  }
}

Image HierarchicalTensor::Broadcast(const Image& pattern) const {
  if (pattern.rows() != rays()) {
    throw std::invalid_argument("pattern has " + std::to_string(pattern.rows()) +
                                " pixels, the tensor " + std::to_string(rays()));
  }
  if (pattern.cols() == channels_) return pattern;
  if (pattern.cols() == 1) return pattern.replicate(1, channels_);
  if (pattern.cols() == 3 && channels_ == 1) return pattern.rowwise().mean();
  throw std::invalid_argument("pattern has " + std::to_string(pattern.cols()) + " channels");
}

Image HierarchicalTensor::Render(const Image& pattern, bool include_unresolved) const {
  Image out = Image::Zero(rays(), channels_);
  RenderInto(pattern, Coverage::Everywhere(width(), height()), include_unresolved, out);
  return out;
}

void HierarchicalTensor::RenderInto(const Image& pattern, const Coverage& roi,
                                    bool include_unresolved, Image& out) const {
  const Image p = Broadcast(pattern);
  const Coverage lit = Coverage::NonZero(p, width(), height());
  RenderNode(0, p, lit, roi, include_unresolved, false, out);
}

void HierarchicalTensor::RenderDelta(const Image& delta, const Block& changed, Image& out) const {
  const Image p = Broadcast(delta);
  std::vector<uint8_t> mask(size_t(rays()), 0);
  for (int yy = 0; yy < changed.h; ++yy)
    for (int xx = 0; xx < changed.w; ++xx) mask[size_t(tree_.ray(changed.x + xx, changed.y + yy))] = 1;
  const Coverage lit(mask.data(), width(), height());
  RenderNode(0, p, lit, Coverage::Everywhere(width(), height()), true, false, out);
}

Image HierarchicalTensor::RenderTranspose(const Image& pattern) const {
  const Image p = Broadcast(pattern);
  Image out = Image::Zero(rays(), channels_);
  RenderNode(0, p, Coverage::NonZero(p, width(), height()), Coverage::Everywhere(width(), height()),
             true, true, out);
  return out;
}

void HierarchicalTensor::RenderNode(int32_t i, const Image& p, const Coverage& lit,
                                    const Coverage& roi, bool include_unresolved, bool transpose,
                                    Image& out) const {
  const Node& n = nodes_[size_t(i)];
  const Block& a = tree_.block(n.a);
  const Block& b = tree_.block(n.b);
  // The node adds light to a from b; its mirror (b, a) adds light to b from a.
  const bool forward = lit.any(b) && roi.any(a);
  const bool mirror = !n.diagonal() && lit.any(a) && roi.any(b);
  if (!forward && !mirror) return;
  const int w = width();
  switch (n.kind) {
    case NodeKind::kSubdivided:
      for (int32_t k = 0; k < n.child_count; ++k)
        RenderNode(n.first_child + k, p, lit, roi, include_unresolved, transpose, out);
      return;
    case NodeKind::kEmpty: return;
    case NodeKind::kPixel:
      for (int c = 0; c < channels_; ++c) {
        const double t = double(factors_[size_t(n.factor + c)]);
        if (forward) out(tree_.ray(a.x, a.y), c) += t * p(tree_.ray(b.x, b.y), c);
        if (mirror) out(tree_.ray(b.x, b.y), c) += t * p(tree_.ray(a.x, a.y), c);
      }
      return;
    case NodeKind::kUnresolved:
      if (!include_unresolved || n.factor < 0) return;
      [[fallthrough]];
    case NodeKind::kRank1: {
      const int64_t na = a.size(), nb = b.size();
      for (int c = 0; c < channels_; ++c) {
        const float* u = &factors_[size_t(n.factor + c * na)];
        const float* v = &factors_[size_t(n.factor + na * channels_ + c * nb)];
        // T[a,b] = u v^T. On a diagonal node the transpose is v u^T; off the diagonal the
        // mirror already supplies it, so the dual image uses the same factors.
        if (transpose && n.diagonal()) std::swap(u, v);
        if (forward) AddBlock(u, DotBlock(v, b, p, w, c), a, w, c, out);
        if (mirror) AddBlock(v, DotBlock(u, a, p, w, c), b, w, c, out);
      }
      return;
    }
  }
}

int64_t HierarchicalTensor::storage_bytes() const {
  int64_t values = 0;
  for (const Node& n : nodes_)
    if (n.leaf()) values += FactorSize(n);
  return values * int64_t(sizeof(float));
}

TensorCounts HierarchicalTensor::counts() const {
  TensorCounts c;
  for (const Node& n : nodes_) {
    switch (n.kind) {
      case NodeKind::kRank1: ++c.rank1; break;
      case NodeKind::kEmpty: ++c.empty; break;
      case NodeKind::kPixel: ++c.pixel; break;
      case NodeKind::kSubdivided: ++c.subdivided; break;
      case NodeKind::kUnresolved: ++c.unresolved; break;
    }
  }
  return c;
}

}  // namespace sp::core

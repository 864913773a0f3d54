#include "core/tensor/hierarchical_tensor.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/parallel.h"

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
  plan_.reset();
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
  plan_.reset();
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
  plan_.reset();
  Node& n = nodes_[size_t(i)];
  if (n.kind != NodeKind::kUnresolved || n.factor < 0)
    throw std::logic_error("Resolve: node " + std::to_string(i) + " has no estimate to keep");
  n.kind = NodeKind::kRank1;
}

void HierarchicalTensor::SetPixel(int32_t i, const Eigen::RowVectorXd& value) {
  plan_.reset();
  Node& n = nodes_[size_t(i)];
  garbage_ += FactorSize(n);
  n.kind = NodeKind::kPixel;
  n.factor = int64_t(factors_.size());
  for (int c = 0; c < channels_; ++c) factors_.push_back(float(value[c]));
}

void HierarchicalTensor::SetEmpty(int32_t i) {
  plan_.reset();
  Node& n = nodes_[size_t(i)];
  garbage_ += FactorSize(n);
  n.kind = NodeKind::kEmpty;
  n.factor = -1;
}

void HierarchicalTensor::Assign(std::vector<Node> nodes, std::vector<float> factors) {
  plan_.reset();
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
  // Pruning pays when the light is sparse or the pixels wanted are few; otherwise the flat plan
  // streams the factors without visiting the interior nodes.
  const Block whole{0, 0, width(), height()};
  if (roi.everywhere() && 4 * lit.count(whole) >= rays()) {
    RenderPlanned(p, include_unresolved, out);
    return;
  }
  const int threads = factors_.size() >= kThreadedFactors && nodes_[0].kind == NodeKind::kSubdivided
                          ? RenderThreads()
                          : 1;
  const std::vector<BlockId> quadrants = tree_.children(nodes_[0].a);
  if (threads <= 1 || quadrants.size() < 2) {
    RenderNode(0, p, lit, roi, include_unresolved, false, out);
    return;
  }
  // Quadrant q is written by thread q % threads; each pixel gets its terms in the walk's order.
  const int parts = std::min(threads, int(quadrants.size()));
  std::vector<Quadrants> owned(static_cast<size_t>(parts));
  for (Quadrants& o : owned)
    for (BlockId q : quadrants) o.blocks.push_back(tree_.block(q));
  for (size_t q = 0; q < quadrants.size(); ++q) owned[q % size_t(parts)].mine |= 1u << q;
  ParallelFor(owned.size(), parts,
              [&](size_t t) { RenderNode(0, p, lit, roi, include_unresolved, false, out, &owned[t]); }, 1);
}

bool HierarchicalTensor::Quadrants::owns(const Block& b) const {
  for (size_t q = 0; q < blocks.size(); ++q)
    if (blocks[q].contains(b.x, b.y)) return blocks[q].contains(b.x + b.w - 1, b.y + b.h - 1) ? (mine >> q & 1u) != 0 : true;
  return true;
}

// --- The flat render ---

// The leaves of a full render: pixel leaves, rank-1 leaves and unresolved estimates, each list in
// the order of the factors, so that the pool is read as a forward stream (the leaves made at one
// time lie side by side in the image too; sorted by block or by shape instead, the render of a
// complete light field was slower). A block's rays are listed once in `rays`. The cuts split
// each list into kRenderParts parts of about equal bytes.
struct HierarchicalTensor::RenderPlan {
  struct Pixel {
    int32_t a = 0, b = 0;  // camera ray, projector ray
    int64_t factor = 0;
  };
  struct Rank1 {
    int32_t a = 0, b = 0;    // offsets of the blocks' rays in `rays`
    int32_t na = 0, nb = 0;  // their sizes
    int64_t factor = 0;
  };
  std::vector<Pixel> pixels;
  std::vector<Rank1> rank1, unresolved;
  std::vector<int32_t> rays;
  std::array<size_t, kRenderParts + 1> pixel_cuts{}, rank1_cuts{}, unresolved_cuts{};
};

namespace {

using FlatPlan = HierarchicalTensor::RenderPlan;

std::atomic<int> g_render_threads{0};

// Kernels on images laid out ray by ray (the C channels of a ray side by side), so that a ray
// is one cache access for all its channels.
template <int C>
struct Kernels {
  static void Pixels(const FlatPlan::Pixel* leaf, const FlatPlan::Pixel* end, const float* f,
                     const double* p, double* out) {
    for (; leaf != end; ++leaf) {
      const float* t = f + leaf->factor;
      const double* pa = p + int64_t(leaf->a) * C;
      const double* pb = p + int64_t(leaf->b) * C;
      double* oa = out + int64_t(leaf->a) * C;
      double* ob = out + int64_t(leaf->b) * C;
      for (int c = 0; c < C; ++c) oa[c] += double(t[c]) * pb[c];
      if (leaf->a != leaf->b)
        for (int c = 0; c < C; ++c) ob[c] += double(t[c]) * pa[c];
    }
  }

  // dot[c] = sum over the m rays r[q] of g[c * m + q] * p[r[q], c].
  static void Dot(const float* g, const int32_t* r, int32_t m, const double* p, double* dot) {
    for (int c = 0; c < C; ++c) dot[c] = 0;
    for (int32_t q = 0; q < m; ++q) {
      const double* pq = p + int64_t(r[q]) * C;
      for (int c = 0; c < C; ++c) dot[c] += double(g[c * m + q]) * pq[c];
    }
  }

  // out[r[q], c] += scale[c] * g[c * m + q].
  static void Axpy(const float* g, const double* scale, const int32_t* r, int32_t m, double* out) {
    bool any = false;
    for (int c = 0; c < C; ++c) any = any || scale[c] != 0;
    if (!any) return;
    for (int32_t q = 0; q < m; ++q) {
      double* oq = out + int64_t(r[q]) * C;
      for (int c = 0; c < C; ++c) oq[c] += scale[c] * double(g[c * m + q]);
    }
  }

  static void Rank1(const FlatPlan::Rank1* leaf, const FlatPlan::Rank1* end, const int32_t* rays,
                    const float* f, const double* p, double* out) {
    double dot[C];
    for (; leaf != end; ++leaf) {
      const float* u = f + leaf->factor;
      const float* v = u + int64_t(leaf->na) * C;
      const int32_t* ra = rays + leaf->a;
      const int32_t* rb = rays + leaf->b;
      Dot(v, rb, leaf->nb, p, dot);
      Axpy(u, dot, ra, leaf->na, out);
      if (leaf->a != leaf->b) {
        Dot(u, ra, leaf->na, p, dot);
        Axpy(v, dot, rb, leaf->nb, out);
      }
    }
  }
};

// Cuts a list into kRenderParts runs of about equal weight.
template <typename T, typename Weight>
std::array<size_t, HierarchicalTensor::kRenderParts + 1> Cuts(const std::vector<T>& leaves,
                                                              Weight weight) {
  constexpr int kParts = HierarchicalTensor::kRenderParts;
  double total = 0;
  for (const T& l : leaves) total += weight(l);
  std::array<size_t, kParts + 1> cuts{};
  double sum = 0;
  int k = 1;
  for (size_t i = 0; i < leaves.size() && k < kParts; ++i) {
    sum += weight(leaves[i]);
    while (k < kParts && sum >= total * k / kParts) cuts[size_t(k++)] = i + 1;
  }
  for (; k <= kParts; ++k) cuts[size_t(k)] = leaves.size();
  return cuts;
}

}  // namespace

void HierarchicalTensor::SetRenderThreads(int threads) { g_render_threads = std::max(0, threads); }

int HierarchicalTensor::RenderThreads() { return ThreadsFor(g_render_threads, kRenderParts); }

std::shared_ptr<const HierarchicalTensor::RenderPlan> HierarchicalTensor::Plan() const {
  if (std::shared_ptr<const RenderPlan> plan = plan_.get()) return plan;
  auto plan = std::make_shared<RenderPlan>();
  std::vector<int32_t> listed(tree_.block_count(), -1);  // a block's offset in plan->rays
  auto rays_of = [&](BlockId id) {
    int32_t& at = listed[size_t(id)];
    if (at < 0) {
      const Block& b = tree_.block(id);
      at = int32_t(plan->rays.size());
      for (int yy = 0; yy < b.h; ++yy)
        for (int xx = 0; xx < b.w; ++xx)
          plan->rays.push_back(int32_t(tree_.ray(b.x + xx, b.y + yy)));
    }
    return at;
  };
  for (const Node& n : nodes_) {
    if (n.factor < 0) continue;
    const Block &a = tree_.block(n.a), &b = tree_.block(n.b);
    if (n.kind == NodeKind::kPixel) {
      plan->pixels.push_back(
          {int32_t(tree_.ray(a.x, a.y)), int32_t(tree_.ray(b.x, b.y)), n.factor});
    } else if (n.kind == NodeKind::kRank1 || n.kind == NodeKind::kUnresolved) {
      const RenderPlan::Rank1 leaf{rays_of(n.a), rays_of(n.b), int32_t(a.size()), int32_t(b.size()),
                                   n.factor};
      (n.kind == NodeKind::kRank1 ? plan->rank1 : plan->unresolved).push_back(leaf);
    }
  }
  auto by_factor = [](const auto& x, const auto& y) { return x.factor < y.factor; };
  std::sort(plan->pixels.begin(), plan->pixels.end(), by_factor);
  std::sort(plan->rank1.begin(), plan->rank1.end(), by_factor);
  std::sort(plan->unresolved.begin(), plan->unresolved.end(), by_factor);
  plan->pixel_cuts = Cuts(plan->pixels, [](const RenderPlan::Pixel&) { return 1.0; });
  auto rank1_weight = [](const RenderPlan::Rank1& l) { return 8.0 + double(l.na) + double(l.nb); };
  plan->rank1_cuts = Cuts(plan->rank1, rank1_weight);
  plan->unresolved_cuts = Cuts(plan->unresolved, rank1_weight);
  plan_.set(plan);
  return plan;
}

void HierarchicalTensor::RenderPlanned(const Image& p, bool include_unresolved, Image& out) const {
  const std::shared_ptr<const RenderPlan> plan = Plan();
  const int64_t n = rays();
  const int C = channels_;
  const float* f = factors_.data();
  std::vector<double> pattern(size_t(n * C));
  for (int64_t r = 0; r < n; ++r)
    for (int c = 0; c < C; ++c) pattern[size_t(r * C + c)] = p(r, c);
  std::vector<std::vector<double>> parts(kRenderParts, std::vector<double>(size_t(n * C), 0.0));
  auto render_part = [&](int k) {
    double* od = parts[size_t(k)].data();
    const double* pd = pattern.data();
    const int32_t* rays = plan->rays.data();
    const RenderPlan::Pixel* px = plan->pixels.data();
    const RenderPlan::Rank1* r1 = plan->rank1.data();
    const RenderPlan::Rank1* un = plan->unresolved.data();
    const auto &pc = plan->pixel_cuts, &rc = plan->rank1_cuts, &uc = plan->unresolved_cuts;
    const size_t k0 = size_t(k), k1 = size_t(k + 1);
    if (C == 1) {
      Kernels<1>::Pixels(px + pc[k0], px + pc[k1], f, pd, od);
      Kernels<1>::Rank1(r1 + rc[k0], r1 + rc[k1], rays, f, pd, od);
      if (include_unresolved) Kernels<1>::Rank1(un + uc[k0], un + uc[k1], rays, f, pd, od);
    } else {
      Kernels<3>::Pixels(px + pc[k0], px + pc[k1], f, pd, od);
      Kernels<3>::Rank1(r1 + rc[k0], r1 + rc[k1], rays, f, pd, od);
      if (include_unresolved) Kernels<3>::Rank1(un + uc[k0], un + uc[k1], rays, f, pd, od);
    }
  };
  const int threads = factors_.size() >= kThreadedFactors ? RenderThreads() : 1;
  ParallelFor(size_t(kRenderParts), threads, [&](size_t k) { render_part(int(k)); }, 1);
  // The parts are added in a fixed order: the image does not depend on the threads.
  for (int64_t r = 0; r < n; ++r)
    for (int c = 0; c < C; ++c) {
      double sum = 0;
      for (const std::vector<double>& part : parts) sum += part[size_t(r * C + c)];
      out(r, c) += sum;
    }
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
                                    Image& out, const Quadrants* part) const {
  const Node& n = nodes_[size_t(i)];
  const Block& a = tree_.block(n.a);
  const Block& b = tree_.block(n.b);
  // The node adds light to a from b; its mirror (b, a) adds light to b from a.
  const bool forward = lit.any(b) && roi.any(a) && (!part || part->owns(a));
  const bool mirror = !n.diagonal() && lit.any(a) && roi.any(b) && (!part || part->owns(b));
  if (!forward && !mirror) return;
  const int w = width();
  switch (n.kind) {
    case NodeKind::kSubdivided:
      for (int32_t k = 0; k < n.child_count; ++k)
        RenderNode(n.first_child + k, p, lit, roi, include_unresolved, transpose, out, part);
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

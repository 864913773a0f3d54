#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/tensor/image.h"
#include "core/tensor/ray_space.h"

namespace sp::core {

// What a node of the hierarchy is now.
enum class NodeKind : uint8_t {
  kUnresolved = 0,  // under test; carries the rank-1 estimate made from its parent's images
  kRank1 = 1,       // leaf: T[a,b] ~ u v^T per channel
  kEmpty = 2,       // leaf: T[a,b] ~ 0 (below the noise floor)
  kPixel = 3,       // leaf: a and b single rays, one value per channel
  kSubdivided = 4,  // interior: its children cover it
};

const char* NodeKindName(NodeKind kind);

// A pair (camera block a, projector block b). A node with a != b also stands for its mirror
// (b, a) = (a, b)^T: each mirrored pair is stored once (Helmholtz reciprocity).
struct Node {
  BlockId a = 0;
  BlockId b = 0;
  int32_t level = 0;
  NodeKind kind = NodeKind::kUnresolved;
  int32_t parent = -1;
  int32_t first_child = -1;  // children are contiguous in the node array
  int32_t child_count = 0;
  // Offset of the node's factors in the factor pool, or -1. Rank-1 and unresolved nodes hold
  // u (|a| values per channel, channel-major) then v (|b| per channel); pixel nodes hold one
  // value per channel.
  int64_t factor = -1;

  bool diagonal() const { return a == b; }
  bool leaf() const {
    return kind == NodeKind::kRank1 || kind == NodeKind::kEmpty || kind == NodeKind::kPixel;
  }
};

// Counts of the leaves and interior nodes of a tensor.
struct TensorCounts {
  int64_t rank1 = 0;
  int64_t empty = 0;
  int64_t pixel = 0;
  int64_t subdivided = 0;
  int64_t unresolved = 0;
};

// The hierarchical light transport tensor: a sedectree of block pairs whose leaves are rank-1,
// empty or single entries, for 1 or 3 colour channels. It renders T p for any pattern p (and the
// dual image p^T T, equal by symmetry) in time linear in the leaves the pattern touches.
//
//   HierarchicalTensor t(64, 64, 3);          // root node (whole image, whole image)
//   ... the acquisition engine fills it ...
//   Image relit = t.Render(pattern);          // pattern: 4096 x 3, values in [0, 1]
//
// Not thread-safe for writing; concurrent const calls are safe.
//
// A full render (every pixel, a pattern lighting at least a quarter of the rays) runs over a
// flat list of the leaves in the order of their factors, so the factor pool is read as one
// stream and the interior nodes are not visited; the list is built at the first such render
// after the tensor changed. It is cut into kRenderParts fixed parts, rendered on up to that many
// threads into their own images and added in order, so the image is the same for any number
// of threads (SetRenderThreads), bit for bit. Any other render walks the tree and prunes the
// nodes whose blocks miss the light or the pixels wanted. With more than one thread, each
// thread walks it for the pixels of its own quadrants of the ray image (a node adds light to
// its camera block from a thread that owns that block, and its mirror to its projector block),
// so every pixel receives the same terms in the same order as on one thread: the same image, bit
// for bit.
class HierarchicalTensor {
 public:
  HierarchicalTensor() = default;
  HierarchicalTensor(int width, int height, int channels);

  int width() const { return tree_.width(); }
  int height() const { return tree_.height(); }
  int channels() const { return channels_; }
  int64_t rays() const { return tree_.rays(); }
  const BlockTree& tree() const { return tree_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  const Node& node(int32_t i) const { return nodes_[size_t(i)]; }
  const std::vector<float>& factors() const { return factors_; }
  // Why the acquisition that made the tensor doubts it (its guard, or a validation whose noise
  // check failed: AcquisitionResult::suspect_reason); empty when nothing is doubted. The file
  // keeps it.
  const std::string& suspect() const { return suspect_; }
  void set_suspect(std::string reason) { suspect_ = std::move(reason); }

  // Factor views of a rank-1 or unresolved node: u is |a| x channels, v is |b| x channels.
  Image U(int32_t node) const;
  Image V(int32_t node) const;
  // Value of a pixel node (one per channel).
  Eigen::RowVectorXd PixelValue(int32_t node) const;

  // --- Building (used by the acquisition engine and the file reader) ---

  // Appends `count` children of `parent` (blocks given), unresolved and without factors; marks
  // the parent subdivided and releases its factors. Returns the index of the first child.
  int32_t Subdivide(int32_t parent, const std::vector<std::pair<BlockId, BlockId>>& children);
  // Sets a node's rank-1 factors (u: |a| x C, v: |b| x C) and kind (kRank1 or kUnresolved).
  void SetRank1(int32_t node, const Image& u, const Image& v, NodeKind kind);
  // Turns an unresolved node into a rank-1 leaf, keeping its estimate as the factors.
  void Resolve(int32_t node);
  void SetPixel(int32_t node, const Eigen::RowVectorXd& value);
  void SetEmpty(int32_t node);
  // Restores a node array and factor pool verbatim (file reader); validated by Validate().
  void Assign(std::vector<Node> nodes, std::vector<float> factors);
  // Checks the structure: blocks in range, children covering their parent, factor offsets and
  // sizes in range, all factors finite. Throws std::runtime_error naming the first fault.
  void Validate() const;

  // --- Rendering ---

  // T p for a pattern over the whole ray space (rays x channels, or rays x 1 for white light).
  // include_unresolved: also render the estimates of unresolved nodes (the progressive
  // approximation); without it only leaves count (the "known transport").
  Image Render(const Image& pattern, bool include_unresolved = true) const;
  // Adds T p to `out` (rays x channels) for the pixels inside `roi`. Pruning works on blocks:
  // pixels outside `roi` that share a leaf's camera block with it receive partial sums.
  void RenderInto(const Image& pattern, const Coverage& roi, bool include_unresolved,
                  Image& out) const;
  // Incremental update after the pattern changed only inside `changed`: adds T (delta) to
  // `out`, where `delta` is new pattern minus old pattern (zero outside `changed`). Touches only
  // nodes whose projector block (or camera block, for the mirrored half) meets `changed`.
  void RenderDelta(const Image& delta, const Block& changed, Image& out) const;
  // The dual image p^T T (a row, laid out as an image): from the same storage, with the roles of
  // the camera and projector factors exchanged.
  Image RenderTranspose(const Image& pattern) const;

  // Bytes of leaf data: 4 bytes per stored factor value (float32), as written to the file.
  int64_t storage_bytes() const;
  TensorCounts counts() const;

  // Parts of a full render, and the threads that render them: 0 (the default) is one per core,
  // at most kRenderParts. The image does not depend on the threads. Process-wide.
  static constexpr int kRenderParts = 4;
  // Threads pay only from this many factor values on (starting one costs tens of microseconds);
  // a smaller tensor renders its parts on the calling thread, to the same image.
  static constexpr size_t kThreadedFactors = size_t(1) << 16;
  static void SetRenderThreads(int threads);
  static int RenderThreads();

  // The leaves of a full render, in factor order (defined in the .cpp).
  struct RenderPlan;

 private:
  // Keeps the render plan across copies of the tensor; reads and writes are atomic, so const
  // calls on several threads may build it at once (one of the equal plans is kept).
  class PlanCache {
   public:
    PlanCache() = default;
    PlanCache(const PlanCache& other) : plan_(other.get()) {}
    PlanCache& operator=(const PlanCache& other) {
      set(other.get());
      return *this;
    }
    std::shared_ptr<const RenderPlan> get() const { return std::atomic_load(&plan_); }
    void set(std::shared_ptr<const RenderPlan> plan) const {
      std::atomic_store(&plan_, std::move(plan));
    }
    void reset() { set(nullptr); }

   private:
    mutable std::shared_ptr<const RenderPlan> plan_;
  };
  std::shared_ptr<const RenderPlan> Plan() const;
  void RenderPlanned(const Image& p, bool include_unresolved, Image& out) const;

  Image Broadcast(const Image& pattern) const;
  // Which quadrants of the ray image (the root's children) a thread of the tree walk writes to.
  struct Quadrants {
    std::vector<Block> blocks;  // the root's children
    unsigned mine = 0;          // bit q: this thread adds light to the pixels of blocks[q]
    // Whether the thread owns `b`: the root, or a block inside one of its quadrants.
    bool owns(const Block& b) const;
  };
  // `part`: the quadrants this walk writes to (null: all of them, on the calling thread).
  void RenderNode(int32_t i, const Image& p, const Coverage& lit, const Coverage& roi,
                  bool include_unresolved, bool transpose, Image& out,
                  const Quadrants* part = nullptr) const;
  int64_t FactorSize(const Node& n) const;

  BlockTree tree_;
  int channels_ = 0;
  std::vector<Node> nodes_;
  std::vector<float> factors_;
  int64_t garbage_ = 0;  // factor values of nodes that were since subdivided
  std::string suspect_;
  PlanCache plan_;  // reset by every change to the nodes or factors
};

}  // namespace sp::core

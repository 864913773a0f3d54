#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/engine/measurement.h"
#include "core/engine/method.h"
#include "core/engine/rank1_test.h"
#include "core/engine/light_classes.h"
#include "core/tensor/hierarchical_tensor.h"

namespace sp::core {

// Which levels leave one child of every block they need unlit (AcquisitionOptions::unlit_child).
// The unlit child, the brightest under the floodlit image, is measured without a pattern: its
// image over each region is its block's image there (as the block's pending estimate holds it,
// from one level up) less its lit siblings'. It carries the noise of all those images, and the
// estimates made from it carry that noise on (docs/ENGINE.md, "The unlit child").
enum class UnlitChild {
  kNever,  // every child lit (the paper); small scenes may then take more than n patterns
  // Only at a level that would otherwise take more patterns than sum (m - 1) over the blocks
  // whose m children it needs: then no acquisition takes more patterns than brute force's n
  // (unless a block's image saturated: its children are all lit).
  kWhenNeeded,
  kAlways,  // every level: the fewest patterns, where the extra noise is affordable
};

// What the engine does when its guard fires (AcquisitionOptions::guard).
enum class GuardAction {
  kReport,   // mark the result suspect and go on as the tests decided
  kTighten,  // mark it suspect, and split (or keep measuring) what the guard doubts
  kStop,     // mark it suspect and stop after the level
};

// The most threads an acquisition's tests run on (AcquisitionOptions::threads).
constexpr int kMostThreads = 8;

// Options of a hierarchical acquisition.
struct AcquisitionOptions {
  Method method = Method::kSymmetric;  // kSymmetric or kDual
  Rank1TestOptions test;       // the rank-1 test (tolerance, noise-aware or RMS)
  // Significance, in standard deviations, that a block's energy must reach to be kept (below it
  // the block is an empty leaf), and that a sum must reach before the engine divides by it.
  double empty_significance = 3.0;
  // Relative precision floor: a noise of this fraction of the brightest floodlit value is
  // assumed on every pixel, so noise-free data still has a defined floor (float rounding).
  double precision_floor = 1e-9;
  // Children of a split node that are below the noise one by one but significant together are
  // kept at the parent's estimate, scaled to their measured total, instead of being culled.
  // Off by default: on the foreign family it conserves floodlit light but puts it in the
  // parent's shape, which is wrong off the diagonal (docs/ENGINE.md, "Culled light").
  bool keep_dim_light = false;
  // The children of a split node take their images (c over a_i, r over b_j) shrunk toward the
  // parent's estimate of them by the James-Stein rule, which lowers their expected squared error
  // whatever the scene (false: the measured images as they are; docs/ENGINE.md, "Shrinkage").
  // It weighs misfit by the noise model, so only the noise-aware rank-1 test uses it.
  bool shrink_children = true;
  // Shrinkage pulls a group of images toward the parent's prediction scaled to their measured
  // total (James-Stein toward a fitted scale, d - 3 degrees of freedom), so that only their
  // profile is shrunk: the total is measured far better than the pixels, and near the noise
  // floor the unscaled rule pulls every child toward the parent's total and the tensor's energy
  // with it (docs/ENGINE.md, "Shrinkage"). False: toward the prediction as it is.
  bool shrink_keeps_totals = true;
  // Off the diagonal, each side of an unresolved node's estimate (c over a, r over b) is scaled
  // so that its sum is s, the two sums combined by their noise: the estimate's total then
  // follows the better-measured side instead of the noisier one, and a side whose own sum is
  // not significant is spread evenly (docs/ENGINE.md, "Both sides to one total").
  bool rescale_sides = true;
  // When a level leaves one child of each block unlit (UnlitChild). Never by default: through
  // the virtual lab it costs patterns and error (docs/ENGINE.md, "The unlit child").
  UnlitChild unlit_child = UnlitChild::kNever;
  // After DSatur, recolour G^2 by iterated greedy while its colours stand above the clique
  // bound (ScheduleLitBlocks). It never takes more patterns at that level, but a level packed
  // tighter can cost more at the next ones, and over the two-plane scenes it does not pay, so
  // it is off (docs/ENGINE.md, "Colouring"; ablation_bench).
  bool recolour = false;
  // T >= 0, so the light of a pending node's child pairs (a_i, b_j) is bounded by the sums of
  // the node's own images over a_i (c) and over b_j (r). Child rows and columns whose sums are
  // below the noise, as long as their total stays below it too, are left out before the level
  // is scheduled: their pairs are empty leaves, they are no edges of G, and the lit blocks are
  // observed only where pairs remain (docs/ENGINE.md, "Bounds"). Symmetric method with every
  // child lit (unlit_child kNever) only.
  bool prune_by_bounds = false;
  int max_levels = -1;         // stop after this many levels below level 0 (-1: until done)
  // Pattern budget (-1: none): a level whose schedule would take the total above it is not
  // captured; its unresolved nodes keep their coarse estimates (rank-1 from the parent's sums).
  int64_t max_patterns = -1;
  // The guard on the noise model, against a claimed noise that is too large: the floodlit
  // image varying from pixel to pixel less than that noise would (AcquisitionResult::
  // floodlit_noise_ratio above 16), or a diagonal block of 64 rays or more, which holds the
  // direct light of its rays that no rank-1 product and no empty leaf can stand for, accepted as
  // rank 1 or culled as empty although the floodlit image over its rays has real structure
  // (judged without the noise model: a contrast above 5% that is spatially coherent). Either
  // marks the result suspect. Quiet on every built-in scene and on the foreign family
  // (docs/ENGINE.md, "The guard").
  GuardAction guard = GuardAction::kTighten;
  // Threads for the rank-1 tests and the children's estimates (0: one per core, at most
  // kMostThreads). The tensor is the same, bit for bit, on any number of them; the renders take
  // theirs from HierarchicalTensor::SetRenderThreads.
  int threads = 0;
  bool evaluate_error = true;  // error by class of light after each level, with ground truth
  LightProbeOptions probes;    // the probes of that error (core/engine/light_classes.h)
  void Check() const;
};

// Where a level's engine time went, seconds. The phases cover all but the bookkeeping between
// them; capture and the error evaluation are not engine time.
struct EnginePhases {
  double plan_s = 0;           // the blocks to light, their regions and G (steps 1-2)
  double schedule_s = 0;       // colouring G^2 (step 3)
  // Each pattern's renders (step 4): its predicted image, for the exposure plan, and the known
  // leaves' light over its observed regions. They are made while the pattern before it is
  // captured, so this is only the wait for what that capture did not cover.
  double predict_s = 0;
  double subtract_s = 0;       // the known light taken off the observed regions (step 4)
  double test_s = 0;           // rank-1 tests, shrinkage, settling, subdivision (steps 5-6)
  double missing_light_s = 0;  // the floodlit rendering behind missing_light
  EnginePhases& operator+=(const EnginePhases& o) {
    plan_s += o.plan_s;
    schedule_s += o.schedule_s;
    predict_s += o.predict_s;
    subtract_s += o.subtract_s;
    test_s += o.test_s;
    missing_light_s += o.missing_light_s;
    return *this;
  }
};

// What one level did (the paper's Fig. 9, plus timing and error).
struct LevelStats {
  int level = 0;
  int64_t patterns = 0;          // images captured (= colours of G^2)
  int64_t lit_blocks = 0;        // blocks lit (vertices of the conflict graph)
  int64_t derived_blocks = 0;    // children needed but not lit, derived (unlit_child);
                                 // also vertices of the conflict graph, as regions
  int64_t conflict_edges = 0;    // edges of G
  int64_t square_edges = 0;      // edges of G^2
  // The colouring behind `patterns`: a clique of G^2 (no schedule of this level can take fewer
  // patterns than its size) and the colours DSatur found before iterated greedy recoloured it.
  int64_t clique_bound = 0;
  int64_t dsatur_colours = 0;
  int64_t pruned = 0;            // child pairs left out by their bounds (prune_by_bounds), as
                                 // empty leaves; also counted in `empty`
  int64_t tested = 0;            // unresolved nodes tested at this level
  int64_t rank1 = 0;             // nodes that became rank-1 leaves (tested, or one ray wide)
  int64_t empty = 0;             // new nodes found below the noise floor
  int64_t dim_kept = 0;          // new leaves below the noise one by one but kept together
  int64_t pixel = 0;             // new single-entry leaves
  int64_t subdivided = 0;        // tested nodes that were split
  int64_t coarse = 0;            // nodes kept at their coarse estimate (dual: children below
                                 // noise; any method: the pattern budget was reached)
  int64_t unresolved = 0;        // nodes left for the next level
  // Values of this level's captures that saturated at every exposure (Capture::saturated). In
  // an observed region each is replaced by what the parent's estimate predicts for it, and it
  // enters no test, no shrinkage and no leaf as a measurement.
  int64_t saturated = 0;
  // Diagonal blocks of 64 rays or more that the tests accepted as rank 1 or culled as empty
  // although the floodlit image over them has real structure (AcquisitionOptions::guard).
  int64_t guarded = 0;
  double engine_s = 0;           // engine time (scheduling, subtraction, tests), no capture
  EnginePhases phases;           // engine_s by phase
  double capture_s = 0;          // simulated or real capture time of this level's images
  // After this level, with ground truth: the error by class of light, and its headline (the
  // worst class RMS but floodlit; -1 when there is no ground truth).
  ErrorByClass error;
  double relit_error = -1;
  int64_t storage_bytes = 0;     // leaf storage after this level
  // The share of the floodlit capture's total light that the tensor's floodlit rendering lacks
  // after this level (negative: it adds light). Empty leaves cut light away, and a culled
  // block's light leaks into the residuals of blocks lit with it later; both show here, within
  // the noise of one capture's sum. Needs no ground truth.
  double missing_light = 0;
};

// Progress within a level, reported after every captured pattern.
struct AcquisitionProgress {
  int level = 0;
  int64_t pattern = 0;            // 1-based index within the level
  int64_t level_patterns = 0;     // patterns in this level
  int64_t patterns_so_far = 0;    // over all levels
};

// The plan of one level, for inspection and for checking separability independently: the
// unresolved block pairs being measured (mirrors implied) and the blocks lit by each pattern.
struct LevelPlan {
  int level = 0;
  std::vector<std::pair<Block, Block>> unresolved;
  std::vector<std::vector<Block>> patterns;
  // Children needed but not lit: their images are their parent's image less their siblings'.
  std::vector<Block> derived;
  // Child pairs of the unresolved nodes left out by their bounds (prune_by_bounds), each also
  // standing for its mirror: known to be empty, so no edge of G and no observation needed.
  std::vector<std::pair<Block, Block>> pruned;
};

// Callbacks of an acquisition; all are called on the engine's thread and may be empty.
struct AcquisitionCallbacks {
  std::function<void(const LevelStats&)> on_level;
  std::function<void(const AcquisitionProgress&)> on_progress;
  std::function<void(const LevelPlan&)> on_plan;
  // After each completed level, just after on_level: a copy of the tensor so far (its leaves
  // plus the estimates of the unresolved nodes, the progressive approximation), the callee's to
  // keep while the engine goes on with its own. Copied only when set; the copy is far smaller
  // than the level's captures.
  std::function<void(int level, std::shared_ptr<const HierarchicalTensor> tensor)> on_tensor;
  // Polled between patterns; returning true stops the acquisition (it may block to pause).
  std::function<bool()> should_stop;
};

// The outcome of an acquisition. The tensor is complete, or (when stopped) holds the
// progressive approximation of the last completed level.
struct AcquisitionResult {
  std::shared_ptr<const HierarchicalTensor> tensor;
  std::vector<LevelStats> levels;
  int64_t patterns = 0;
  int64_t brute_force_patterns = 0;  // one pattern per projector ray
  int64_t storage_bytes = 0;
  ErrorByClass error;                // of the last level; see LevelStats::error
  double relit_error = -1;           // its headline; -1 without ground truth
  double engine_s = 0;
  int threads = 1;      // the engine's threads (AcquisitionOptions::threads resolved)
  EnginePhases phases;  // engine_s by phase, over all levels
  double capture_s = 0;
  bool complete = false;
  bool budget_reached = false;       // stopped by AcquisitionOptions::max_patterns
  double missing_light = 0;          // LevelStats::missing_light of the last level
  int64_t saturated = 0;             // LevelStats::saturated over all levels
  // The guard (AcquisitionOptions::guard): blocks it doubted over all levels, and whether the
  // result is suspect, with a sentence saying why and what was done.
  int64_t guarded = 0;
  bool guard_stopped = false;  // GuardAction::kStop ended the acquisition
  // The noise claimed for the floodlit capture over the most its own neighbour differences allow
  // (half their mean square, a bound that needs no model): about 1 or less when the claim is
  // right, 0 when nothing was compared. Above 16 the claim is overstated, and the guard acts:
  // suspect; tighten scales every variance down by this factor; stop ends after level 0.
  double floodlit_noise_ratio = 0;
  bool suspect = false;
  std::string suspect_reason;
};

// Measures the transport behind `measurement` hierarchically (ALGORITHM.md section 3): level 0
// floodlit, then per level G^2-scheduled patterns, known-transport subtraction, rank-1 tests,
// subdivision and empty culling. Runs on the calling thread; see AcquisitionController for a
// cancellable background run.
//
//   DenseMeasurement m(transport, {.noise_sigma = 1e-4});
//   AcquisitionResult r = Acquire(m, AcquisitionOptions{});
//   Image relit = r.tensor->Render(pattern);
//
// Throws MeasurementError when a capture fails or returns non-finite values.
AcquisitionResult Acquire(Measurement& measurement, const AcquisitionOptions& options,
                          const AcquisitionCallbacks& callbacks = {});

}  // namespace sp::core

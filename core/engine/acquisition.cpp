#include "core/engine/acquisition.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/base/check.h"
#include "core/base/parallel.h"
#include "core/engine/scheduler.h"

namespace sp::core {

void AcquisitionOptions::Check() const {
  CheckOption(Hierarchical(method), "method", "symmetric or dual", std::string(MethodName(method)));
  test.Check();
  probes.Check();
  CheckOption(empty_significance >= 0 && std::isfinite(empty_significance), "empty_significance",
              "a finite value >= 0", empty_significance);
  CheckOption(precision_floor >= 0 && precision_floor < 1, "precision_floor", "in [0, 1)",
              precision_floor);
  CheckOption(max_levels >= -1, "max_levels", "-1 (no limit) or >= 0", max_levels);
  CheckOption(max_patterns >= -1, "max_patterns", "-1 (no limit) or >= 0", max_patterns);
  CheckOption(threads >= 0, "threads", "0 (one per core) or more", threads);
  CheckOption(guard == GuardAction::kReport || guard == GuardAction::kTighten ||
                  guard == GuardAction::kStop,
              "guard", "report, tighten or stop", static_cast<int>(guard));
}

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// The measured sums of an unresolved node: c = T[a,b] 1 over a, r = T[b,a] 1 over b, with their
// noise variances, and s (their common total) per channel, set to 0 in every channel where it
// is not significantly positive, so that no estimate ever divides by noise.
struct Estimate {
  Image c, var_c;
  Image r, var_r;
  Eigen::RowVectorXd s;
  Eigen::RowVectorXd total, var_total;  // the measured total and its noise, before thresholding
  // 1 where c (r) holds the parent's prediction in place of a value that saturated; empty when
  // none did.
  Image sat_c, sat_r;
  // Some value of c or r saturated: they are then no block sums to derive an unlit child from
  // (AcquisitionOptions::unlit_child).
  bool clipped = false;
};

// An unlit child's image over `region`: its block's image there (the pending node `source`'s
// c, or its r) less its lit siblings'.
struct Derivation {
  BlockId block, child, region;
  size_t source;  // index in the pending nodes
  bool from_c;
};

// One observation: the residual image over region y while block x was lit.
struct Observation {
  Image value;
  Image variance;
  Image saturated;  // 1 where the capture saturated; empty when nothing did
};

// 1 / s per channel, 0 where s is not significant (the estimate c r^T / s has nothing there).
Eigen::RowVectorXd InverseTotals(const Estimate& e) {
  return (e.s.array() > 0).select(e.s.array().inverse(), 0.0).matrix();
}

bool Flagged(const Image& mask, Eigen::Index i, Eigen::Index ch) { return mask.size() > 0 && mask(i, ch) != 0; }

uint64_t Key(BlockId lit, BlockId region) {
  return (uint64_t(uint32_t(lit)) << 32) | uint32_t(region);
}

// Two unbiased measurements of one value (by symmetry, T[i,j] and T[j,i], or the two sums of a
// block), combined with the least variance: inverse-variance weights. Off the diagonal the two
// come from different captures and pixels, and their noise can differ by orders of magnitude
// (a dim pixel lit by a bright one, seen at the bright one, carries the bright pixel's shot
// noise); an even mean would give the worse one half the weight. A noise-free measurement is
// taken as it is.
struct Combined {
  double value = 0, variance = 0;
};
Combined Combine(double x, double var_x, double y, double var_y) {
  if (var_x > 0 && var_y > 0) {
    const double wx = 1 / var_x, wy = 1 / var_y;
    return {(wx * x + wy * y) / (wx + wy), 1 / (wx + wy)};
  }
  if (var_x > 0) return {y, 0.0};
  if (var_y > 0) return {x, 0.0};
  return {0.5 * (x + y), 0.0};
}
// The same, where a flagged side was not measured (it saturated, and holds a prediction): the
// other side alone, unless both are flagged.
Combined Combine(double x, double var_x, bool flagged_x, double y, double var_y, bool flagged_y) {
  if (flagged_x != flagged_y) return flagged_x ? Combined{y, var_y} : Combined{x, var_x};
  return Combine(x, var_x, y, var_y);
}

// What a node's rank-1 estimate c r^T / s predicts for the images of its child (a_i, b_j): c
// over a_i while b_j is lit, c[a_i] (r . 1_{b_j}) / s, and the mirror r over b_j; with the
// variances the parent's images give them (optional).
void PredictChild(const BlockTree& tree, const Node& n, const Estimate& parent, const Eigen::RowVectorXd& inv_s,
                  BlockId ai, BlockId bj, Image* pc, Image* pr, Image* var_pc = nullptr, Image* var_pr = nullptr) {
  const Block& a = tree.block(n.a);
  const Block& b = tree.block(n.b);
  const Block& a_i = tree.block(ai);
  const Block& b_j = tree.block(bj);
  const Image& r = n.diagonal() ? parent.c : parent.r;
  const Eigen::RowVectorXd frac_c = SumSubBlock(r, b, b_j).cwiseProduct(inv_s);
  const Eigen::RowVectorXd frac_r = SumSubBlock(parent.c, a, a_i).cwiseProduct(inv_s);
  // Cropped, then scaled in place: this runs for every child, and most children are pixels.
  *pc = CropSubBlock(parent.c, a, a_i);
  pc->array().rowwise() *= frac_c.array();
  *pr = CropSubBlock(r, b, b_j);
  pr->array().rowwise() *= frac_r.array();
  if (var_pc) {
    *var_pc = CropSubBlock(parent.var_c, a, a_i);
    var_pc->array().rowwise() *= frac_c.array().square();
  }
  if (var_pr) {
    *var_pr = CropSubBlock(n.diagonal() ? parent.var_c : parent.var_r, b, b_j);
    var_pr->array().rowwise() *= frac_r.array().square();
  }
}

// Replaces each flagged value by the prediction, or by the value itself where that is higher
// (a saturated value is a lower bound), with the prediction's variance: the capture's variance
// of a lower bound says only that the value is unknown, and a block holding one would pass for
// noise and be culled, although a saturated pixel is bright by definition. Returns the flags,
// or an empty image when none is set.
Image FillSaturated(const Image& flags, const Image& predicted, const Image& predicted_var, Image& value,
                    Image& variance) {
  if (flags.size() == 0 || !(flags.array() != 0).any()) return Image();
  const auto set = flags.array() != 0;
  value = set.select(predicted.cwiseMax(value), value);
  variance = set.select(predicted_var, variance);
  return flags;
}

// True when every child pair of the node has a single ray on a side: the children then become
// pixel or exact one-ray-wide leaves from the images of this level, without further patterns.
bool ChildrenAreTerminal(const BlockTree& tree, const Node& n) {
  const auto ca = tree.children(n.a), cb = tree.children(n.b);
  bool all_a = true, all_b = true;
  for (BlockId ai : ca) all_a = all_a && tree.block(ai).is_pixel();
  for (BlockId bj : cb) all_b = all_b && tree.block(bj).is_pixel();
  return all_a || all_b;
}

// The engine time of one level's phases (EnginePhases): End adds the time since the last phase
// ended to `phase` and starts the next; Restart leaves out what came between (a capture, the
// caller's callbacks), which is not engine time.
class PhaseClock {
 public:
  void End(double& phase) {
    const auto now = Clock::now();
    phase += Seconds(start_, now);
    start_ = now;
  }
  void Restart() { start_ = Clock::now(); }

 private:
  Clock::time_point start_ = Clock::now();
};

// What the steps of one level share, from its plan to its observations.
struct LevelWork {
  // The blocks to light (the vertices of the conflict graph G), their vertex indices, and the
  // regions to observe while each is lit.
  std::unordered_map<BlockId, int32_t> index_of;
  std::vector<BlockId> lit;
  std::vector<std::vector<BlockId>> regions;
  std::vector<std::pair<int32_t, int32_t>> unknown;  // child pairs of unknown transport: G's edges
  Schedule schedule;                                 // the colours of G^2: one pattern each
  std::unordered_map<BlockId, BlockId> unlit_of;     // block -> its unlit child
  std::vector<Derivation> derivations;               // the unlit children's images to make
  std::unordered_map<uint64_t, Observation> obs;     // Key(lit, region) -> the residual image
  // Per pending node, its child pairs left out by their bounds (prune_by_bounds), as
  // pruned[p][i * |children of b| + j]; empty: none.
  std::vector<std::vector<uint8_t>> pruned;
};

// Diagonal blocks of at least this many rays accepted as rank 1 over a structured floodlit image
// are what the guard looks at.
constexpr int64_t kGuardRays = 64;
// A claimed floodlit noise this many times the bound its neighbour differences set is overstated
// (right claims measure about 1 or less; demosaicing and resampling correlate neighbours and
// lower the bound, hence the margin).
constexpr double kOverstated = 16;

class Engine {
 public:
  Engine(Measurement& m, const AcquisitionOptions& o, const AcquisitionCallbacks& cb)
      : m_(m), o_(o), cb_(cb) {}

  AcquisitionResult Run();

 private:
  Capture CaptureChecked(Pattern pattern, int level);
  bool StopRequested() const { return cb_.should_stop && cb_.should_stop(); }
  void Level0(LevelStats& st);
  // One level below level 0, in named steps (docs/ENGINE.md, "One acquisition"): false when
  // it was stopped during its captures.
  bool RunLevel(int level, LevelStats& st);
  // 1-2: the blocks to light, the regions to observe while each is lit, and G's edges.
  void PlanLevel(LevelWork& w) const;
  // The child pairs of a pending node that its bounds leave out (prune_by_bounds), as
  // out[i * |children of b| + j]; empty when none is.
  std::vector<uint8_t> PrunedPairs(const Node& n, const Estimate& est) const;
  // 3: the colours of G^2 (the patterns), with one child of each block left unlit where the
  // options ask for it.
  void ScheduleLevel(LevelWork& w, LevelStats& st);
  // The pattern budget would be passed: every unresolved node keeps its coarse estimate.
  bool OverBudget(const LevelWork& w, LevelStats& st);
  void ReportPlan(int level, const LevelWork& w) const;  // AcquisitionCallbacks::on_plan
  // 4: each pattern captured, the known transport of the other lit blocks subtracted, per
  // region; false when stopped.
  bool CaptureLevel(int level, LevelWork& w, LevelStats& st, PhaseClock& clock);
  // 4, the unlit children: their images, the block's less its lit children's.
  void DeriveUnlit(LevelWork& w) const;
  // 5-6: the rank-1 test of every unresolved node; the ones that fail are split, their
  // children shrunk, culled, settled or left for the next level.
  void TestAndSplit(int level, const LevelWork& w, LevelStats& st);
  // What the tests say of pending node p, from the level's images alone (nothing is changed):
  // whether it is rank 1, and if not its children's estimates (measured, shrunk, with totals).
  struct Judgement {
    bool accept = false;
    bool children = false;  // pairs, dropped, kids and any_significant are set
    bool any_significant = false;
    std::vector<std::pair<BlockId, BlockId>> pairs, dropped;  // measured; left out by bounds
    std::vector<Estimate> kids;                              // one per measured pair
  };
  Judgement Judge(size_t p, const LevelWork& w) const;
  void Children(size_t p, const LevelWork& w, Judgement& j) const;
  // The judgement applied to the tensor: the guard, then a leaf, or the children settled.
  void Apply(int level, size_t p, const LevelWork& w, Judgement& j, LevelStats& st);
  // Sets e.s per channel: the total where it is significantly positive, else 0.
  void Totals(Estimate& e, bool diagonal) const;
  void RescaleSides(Estimate& e) const;
  bool Significant(Estimate& e, bool diagonal) const;
  void Settle(int32_t node, Estimate e, bool diagonal, LevelStats& st);
  void ShrinkChildren(const Node& n, const Estimate& parent, const Eigen::RowVectorXd& inv_s,
                      const std::vector<std::pair<BlockId, BlockId>>& pairs, std::vector<Estimate>& kids) const;
  void Finish(LevelStats& st, Clock::time_point start);
  double MissingLight() const;
  bool FloodlitStructured(const Block& a) const;
  double ClaimedOverNeighbourNoise(const Capture& f) const;
  // The guard on a diagonal node the tests accepted as rank 1 (or found empty): true when it
  // is to be measured further (GuardAction::kTighten).
  bool Guard(const Block& a, int level, bool empty, LevelStats& st);
  // sum (m - 1) over the blocks whose m children the pending nodes need: the most patterns a
  // level may take (RunLevel, step 3).
  int64_t DerivableBlocks() const;
  // The child of `x` not to light: the brightest under the floodlit image (the first of equals),
  // whose derived image's noise is then the smallest part of its light.
  BlockId UnlitChild(BlockId x) const;

  Measurement& m_;
  const AcquisitionOptions& o_;
  const AcquisitionCallbacks& cb_;
  std::shared_ptr<HierarchicalTensor> t_;
  std::vector<std::pair<int32_t, Estimate>> pending_, next_;
  double floor_var_ = 0;
  // Per-pixel weights of the rank-1 test: 1 / (floodlit value^2 + (1e-3 of the brightest)^2).
  Image contrast_;
  bool have_ref_ = false;
  ErrorReference ref_;
  double floodlit_total_ = 0;  // the floodlit capture's sum over pixels and channels
  Image flood_;                // the floodlit capture
  double capture_wall_s_ = 0;  // wall time inside the measurement during the current level
  double eval_wall_s_ = 0;
  int64_t patterns_ = 0;
  int level_ = 0;
  double noise_scale_ = 1;  // applied to every capture's variance (the guard's tightening)
  double floodlit_noise_ratio_ = 0;
  bool guard_stop_ = false;  // GuardAction::kStop fired: stop after this level
  std::string first_guarded_;  // "rays (x, y) 16 x 16, accepted as rank 1 at level 1"
  AcquisitionResult result_;
};

Capture Engine::CaptureChecked(Pattern pattern, int level) {
  pattern.sequence = patterns_;
  const auto t0 = Clock::now();
  Capture cap = m_.Acquire(pattern);
  capture_wall_s_ += Seconds(t0, Clock::now());
  if (noise_scale_ != 1) cap.variance *= noise_scale_;
  const int64_t n = int64_t(m_.width()) * m_.height();
  const std::string where = "capture " + std::to_string(patterns_ + 1) + " (level " +
                            std::to_string(level) + ")";
  if (cap.value.rows() != n || cap.value.cols() != m_.channels() ||
      cap.variance.rows() != n || cap.variance.cols() != m_.channels()) {
    throw MeasurementError(where + ": the image has the wrong size");
  }
  int64_t row = 0;
  int ch = 0;
  if (!AllFinite(cap.value, &row, &ch)) {
    throw MeasurementError(where + ": non-finite value at pixel (" + std::to_string(row % m_.width()) +
                           ", " + std::to_string(row / m_.width()) + "), channel " + std::to_string(ch) +
                           "; the capture was rejected and nothing entered the tensor");
  }
  if (!AllFinite(cap.variance, &row, &ch) || (cap.variance.array() < 0).any()) {
    throw MeasurementError(where + ": the noise variance is negative or non-finite");
  }
  if (cap.saturated.size() > 0 && (cap.saturated.rows() != n || cap.saturated.cols() != m_.channels()))
    throw MeasurementError(where + ": the saturation flags have the wrong size");
  ++patterns_;
  return cap;
}

// Off the diagonal, c r^T / s has the total (sum c)(sum r) / s, which follows the noisier of
// the two sums, while s combines them by their noise. Each side is scaled so that its sum is s:
// the estimate becomes s p_a p_b^T with the profiles p_a = c / sum c and p_b = r / sum r. A side
// whose own sum is not significant has no profile to speak of (its images are noise): it is
// spread evenly over its block.
void Engine::RescaleSides(Estimate& e) const {
  for (int k = 0; k < int(e.s.size()); ++k) {
    if (!(e.s[k] > 0)) continue;
    for (auto [side, var] : {std::pair<Image*, Image*>{&e.c, &e.var_c}, {&e.r, &e.var_r}}) {
      const double sum = side->col(k).sum(), sd = std::sqrt(var->col(k).sum());
      if (sum > 0 && sum > o_.empty_significance * sd) {
        const double g = e.s[k] / sum;
        side->col(k) *= g;
        var->col(k) *= g * g;
      } else {
        side->col(k).setConstant(e.s[k] / double(side->rows()));
      }
    }
  }
}

void Engine::Totals(Estimate& e, bool diagonal) const {
  // The total per channel and its noise; on a diagonal node c and r are one measurement.
  const int C = int(e.c.cols());
  e.s.resize(C);
  e.total.resize(C);
  e.var_total.resize(C);
  for (int k = 0; k < C; ++k) {
    const double sc = e.c.col(k).sum(), var_c = e.var_c.col(k).sum();
    const Combined both = diagonal ? Combined{sc, var_c} : Combine(sc, var_c, e.r.col(k).sum(), e.var_r.col(k).sum());
    const double s = both.value, var = both.variance;
    const bool significant = s > 0 && s > o_.empty_significance * std::sqrt(var);
    e.s[k] = significant ? s : 0.0;
    e.total[k] = s;
    e.var_total[k] = var;
  }
}

bool Engine::Significant(Estimate& e, bool diagonal) const {
  Totals(e, diagonal);
  return (e.s.array() > 0).any();
}

void Engine::Settle(int32_t node, Estimate e, bool diagonal, LevelStats& st) {
  const Node n = t_->node(node);
  const Block& a = t_->tree().block(n.a);
  const Block& b = t_->tree().block(n.b);
  const int C = t_->channels();
  if (!Significant(e, diagonal)) {
    if (diagonal && Guard(a, level_, true, st)) {
      // Kept: the total where it is positive, so that the estimate has something to divide by.
      for (int k = 0; k < C; ++k) e.s[k] = e.total[k] > 0 ? e.total[k] : 0.0;
    }
  }
  if (!(e.s.array() > 0).any()) {
    t_->SetEmpty(node);
    ++st.empty;
    return;
  }
  const Eigen::RowVectorXd keep = (e.s.array() > 0).cast<double>().matrix();
  if (a.is_pixel() && b.is_pixel()) {
    Eigen::RowVectorXd v = e.c.row(0);
    if (!diagonal)
      for (int k = 0; k < C; ++k)
        v[k] = Combine(e.c(0, k), e.var_c(0, k), Flagged(e.sat_c, 0, k), e.r(0, k), e.var_r(0, k), Flagged(e.sat_r, 0, k)).value;
    t_->SetPixel(node, v.cwiseProduct(keep));
    ++st.pixel;
    return;
  }
  if (o_.method == Method::kSymmetric && (a.is_pixel() || b.is_pixel())) {
    // One ray wide: T[a,b] is a single row (or column), exactly rank 1. By symmetry the image
    // taken while lighting the one-ray side is that row; no division is needed.
    Image u, v;
    if (a.is_pixel()) {
      u = keep;
      v = e.r * keep.asDiagonal();
    } else {
      u = e.c * keep.asDiagonal();
      v = keep;
    }
    t_->SetRank1(node, u, v, NodeKind::kRank1);
    ++st.rank1;
    return;
  }
  if (!diagonal && o_.rescale_sides) RescaleSides(e);
  // Unresolved: the estimate c r^T / s, split evenly as u = c / sqrt(s), v = r / sqrt(s).
  Eigen::RowVectorXd inv = Eigen::RowVectorXd::Zero(C);
  for (int k = 0; k < C; ++k)
    if (e.s[k] > 0) inv[k] = 1.0 / std::sqrt(e.s[k]);
  t_->SetRank1(node, e.c * inv.asDiagonal(), (diagonal ? e.c : e.r) * inv.asDiagonal(),
               NodeKind::kUnresolved);
  ++st.unresolved;
  next_.emplace_back(node, std::move(e));
}

// The children of a split node are measured images with known noise (c over a_i, r over b_j),
// and the parent's rank-1 estimate predicts each of them from independent, earlier images. Over
// a group of d measured values, the positive-part James-Stein estimate
// p + max(0, 1 - (d - 2) / z) (m - p), with z the misfit sum_i (m_i - p_i)^2 / var_i, has a lower
// expected squared error than the measured values m whatever the truth is (d >= 3, Gaussian
// noise): noise is pulled toward the prediction, and a misfit far above the noise (an edge the
// parent could not see) is kept almost whole. With shrink_keeps_totals the target is the
// prediction scaled to the group's measured total, beta p with beta = max(0, sum m) / sum p, and
// the rule takes d - 3: the estimate's total is then the measured one, which a sum over many
// pixels knows far better than z (dominated by the pixels' noise) can tell. The groups: the
// children that become leaves from this level's images alone (pixels, and in symmetric mode
// rows one ray wide) together, and each other child on its own (its c and r), so that one
// child's edge leaves the others shrunk.
void Engine::ShrinkChildren(const Node& n, const Estimate& parent, const Eigen::RowVectorXd& inv_s,
                            const std::vector<std::pair<BlockId, BlockId>>& pairs,
                            std::vector<Estimate>& kids) const {
  const BlockTree& tree = t_->tree();
  const bool symmetric = o_.method == Method::kSymmetric;
  // One measured vector of a child and the parent's prediction of it. kPixel: the pixel's one
  // value (off the diagonal, c and r combined by their noise).
  enum Side { kC, kR, kPixel };
  struct Part {
    size_t kid;
    Side side;
    Image predicted;
  };
  std::vector<std::vector<Part>> groups(1);  // groups[0]: the terminal children
  for (size_t k = 0; k < pairs.size(); ++k) {
    const Block& ai = tree.block(pairs[k].first);
    const Block& bj = tree.block(pairs[k].second);
    Image pc, pr;
    PredictChild(tree, n, parent, inv_s, pairs[k].first, pairs[k].second, &pc, &pr);
    const bool pixel = ai.is_pixel() && bj.is_pixel();
    if (pixel) {
      groups[0].push_back({k, kPixel, std::move(pc)});
    } else if (symmetric && (ai.is_pixel() || bj.is_pixel())) {
      // The leaf is the image over the wide side (Settle): r over b_j when a_i is one ray.
      if (ai.is_pixel()) groups[0].push_back({k, kR, std::move(pr)});
      else groups[0].push_back({k, kC, std::move(pc)});
    } else {
      groups.emplace_back();
      groups.back().push_back({k, kC, std::move(pc)});
      if (pairs[k].first != pairs[k].second) groups.back().push_back({k, kR, std::move(pr)});
    }
  }
  const int C = t_->channels();
  // A child's measured value; false where it was not measured (saturated: it holds the
  // prediction already, and stays out of the misfit).
  auto measured = [&](const Part& part, int64_t i, int ch, double& value, double& var) {
    const Estimate& e = kids[part.kid];
    const bool mirror = pairs[part.kid].first != pairs[part.kid].second;
    if (part.side == kPixel && mirror) {
      const bool fc = Flagged(e.sat_c, 0, ch), fr = Flagged(e.sat_r, 0, ch);
      const Combined pixel = Combine(e.c(0, ch), e.var_c(0, ch), fc, e.r(0, ch), e.var_r(0, ch), fr);
      value = pixel.value;
      var = pixel.variance;
      return !(fc && fr);
    }
    if (part.side == kR) {
      value = e.r(i, ch);
      var = e.var_r(i, ch);
      return !Flagged(e.sat_r, i, ch);
    }
    value = e.c(i, ch);
    var = e.var_c(i, ch);
    return !Flagged(e.sat_c, i, ch);
  };
  for (const std::vector<Part>& group : groups)
    for (int ch = 0; ch < C; ++ch) {
      // The group's measured and predicted totals: where the predicted one is positive, the
      // target is the prediction scaled to the measured total (to zero where that is not
      // positive).
      double sum_m = 0, sum_p = 0, var_m = 0;
      int64_t d = 0;
      for (const Part& part : group)
        for (int64_t i = 0; i < part.predicted.rows(); ++i) {
          double m = 0, var = 0;
          if (measured(part, i, ch, m, var) && var > 0) {
            sum_m += m;
            sum_p += part.predicted(i, ch);
            var_m += var;
            ++d;
          }
        }
      const bool scaled = o_.shrink_keeps_totals && d >= 4 && sum_p > 0;
      const double beta = scaled ? std::max(0.0, sum_m) / sum_p : 1.0;
      double z = 0;
      for (const Part& part : group)
        for (int64_t i = 0; i < part.predicted.rows(); ++i) {
          double m = 0, var = 0;
          if (measured(part, i, ch, m, var) && var > 0) {
            const double miss = m - beta * part.predicted(i, ch);
            z += miss * miss / var;
          }
        }
      // One parameter fitted (the scale) costs one degree of freedom: d - 3 in place of d - 2.
      const int64_t dof = scaled ? d - 3 : d - 2;
      if (dof < 1 || !(z > 0)) continue;
      const double keep = std::max(0.0, 1.0 - double(dof) / z);
      for (const Part& part : group) {
        Estimate& e = kids[part.kid];
        for (int64_t i = 0; i < part.predicted.rows(); ++i) {
          double m = 0, var = 0;
          if (!measured(part, i, ch, m, var)) continue;
          const double target = beta * part.predicted(i, ch);
          const double shrunk = target + keep * (m - target);
          if (part.side == kPixel) {
            e.c(0, ch) = shrunk;
            e.r(0, ch) = shrunk;
          } else if (part.side == kR) {
            e.r(i, ch) = shrunk;
          } else {
            e.c(i, ch) = shrunk;
            if (pairs[part.kid].first == pairs[part.kid].second) e.r(i, ch) = shrunk;
          }
        }
      }
    }
}

void Engine::Level0(LevelStats& st) {
  const int64_t n = int64_t(m_.width()) * m_.height();
  Capture f = CaptureChecked(Pattern::Full(Image::Ones(n, 1)), 0);
  st.patterns = 1;
  // Nothing predicts the floodlit image: a value saturated in it stays as its lower bound in the
  // root's estimate, which predicts too little there, so the test splits the nodes it touches
  // and the finer, dimmer images measure it again. Its variance is the precision floor, not the
  // lower bound's: a variance that says "unknown" would let the estimate pass any test.
  st.saturated = (f.saturated != 0).count();
  st.capture_s += f.simulated_s;
  const double fmax = f.value.cwiseAbs().maxCoeff();
  const double eps2 = (1e-3 * fmax) * (1e-3 * fmax);
  contrast_ = (f.value.array().square() + eps2).inverse().matrix();
  if (!(fmax > 0)) contrast_.setOnes();
  floor_var_ = (o_.precision_floor * fmax) * (o_.precision_floor * fmax);
  floodlit_total_ = f.value.sum();
  flood_ = f.value;
  floodlit_noise_ratio_ = ClaimedOverNeighbourNoise(f);
  if (floodlit_noise_ratio_ > kOverstated) {
    // The claim is impossible: the image varies from pixel to pixel less than its noise would.
    if (o_.guard == GuardAction::kStop) guard_stop_ = true;
    if (o_.guard == GuardAction::kTighten) {
      noise_scale_ = 1 / floodlit_noise_ratio_;
      f.variance *= noise_scale_;
    }
  }
  // By symmetry the floodlit image is both the column sums and the row sums of T.
  Estimate e;
  e.c = f.value;
  e.var_c = f.variance.array() + floor_var_;
  if (st.saturated > 0) e.var_c = (f.saturated != 0).select(floor_var_, e.var_c.array()).matrix();
  e.r = e.c;
  e.var_r = e.var_c;
  e.clipped = st.saturated > 0;
  Settle(0, std::move(e), true, st);
  pending_.swap(next_);
  next_.clear();
}

void Engine::PlanLevel(LevelWork& w) const {
  const BlockTree& tree = t_->tree();
  // 1. The blocks to light and the regions to observe for each.
  auto lit_index = [&](BlockId x) {
    auto [it, inserted] = w.index_of.emplace(x, int32_t(w.lit.size()));
    if (inserted) {
      w.lit.push_back(x);
      w.regions.emplace_back();
    }
    return it->second;
  };
  auto need = [&](int32_t v, BlockId region) {
    auto& r = w.regions[size_t(v)];
    for (BlockId y : r)
      if (y == region) return;
    r.push_back(region);
  };
  const bool prune = o_.prune_by_bounds && o_.method == Method::kSymmetric && o_.unlit_child == UnlitChild::kNever;
  if (prune) w.pruned.resize(pending_.size());
  for (size_t p = 0; p < pending_.size(); ++p) {
    const Node& n = t_->node(pending_[p].first);
    const auto ca = tree.children(n.a), cb = tree.children(n.b);
    std::vector<uint8_t> none;
    const std::vector<uint8_t>& out = prune ? (w.pruned[p] = PrunedPairs(n, pending_[p].second)) : none;
    auto kept = [&](size_t i, size_t j) { return out.empty() || !out[i * cb.size() + j]; };
    // A lit block is observed over a region only where some of its pairs remain.
    for (size_t j = 0; j < cb.size(); ++j)
      for (size_t i = 0; i < ca.size(); ++i)
        if (kept(i, j)) {
          need(lit_index(cb[j]), n.a);
          break;
        }
    if (!n.diagonal())
      for (size_t i = 0; i < ca.size(); ++i)
        for (size_t j = 0; j < cb.size(); ++j)
          if (kept(i, j)) {
            need(lit_index(ca[i]), n.b);
            break;
          }
    // 2. Every child pair (a_i, b_j) left has unknown transport: an edge of G.
    for (size_t i = 0; i < ca.size(); ++i)
      for (size_t j = 0; j < cb.size(); ++j)
        if (kept(i, j)) w.unknown.emplace_back(lit_index(ca[i]), lit_index(cb[j]));
  }
}

std::vector<uint8_t> Engine::PrunedPairs(const Node& n, const Estimate& est) const {
  const BlockTree& tree = t_->tree();
  const Block a = tree.block(n.a), b = tree.block(n.b);
  const auto ca = tree.children(n.a), cb = tree.children(n.b);
  const int C = int(est.c.cols());
  // The candidate lines: child rows a_i (their light is at most c summed over a_i) and, off the
  // diagonal, child columns b_j (at most r summed over b_j); on the diagonal a row also stands
  // for its mirrored column, so its light counts twice. A candidate is below the noise in
  // every channel.
  struct Line {
    bool row;
    size_t index;
    Eigen::RowVectorXd sum, var;
    double order;
  };
  std::vector<Line> lines;
  auto add = [&](bool row, size_t index, const Image& side, const Image& var, const Block& parent, BlockId child) {
    const Eigen::RowVectorXd s = SumSubBlock(side, parent, tree.block(child));
    const Eigen::RowVectorXd v = SumSubBlock(var, parent, tree.block(child));
    const double weight = n.diagonal() ? 2.0 : 1.0;
    double order = 0;
    for (int k = 0; k < C; ++k) {
      if (s[k] > o_.empty_significance * std::sqrt(v[k])) return;
      order += std::max(0.0, s[k]);
    }
    lines.push_back({row, index, weight * s.cwiseMax(0.0), weight * weight * v, order});
  };
  for (size_t i = 0; i < ca.size(); ++i) add(true, i, est.c, est.var_c, a, ca[i]);
  if (!n.diagonal())
    for (size_t j = 0; j < cb.size(); ++j) add(false, j, est.r, est.var_r, b, cb[j]);
  std::vector<uint8_t> out;
  if (lines.empty()) return out;
  // Their light together must stay below the noise too: the dimmest first, while the total
  // of what is left out is not significant in any channel.
  std::stable_sort(lines.begin(), lines.end(), [](const Line& x, const Line& y) { return x.order < y.order; });
  out.assign(ca.size() * cb.size(), 0);
  Eigen::RowVectorXd total = Eigen::RowVectorXd::Zero(C), var = total;
  for (const Line& l : lines) {
    const Eigen::RowVectorXd t = total + l.sum, v = var + l.var;
    bool significant = false;
    for (int k = 0; k < C; ++k) significant = significant || t[k] > o_.empty_significance * std::sqrt(v[k]);
    if (significant) break;
    total = t;
    var = v;
    for (size_t m = 0; m < (l.row ? cb.size() : ca.size()); ++m) {
      const size_t i = l.row ? l.index : m, j = l.row ? m : l.index;
      out[i * cb.size() + j] = 1;
      // On the diagonal, pair (a_i, a_j) is also pair (a_j, a_i).
      if (n.diagonal()) out[j * cb.size() + i] = 1;
    }
  }
  return out;
}

void Engine::ScheduleLevel(LevelWork& w, LevelStats& st) {
  // 3. Colour G^2 over the lit blocks: each colour is one pattern.
  // A level may take at most sum (m - 1) patterns over the blocks whose m children it needs.
  // Then the patterns so far plus sum (|block| - 1) over those blocks (what finishing ray by ray
  // could still take, each block's last ray derived from the block's own image) never grows; it
  // is n after the floodlit image, so no acquisition takes more than brute force's n. Leaving
  // one child of every block unlit keeps that bound (the level then lights sum (m - 1) blocks
  // at most): over region y, the unlit child's image is its block's own (the pending node's c
  // over a when the block is the node's b, its r over b when it is its a) less its lit siblings'.
  // A block whose image saturated has no sum to derive from: all of its children are lit.
  const bool always = o_.unlit_child == UnlitChild::kAlways;
  if (!always) w.schedule = ScheduleLitBlocks(int32_t(w.lit.size()), w.unknown, {}, o_.recolour, o_.threads);
  if (always || (o_.unlit_child == UnlitChild::kWhenNeeded &&
                 int64_t(w.schedule.patterns.size()) > DerivableBlocks())) {
    std::unordered_set<BlockId> clipped;
    for (const auto& [node, est] : pending_)
      if (est.clipped) {
        clipped.insert(t_->node(node).a);
        clipped.insert(t_->node(node).b);
      }
    auto derive = [&](BlockId block, BlockId region, size_t source, bool from_c) {
      if (clipped.count(block)) return;
      auto it = w.unlit_of.find(block);
      if (it == w.unlit_of.end()) it = w.unlit_of.emplace(block, UnlitChild(block)).first;
      w.derivations.push_back({block, it->second, region, source, from_c});
    };
    for (size_t p = 0; p < pending_.size(); ++p) {
      const Node& n = t_->node(pending_[p].first);
      derive(n.b, n.a, p, true);
      if (!n.diagonal()) derive(n.a, n.b, p, false);
    }
    std::vector<uint8_t> lit_flag(w.lit.size(), 1);
    for (const auto& [block, child] : w.unlit_of) lit_flag[size_t(w.index_of.at(child))] = 0;
    w.schedule = ScheduleLitBlocks(int32_t(w.lit.size()), w.unknown, lit_flag, o_.recolour, o_.threads);
    st.derived_blocks = int64_t(w.unlit_of.size());
  }
  st.lit_blocks = int64_t(w.lit.size()) - st.derived_blocks;
  st.conflict_edges = w.schedule.conflict_edges;
  st.square_edges = w.schedule.square_edges;
  st.clique_bound = w.schedule.clique_bound;
  st.dsatur_colours = w.schedule.dsatur_colours;
}

bool Engine::OverBudget(const LevelWork& w, LevelStats& st) {
  if (o_.max_patterns >= 0 && patterns_ + int64_t(w.schedule.patterns.size()) > o_.max_patterns) {
    // Over budget: keep what the parents' sums already say about every unresolved node.
    for (const auto& [node, est] : pending_) {
      t_->Resolve(node);
      ++st.coarse;
    }
    pending_.clear();
    result_.budget_reached = true;
    return true;
  }
  return false;
}

void Engine::ReportPlan(int level, const LevelWork& w) const {
  if (!cb_.on_plan) return;
  const BlockTree& tree = t_->tree();
  LevelPlan plan;
  plan.level = level;
  for (const auto& [node, est] : pending_)
    plan.unresolved.emplace_back(tree.block(t_->node(node).a), tree.block(t_->node(node).b));
  for (const auto& pat : w.schedule.patterns) {
    plan.patterns.emplace_back();
    for (int32_t v : pat) plan.patterns.back().push_back(tree.block(w.lit[size_t(v)]));
  }
  for (const auto& [block, child] : w.unlit_of) plan.derived.push_back(tree.block(child));
  for (size_t p = 0; p < w.pruned.size(); ++p) {
    if (w.pruned[p].empty()) continue;
    const Node& n = t_->node(pending_[p].first);
    const auto ca = tree.children(n.a), cb = tree.children(n.b);
    for (size_t i = 0; i < ca.size(); ++i)
      for (size_t j = n.diagonal() ? i : 0; j < cb.size(); ++j)
        if (w.pruned[p][i * cb.size() + j]) plan.pruned.emplace_back(tree.block(ca[i]), tree.block(cb[j]));
  }
  cb_.on_plan(plan);
}

bool Engine::CaptureLevel(int level, LevelWork& w, LevelStats& st, PhaseClock& clock) {
  const BlockTree& tree = t_->tree();
  const int W = m_.width(), H = m_.height();
  // 4. Capture each pattern and subtract the known transport of the other lit blocks. The
  // tensor does not change during the captures, so each pattern's renders (its predicted image
  // for the exposure plan, and the known leaves' light over its observed regions) are made on a
  // thread of their own while the pattern before it is captured, and its observations are cut
  // from its capture while the pattern after it is captured (on more than one engine thread);
  // only what they take beyond those captures is engine time.
  const int64_t level_patterns = int64_t(w.schedule.patterns.size());
  const bool predict = m_.wants_prediction();
  struct Renders {
    Pattern pattern;
    Image lit_image, known;
  };
  auto render = [&](int64_t k) {
    Renders r;
    std::vector<Block> blocks;
    const auto& members = w.schedule.patterns[size_t(k)];
    for (int32_t v : members) blocks.push_back(tree.block(w.lit[size_t(v)]));
    r.pattern = Pattern::Blocks(blocks);
    r.lit_image = r.pattern.Rasterize(W, H);
    if (predict) r.pattern.predicted = t_->Render(r.lit_image, true);
    std::vector<uint8_t> mask(size_t(int64_t(W) * H), 0);
    for (int32_t v : members)
      for (BlockId y : w.regions[size_t(v)]) {
        const Block& yb = tree.block(y);
        for (int yy = 0; yy < yb.h; ++yy)
          std::fill_n(mask.begin() + (int64_t(yb.y + yy) * W + yb.x), yb.w, uint8_t(1));
      }
    r.known = Image::Zero(int64_t(W) * H, t_->channels());
    t_->RenderInto(r.lit_image, Coverage(mask.data(), W, H), false, r.known);
    return r;
  };
  // Pattern k's observations: each region's capture less the known light, with its noise.
  using Observed = std::vector<std::pair<uint64_t, Observation>>;
  auto subtract = [&](int64_t k, Capture cap, Image known) {
    Observed out;
    const int64_t saturated = (cap.saturated != 0).count();
    const Image flags = saturated > 0 ? Image(cap.saturated.cast<double>()) : Image();
    for (int32_t v : w.schedule.patterns[size_t(k)])
      for (BlockId y : w.regions[size_t(v)]) {
        const Block& yb = tree.block(y);
        Observation o;
        o.value = CropToBlock(cap.value, W, yb) - CropToBlock(known, W, yb);
        o.variance = CropToBlock(cap.variance, W, yb).array() + floor_var_;
        if (flags.size() > 0) {
          Image f = CropToBlock(flags, W, yb);
          if ((f.array() != 0).any()) o.saturated = std::move(f);
        }
        out.emplace_back(Key(w.lit[size_t(v)], y), std::move(o));
      }
    return out;
  };
  auto keep = [&](Observed observed) {
    for (auto& [key, o] : observed) w.obs.emplace(key, std::move(o));
  };
  size_t observations = 0;
  for (const auto& members : w.schedule.patterns)
    for (int32_t v : members) observations += w.regions[size_t(v)].size();
  w.obs.reserve(w.obs.size() + observations);
  // On more than one thread, pattern k + 1's renders and pattern k - 1's subtraction run while
  // pattern k is captured.
  const bool ahead = result_.threads > 1;
  std::future<Renders> next;
  std::future<Observed> previous;
  if (ahead && level_patterns > 0) next = std::async(std::launch::async, render, int64_t(0));
  for (int64_t k = 0; k < level_patterns; ++k) {
    if (StopRequested()) return false;  // the futures are waited for as they go
    Renders r = ahead ? next.get() : render(k);
    if (ahead && k + 1 < level_patterns) next = std::async(std::launch::async, render, k + 1);
    clock.End(st.phases.predict_s);
    Capture cap = CaptureChecked(std::move(r.pattern), level);
    clock.Restart();  // the capture is not engine time
    st.capture_s += cap.simulated_s;
    ++st.patterns;
    st.saturated += (cap.saturated != 0).count();
    if (ahead) {
      if (previous.valid()) keep(previous.get());
      previous = std::async(std::launch::async, subtract, k, std::move(cap), std::move(r.known));
    } else {
      keep(subtract(k, std::move(cap), std::move(r.known)));
    }
    clock.End(st.phases.subtract_s);
    if (cb_.on_progress) cb_.on_progress({level, k + 1, level_patterns, patterns_});
    clock.Restart();  // nor is what the caller does with the progress
  }
  if (previous.valid()) keep(previous.get());
  clock.End(st.phases.subtract_s);
  return true;
}

void Engine::DeriveUnlit(LevelWork& w) const {
  const BlockTree& tree = t_->tree();
  // The unlit children's images: the block's image less its lit children's, with the noise of
  // all. A value made from a saturated one is flagged, and is not a lower bound as a saturated
  // value is (a difference of bounds bounds nothing): it is set to 0, so that it takes the
  // parent's prediction (FillSaturated) like any flagged value.
  for (const Derivation& d : w.derivations) {
    const Estimate& src = pending_[d.source].second;
    Observation o;
    o.value = d.from_c ? src.c : src.r;
    o.variance = d.from_c ? src.var_c : src.var_r;
    Image flags = d.from_c ? src.sat_c : src.sat_r;
    for (BlockId sibling : tree.children(d.block)) {
      if (sibling == d.child) continue;
      const Observation& part = w.obs.at(Key(sibling, d.region));
      o.value -= part.value;
      o.variance += part.variance;
      if (part.saturated.size() > 0) {
        if (flags.size() == 0) flags = Image::Zero(part.saturated.rows(), part.saturated.cols());
        flags = flags.cwiseMax(part.saturated);
      }
    }
    if (flags.size() > 0 && (flags.array() != 0).any()) {
      o.value = (flags.array() != 0).select(0.0, o.value);
      o.saturated = std::move(flags);
    }
    w.obs.emplace(Key(d.child, d.region), std::move(o));
  }
}

// The child pairs of pending node p that its bounds left out: their lit block may share a
// pattern with blocks whose light reaches the left-out sub-block, so an observation there is not
// the pair's, and stays out of the tests.
bool LeftOut(const LevelWork& w, size_t p, size_t i, size_t j, size_t children_of_b) {
  return !w.pruned.empty() && !w.pruned[p].empty() && w.pruned[p][i * children_of_b + j] != 0;
}

Engine::Judgement Engine::Judge(size_t p, const LevelWork& w) const {
  const BlockTree& tree = t_->tree();
  const int W = m_.width();
  Judgement j;
  if (o_.method != Method::kSymmetric) {  // dual photography has no rank-1 leaves
    Children(p, w, j);
    return j;
  }
  const Estimate& est = pending_[p].second;
  const Node& n = t_->node(pending_[p].first);
  const Block a = tree.block(n.a), b = tree.block(n.b);
  const auto ca = tree.children(n.a), cb = tree.children(n.b);
  const Eigen::RowVectorXd inv_s = InverseTotals(est);
  // The observation's excluded values: saturated ones, and the sub-blocks of `region` whose
  // pair with the lit block was left out (`of(m)` says whether sub-block m's is).
  auto excluded = [&](const Observation& o, const Block& region, const std::vector<BlockId>& parts,
                      const std::function<bool(size_t)>& of) {
    Image ex = o.saturated;
    for (size_t m = 0; m < parts.size(); ++m) {
      if (!of(m)) continue;
      if (ex.size() == 0) ex = Image::Zero(o.value.rows(), o.value.cols());
      const Block& part = tree.block(parts[m]);
      for (int y = part.y; y < part.y + part.h; ++y)
        ex.middleRows(int64_t(y - region.y) * region.w + (part.x - region.x), part.w).setOnes();
    }
    return ex;
  };
  // One piece of evidence per observed image (per lit child), each weighed by the contrast
  // over its region.
  std::vector<Rank1Evidence> per_child;
  const Image contrast_a = CropToBlock(contrast_, W, a);
  // Lighting b_j, the estimate predicts c (r . 1_bj) / s over a; and the mirror.
  for (size_t jj = 0; jj < cb.size(); ++jj) {
    const auto it = w.obs.find(Key(cb[jj], n.a));
    if (it == w.obs.end()) continue;  // every pair of b_j was left out
    const Observation& o = it->second;
    const Eigen::RowVectorXd frac =
        SumSubBlock(n.diagonal() ? est.c : est.r, b, tree.block(cb[jj])).cwiseProduct(inv_s);
    per_child.emplace_back();
    per_child.back().AddScaled(o.value, o.variance, est.c, est.var_c, frac, contrast_a,
                               excluded(o, a, ca, [&](size_t i) { return LeftOut(w, p, i, jj, cb.size()); }));
  }
  if (!n.diagonal()) {
    const Image contrast_b = CropToBlock(contrast_, W, b);
    for (size_t i = 0; i < ca.size(); ++i) {
      const auto it = w.obs.find(Key(ca[i], n.b));
      if (it == w.obs.end()) continue;
      const Observation& o = it->second;
      const Eigen::RowVectorXd frac = SumSubBlock(est.c, a, tree.block(ca[i])).cwiseProduct(inv_s);
      per_child.emplace_back();
      per_child.back().AddScaled(o.value, o.variance, est.r, est.var_r, frac, contrast_b,
                                 excluded(o, b, cb, [&](size_t jj) { return LeftOut(w, p, i, jj, cb.size()); }));
    }
  }
  Rank1Verdict verdict = Rank1JudgeAll(per_child, o_.test);
  // When every child is settled from the images just taken (single rays on a side: pixel or
  // exact one-ray-wide leaves), splitting costs no pattern and gives the block exactly: a rank-1
  // fit is then kept only where it is within noise (where it averages the noise of its pixels
  // away), never for being within tolerance.
  if (verdict.accept && !verdict.within_noise && ChildrenAreTerminal(tree, n)) verdict.accept = false;
  j.accept = verdict.accept;
  if (!j.accept) Children(p, w, j);
  return j;
}

void Engine::Children(size_t p, const LevelWork& w, Judgement& j) const {
  const BlockTree& tree = t_->tree();
  const Estimate& est = pending_[p].second;
  const Node& n = t_->node(pending_[p].first);
  const Block a = tree.block(n.a), b = tree.block(n.b);
  const auto ca = tree.children(n.a), cb = tree.children(n.b);
  const Eigen::RowVectorXd inv_s = InverseTotals(est);
  // The children measured (pairs, kids) and those left out by their bounds (empty leaves).
  for (size_t i = 0; i < ca.size(); ++i)
    for (size_t jj = n.diagonal() ? i : 0; jj < cb.size(); ++jj)
      (LeftOut(w, p, i, jj, cb.size()) ? j.dropped : j.pairs).emplace_back(ca[i], cb[jj]);
  j.kids.resize(j.pairs.size());
  for (size_t k = 0; k < j.pairs.size(); ++k) {
    const auto [ai, bj] = j.pairs[k];
    // c = T[a_i, b_j] 1: lit b_j, seen over a. r = T[b_j, a_i] 1: lit a_i, seen over b.
    const Observation& oc = w.obs.at(Key(bj, n.a));
    const Observation& orr = w.obs.at(Key(ai, n.b));
    Estimate& e = j.kids[k];
    e.c = CropSubBlock(oc.value, a, tree.block(ai));
    e.var_c = CropSubBlock(oc.variance, a, tree.block(ai));
    e.r = CropSubBlock(orr.value, b, tree.block(bj));
    e.var_r = CropSubBlock(orr.variance, b, tree.block(bj));
    if (oc.saturated.size() > 0 || orr.saturated.size() > 0) {
      // A saturated value is a lower bound, not a measurement: it takes the parent's prediction
      // (at least the bound), and is flagged so that shrinkage and the pixel leaves'
      // combination leave it out.
      Image pc, pr, var_pc, var_pr;
      PredictChild(tree, n, est, inv_s, ai, bj, &pc, &pr, &var_pc, &var_pr);
      if (oc.saturated.size() > 0)
        e.sat_c = FillSaturated(CropSubBlock(oc.saturated, a, tree.block(ai)), pc, var_pc, e.c, e.var_c);
      if (orr.saturated.size() > 0)
        e.sat_r = FillSaturated(CropSubBlock(orr.saturated, b, tree.block(bj)), pr, var_pr, e.r, e.var_r);
    }
  }
  for (Estimate& e : j.kids) e.clipped = e.sat_c.size() > 0 || e.sat_r.size() > 0;
  // Shrinkage weighs misfit by the noise model; the RMS test is for when that model is not
  // trusted, and then the images are kept as measured.
  if (o_.shrink_children && o_.test.kind == Rank1TestKind::kNoiseAware) ShrinkChildren(n, est, inv_s, j.pairs, j.kids);
  for (size_t k = 0; k < j.pairs.size(); ++k) {
    const bool significant = Significant(j.kids[k], j.pairs[k].first == j.pairs[k].second);  // sets s, total
    j.any_significant = j.any_significant || significant;
  }
  j.children = true;
}

void Engine::TestAndSplit(int level, const LevelWork& w, LevelStats& st) {
  // 5-6. The tests and the children's estimates read the level's images and change nothing, so
  // they run for a chunk of the pending nodes at a time on the engine's threads; what they
  // decided is then applied to the tensor in the nodes' order, which makes the tensor the same
  // on any number of threads. The chunk bounds the children's estimates held at once.
  constexpr size_t kChunk = 4096;
  const int threads = result_.threads;
  std::vector<Judgement> judged;
  for (size_t begin = 0; begin < pending_.size(); begin += kChunk) {
    const size_t end = std::min(pending_.size(), begin + kChunk);
    judged.assign(end - begin, Judgement{});
    // Runs of up to 32 nodes, but at least a few per thread: the coarse levels have few nodes,
    // each over many rays.
    const size_t grain = std::clamp<size_t>((end - begin) / (8 * size_t(threads)), 1, 32);
    ParallelFor(end - begin, threads, [&](size_t k) { judged[k] = Judge(begin + k, w); }, grain);
    for (size_t p = begin; p < end; ++p) Apply(level, p, w, judged[p - begin], st);
  }
}

void Engine::Apply(int level, size_t p, const LevelWork& w, Judgement& j, LevelStats& st) {
  const BlockTree& tree = t_->tree();
  const int32_t node = pending_[p].first;
  const Estimate& est = pending_[p].second;
  ++st.tested;
  const Node n = t_->node(node);  // a copy: Subdivide() grows the node array
  const Block a = tree.block(n.a), b = tree.block(n.b);
  bool accept = j.accept;
  if (accept && n.diagonal() && Guard(a, level, false, st)) accept = false;
  if (accept) {
    t_->Resolve(node);
    ++st.rank1;
    return;
  }
  if (!j.children) Children(p, w, j);  // accepted by the tests, doubted by the guard
  const std::vector<std::pair<BlockId, BlockId>>& pairs = j.pairs;
  std::vector<Estimate>& kids = j.kids;
  if (o_.method != Method::kSymmetric && !j.any_significant) {
    // Dual photography below the noise floor: the node's light is real but none of its
    // children's is measurable on its own, so keep the coarse estimate instead of losing it.
    t_->Resolve(node);
    ++st.coarse;
    return;
  }
  std::vector<std::pair<BlockId, BlockId>> all = pairs;
  all.insert(all.end(), j.dropped.begin(), j.dropped.end());
  const int32_t first = t_->Subdivide(node, all);
  ++st.subdivided;
  for (size_t k = 0; k < j.dropped.size(); ++k) {
    t_->SetEmpty(first + int32_t(pairs.size() + k));
    ++st.empty;
    ++st.pruned;
  }
  const Eigen::RowVectorXd inv_s = InverseTotals(est);
  // With keep_dim_light, children below the noise one by one may hold significant light
  // together: the sum of their totals says how much light culling them all would remove.
  const int C = t_->channels();
  Eigen::RowVectorXd dim_scale = Eigen::RowVectorXd::Zero(C);  // of the parent's estimate
  if (o_.keep_dim_light) {
    Eigen::RowVectorXd dim_total = Eigen::RowVectorXd::Zero(C), dim_var = dim_total, dim_predicted = dim_total;
    for (size_t k = 0; k < pairs.size(); ++k) {
      if ((kids[k].s.array() > 0).any()) continue;
      const double mirror = pairs[k].first == pairs[k].second ? 1.0 : (n.diagonal() ? 2.0 : 1.0);
      dim_total += mirror * kids[k].total;
      dim_var += mirror * mirror * kids[k].var_total;
      // The parent's estimate of the child, c[a_i] r[b_j]^T / s, summed.
      dim_predicted += mirror * SumSubBlock(est.c, a, tree.block(pairs[k].first))
                                    .cwiseProduct(SumSubBlock(n.diagonal() ? est.c : est.r, b,
                                                              tree.block(pairs[k].second)))
                                    .cwiseProduct(inv_s);
    }
    for (int ch = 0; ch < C; ++ch)
      if (dim_total[ch] > 0 && dim_total[ch] > o_.empty_significance * std::sqrt(dim_var[ch]) &&
          dim_predicted[ch] > 0)
        dim_scale[ch] = dim_total[ch] / dim_predicted[ch];
  }
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto [ai, bj] = pairs[k];
    const int32_t child = first + int32_t(k);
    if ((kids[k].s.array() > 0).any() || !(dim_scale.array() > 0).any()) {
      Settle(child, std::move(kids[k]), ai == bj, st);
      continue;
    }
    // Kept at the parent's shape, scaled so that the dim children together hold their total.
    Eigen::RowVectorXd g = (dim_scale.cwiseProduct(inv_s).array().max(0.0)).sqrt().matrix();
    const Image u = CropSubBlock(est.c, a, tree.block(ai)) * g.asDiagonal();
    const Image v = CropSubBlock(n.diagonal() ? est.c : est.r, b, tree.block(bj)) * g.asDiagonal();
    if (tree.block(ai).is_pixel() && tree.block(bj).is_pixel()) {
      t_->SetPixel(child, u.row(0).cwiseProduct(v.row(0)));
      ++st.pixel;
    } else {
      t_->SetRank1(child, u, v, NodeKind::kRank1);
      ++st.rank1;
    }
    ++st.dim_kept;
  }
}

bool Engine::RunLevel(int level, LevelStats& st) {
  PhaseClock clock;
  LevelWork w;
  PlanLevel(w);
  clock.End(st.phases.plan_s);
  ScheduleLevel(w, st);
  clock.End(st.phases.schedule_s);
  if (OverBudget(w, st)) return true;
  ReportPlan(level, w);
  if (!CaptureLevel(level, w, st, clock)) return false;
  DeriveUnlit(w);
  TestAndSplit(level, w, st);
  pending_.swap(next_);
  next_.clear();
  clock.End(st.phases.test_s);
  return true;
}

int64_t Engine::DerivableBlocks() const {
  std::unordered_set<BlockId> sides;
  for (const auto& [node, est] : pending_) {
    sides.insert(t_->node(node).a);
    sides.insert(t_->node(node).b);
  }
  int64_t count = 0;
  for (const BlockId x : sides) count += int64_t(t_->tree().children(x).size()) - 1;
  return count;
}

BlockId Engine::UnlitChild(BlockId x) const {
  const BlockTree& tree = t_->tree();
  const int W = tree.width();
  BlockId best = -1;
  double most = -1;
  for (BlockId c : tree.children(x)) {
    const Block& b = tree.block(c);
    double sum = 0;
    for (int yy = b.y; yy < b.y + b.h; ++yy)
      for (int xx = b.x; xx < b.x + b.w; ++xx) sum += flood_.row(int64_t(yy) * W + xx).sum();
    if (sum > most) {
      most = sum;
      best = c;
    }
  }
  return best;
}

// True when the floodlit image over the rays of `a` has real structure, judged without the
// noise model (which the guard exists to doubt): in some channel, its RMS deviation from the
// mean is more than 5% of the mean, and that variation is spatially coherent, at least 4 times
// what independent pixel noise of the same neighbour differences would give (pixel noise makes
// the mean square neighbour difference twice the variance; a shading, a texture or an edge
// makes it much smaller). A texture that changes from pixel to pixel counts as no structure.
bool Engine::FloodlitStructured(const Block& a) const {
  const Image f = CropToBlock(flood_, m_.width(), a);
  if (a.w < 2 || a.h < 2) return false;
  for (Eigen::Index k = 0; k < f.cols(); ++k) {
    const auto col = f.col(k).array();
    const double mean = col.mean();
    const double var = (col - mean).square().mean();
    double diff2 = 0;
    int64_t pairs = 0;
    for (int y = 0; y < a.h; ++y)
      for (int x = 0; x < a.w; ++x) {
        const double v = f(int64_t(y) * a.w + x, k);
        if (x + 1 < a.w) diff2 += std::pow(v - f(int64_t(y) * a.w + x + 1, k), 2), ++pairs;
        if (y + 1 < a.h) diff2 += std::pow(v - f(int64_t(y + 1) * a.w + x, k), 2), ++pairs;
      }
    diff2 /= double(pairs);
    if (std::sqrt(var) > 0.05 * std::abs(mean) && 2 * var > 4 * diff2) return true;
  }
  return false;
}

// The noise claimed for the floodlit image against what its own pixels allow: independent noise
// of variance v makes the mean square difference of neighbouring pixels at least 2 v (structure
// only adds to it), so half of it bounds the noise from above without any model. Returns, for
// the worst channel, the claimed variance over that bound (over neighbour pairs of unflagged
// pixels whose claimed deviation is at least 1% of the image's mean, and whose values differ: a
// plateau of equal values is a clip or a uniform screen, not a measure of noise); 0 when nothing
// is compared.
double Engine::ClaimedOverNeighbourNoise(const Capture& f) const {
  const int W = m_.width(), H = m_.height();
  double worst = 0;
  for (Eigen::Index k = 0; k < f.value.cols(); ++k) {
    const double mean = f.value.col(k).cwiseAbs().mean();
    double diff2 = 0, claimed = 0;
    int64_t pairs = 0;
    auto add = [&](int64_t i, int64_t j) {
      const bool flagged = f.saturated.size() == f.value.size() && (f.saturated(i, k) || f.saturated(j, k));
      if (flagged || f.value(i, k) == f.value(j, k)) return;
      const double v = 0.5 * (f.variance(i, k) + f.variance(j, k));
      if (!(v >= 1e-4 * mean * mean)) return;
      diff2 += (f.value(i, k) - f.value(j, k)) * (f.value(i, k) - f.value(j, k));
      claimed += v;
      ++pairs;
    };
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int64_t i = int64_t(y) * W + x;
        if (x + 1 < W) add(i, i + 1);
        if (y + 1 < H) add(i, i + W);
      }
    if (pairs < 16) continue;
    const double bound = 0.5 * diff2 / double(pairs);
    worst = std::max(worst, bound > 0 ? (claimed / double(pairs)) / bound : 1e300);
  }
  return worst;
}

bool Engine::Guard(const Block& a, int level, bool empty, LevelStats& st) {
  if (a.size() < kGuardRays || !FloodlitStructured(a)) return false;
  ++st.guarded;
  if (first_guarded_.empty())
    first_guarded_ = "rays (" + std::to_string(a.x) + ", " + std::to_string(a.y) + ") " +
                     std::to_string(a.w) + " x " + std::to_string(a.h) + ", " +
                     (empty ? "culled as empty" : "accepted as rank 1") + " at level " +
                     std::to_string(level);
  if (o_.guard == GuardAction::kStop) guard_stop_ = true;
  return o_.guard == GuardAction::kTighten;
}

// The share of the floodlit capture's light that the tensor's floodlit rendering lacks. By
// symmetry the floodlit image is T 1; what empty leaves cut away (and what leaks from them into
// later residuals, which the leaves' own sums cannot tell) shows here, within the noise of one
// capture's sum, with no ground truth.
double Engine::MissingLight() const {
  if (!(floodlit_total_ > 0)) return 0.0;
  const Image flood = t_->Render(Image::Ones(t_->rays(), 1), true);
  return (floodlit_total_ - flood.sum()) / floodlit_total_;
}

void Engine::Finish(LevelStats& st, Clock::time_point start) {
  const auto t0 = Clock::now();
  if (have_ref_) {
    st.error = ref_.Evaluate(*t_);
    st.relit_error = st.error.headline;
  }
  eval_wall_s_ = Seconds(t0, Clock::now());
  const auto t1 = Clock::now();
  st.missing_light = MissingLight();  // engine work (it runs on a rig too), so in engine time
  st.phases.missing_light_s = Seconds(t1, Clock::now());
  st.engine_s = std::max(0.0, Seconds(start, Clock::now()) - capture_wall_s_ - eval_wall_s_);
  st.storage_bytes = t_->storage_bytes();
  result_.levels.push_back(st);
  result_.engine_s += st.engine_s;
  result_.phases += st.phases;
  result_.capture_s += st.capture_s;
  result_.saturated += st.saturated;
  if (cb_.on_level) cb_.on_level(st);
  if (cb_.on_tensor) cb_.on_tensor(st.level, std::make_shared<const HierarchicalTensor>(*t_));
}

AcquisitionResult Engine::Run() {
  o_.Check();
  if (m_.channels() != 1 && m_.channels() != 3)
    throw std::invalid_argument("the measurement must have 1 or 3 channels");
  t_ = std::make_shared<HierarchicalTensor>(m_.width(), m_.height(), m_.channels());
  have_ref_ = o_.evaluate_error && m_.has_ground_truth();
  if (have_ref_) ref_ = ErrorReference::From(m_, o_.probes);
  result_.brute_force_patterns = t_->rays();
  result_.threads = ThreadsFor(o_.threads, kMostThreads);

  bool complete = true;
  for (int level = 0; !(level > 0 && pending_.empty()); ++level) {
    if (o_.max_levels >= 0 && level > o_.max_levels) {
      complete = pending_.empty();
      break;
    }
    if (StopRequested()) {
      complete = false;
      break;
    }
    const auto start = Clock::now();
    capture_wall_s_ = 0;
    LevelStats st;
    st.level = level;
    level_ = level;
    if (level == 0) {
      Level0(st);
    } else if (!RunLevel(level, st)) {
      complete = false;
      break;
    }
    Finish(st, start);
    if (guard_stop_) {
      complete = false;
      result_.guard_stopped = true;
      break;
    }
  }
  result_.tensor = t_;
  result_.complete = complete && pending_.empty() && !result_.budget_reached;
  result_.patterns = patterns_;  // every image taken, including those of an abandoned level
  result_.storage_bytes = t_->storage_bytes();
  result_.missing_light = result_.levels.empty() ? 0.0 : result_.levels.back().missing_light;
  for (const LevelStats& l : result_.levels) result_.guarded += l.guarded;
  result_.floodlit_noise_ratio = floodlit_noise_ratio_;
  std::vector<std::string> why;
  if (floodlit_noise_ratio_ > kOverstated) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", floodlit_noise_ratio_);
    why.push_back(
        std::string("the floodlit image varies from pixel to pixel less than its claimed noise "
                    "would: the claimed variance is ") + ratio +
        "x the most its neighbour differences allow" +
        (o_.guard == GuardAction::kTighten ? " (every variance was scaled down by that factor)"
         : o_.guard == GuardAction::kStop  ? " (the acquisition stopped after level 0)"
                                           : ""));
  }
  if (result_.guarded > 0)
    why.push_back(
        std::to_string(result_.guarded) + " diagonal block" + (result_.guarded == 1 ? "" : "s") +
        " of 64 rays or more passed as rank 1 or empty within the claimed noise, although the "
        "floodlit image over " + (result_.guarded == 1 ? "it" : "them") +
        " has real structure (first: " + first_guarded_ + ")" +
        (o_.guard == GuardAction::kTighten ? " (they were measured further)"
         : o_.guard == GuardAction::kStop  ? " (the acquisition stopped there)"
                                           : ""));
  if (!why.empty()) {
    result_.suspect = true;
    for (const std::string& w : why) result_.suspect_reason += (result_.suspect_reason.empty() ? "" : "; ") + w;
    result_.suspect_reason += ": the claimed noise is too large (measure the camera's noise)";
    t_->set_suspect(result_.suspect_reason);
  }
  if (!result_.levels.empty()) {
    result_.error = result_.levels.back().error;
    result_.relit_error = result_.levels.back().relit_error;
  }
  return result_;
}

}  // namespace

AcquisitionResult Acquire(Measurement& measurement, const AcquisitionOptions& options,
                          const AcquisitionCallbacks& callbacks) {
  Engine engine(measurement, options, callbacks);
  return engine.Run();
}

}  // namespace sp::core

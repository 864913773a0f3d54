// The acquisition engine on dense transports of known structure.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/engine/forwarding_measurement.h"
#include "core/engine/light_classes.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"
#include "tests/core/fixtures.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

// Adds noise of `sd` (and says so in the variance) to some rays of every capture: a bright
// pixel's shot noise, or a part of the sensor that is noisier than the rest.
class NoisyRays : public ForwardingMeasurement {
 public:
  NoisyRays(Measurement& inner, std::vector<int64_t> rays, double sd)
      : ForwardingMeasurement(inner), rays_(std::move(rays)), sd_(sd) {}
  Capture Acquire(const Pattern& p) override {
    Capture c = inner().Acquire(p);
    for (const int64_t ray : rays_)
      for (Eigen::Index ch = 0; ch < c.value.cols(); ++ch) {
        c.value(ray, ch) += sd_ * noise_(rng_);
        c.variance(ray, ch) += sd_ * sd_;
      }
    return c;
  }

 private:
  std::vector<int64_t> rays_;
  double sd_;
  std::mt19937_64 rng_{sp::test::kSeed};
  std::normal_distribution<double> noise_;
};

AcquisitionResult Run(const DenseTransport& t, double noise_sigma = 0, double tolerance = 0.1,
                      AcquisitionCallbacks cb = {}) {
  DenseMeasurementOptions mo;
  mo.noise_sigma = noise_sigma;
  mo.seed = sp::test::kSeed;
  DenseMeasurement m(t, mo);
  AcquisitionOptions o;
  o.test.tolerance = tolerance;
  return Acquire(m, o, cb);
}

double FloodMax(const DenseTransport& t) {
  return DenseMeasurement(t, {}).Exact(Image::Ones(t.rays(), 1)).maxCoeff();
}

// A bright blurred diagonal and two dim off-diagonal patches: most block pairs hold no light,
// which the non-negativity bounds see from the parents' images.
DenseTransport SparseGlow(int w, int h) {
  DenseTransport t;
  t.width = w;
  t.height = h;
  const int64_t n = t.rays();
  Eigen::MatrixXf m = Eigen::MatrixXf::Zero(n, n);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) {
      const int dx = int(i % w - j % w), dy = int(i / w - j / w);
      if (std::abs(dx) <= 1 && std::abs(dy) <= 1) m(i, j) = (dx == 0 && dy == 0) ? 1.0f : 0.15f;
    }
  auto patch = [&](int x0, int y0, int x1, int y1, float v) {  // rays in [x0,x0+3]x[y0,y0+3] to [x1..]
    for (int a = 0; a < 16; ++a)
      for (int b = 0; b < 16; ++b) {
        const int64_t i = int64_t(y0 + a / 4) * w + x0 + a % 4, j = int64_t(y1 + b / 4) * w + x1 + b % 4;
        m(i, j) += v;
        m(j, i) += v;
      }
  };
  patch(1, 1, 10, 9, 0.02f);
  patch(9, 2, 3, 11, 0.01f);
  t.channel.push_back(m);
  return t;
}

bool TensorFinite(const HierarchicalTensor& t) {
  for (float f : t.factors())
    if (!std::isfinite(f)) return false;
  return true;
}

// Independent separability check of one level's plan, from rectangles alone: for every pattern,
// every lit block x needed over a region y, and every other lit block x' of the same pattern,
// the transport between y and x' must not lie in any unresolved pair (A, B) or its mirror.
// Also each needed block is lit exactly once, or never when the plan derives it (then all its
// siblings are lit, and it is the only child of its parent derived), and the blocks of a pattern
// are disjoint.
struct Halves {
  static std::vector<Block> Split(const Block& b) {
    std::vector<Block> out;
    const int w0 = b.w > 1 ? (b.w + 1) / 2 : b.w, h0 = b.h > 1 ? (b.h + 1) / 2 : b.h;
    for (int iy = 0; iy < (b.h > 1 ? 2 : 1); ++iy)
      for (int ix = 0; ix < (b.w > 1 ? 2 : 1); ++ix)
        out.push_back(Block{b.x + ix * w0, b.y + iy * h0, ix ? b.w - w0 : w0, iy ? b.h - h0 : h0});
    return out;
  }
};

QString CheckSeparable(const LevelPlan& plan) {
  // Pairs known empty by their bounds (either way round).
  auto inside = [](const Block& outer, const Block& inner) {
    return inner.x >= outer.x && inner.y >= outer.y && inner.x + inner.w <= outer.x + outer.w &&
           inner.y + inner.h <= outer.y + outer.h;
  };
  auto pruned = [&](const Block& cam, const Block& proj) {
    for (const auto& [p, q] : plan.pruned)
      if ((inside(p, cam) && inside(q, proj)) || (inside(q, cam) && inside(p, proj))) return true;
    return false;
  };
  // Needed observations: lit child of B over each child of A whose pair with it is not known
  // empty, and lit child of A over the children of B likewise.
  struct Need {
    Block lit, region;
  };
  std::vector<Need> needs;
  for (const auto& [a, b] : plan.unresolved) {
    for (const Block& bj : Halves::Split(b))
      for (const Block& ai : Halves::Split(a))
        if (!pruned(ai, bj)) needs.push_back({bj, ai});
    if (!(a == b))
      for (const Block& ai : Halves::Split(a))
        for (const Block& bj : Halves::Split(b))
          if (!pruned(ai, bj)) needs.push_back({ai, bj});
  }
  // Unknown transport between camera block `cam` and projector block `proj` (children-level
  // blocks): inside an unresolved pair, and not in one of its pairs known empty.
  auto unknown = [&](const Block& cam, const Block& proj) {
    for (const auto& [a, b] : plan.unresolved)
      if ((cam.intersects(a) && proj.intersects(b)) || (cam.intersects(b) && proj.intersects(a)))
        if (!pruned(cam, proj)) return true;
    return false;
  };
  std::vector<int> times(needs.size(), 0);
  for (size_t k = 0; k < plan.patterns.size(); ++k) {
    const auto& pat = plan.patterns[k];
    for (size_t i = 0; i < pat.size(); ++i)
      for (size_t j = i + 1; j < pat.size(); ++j)
        if (pat[i].intersects(pat[j])) return QString("pattern %1 lights overlapping blocks").arg(k);
    for (size_t n = 0; n < needs.size(); ++n) {
      bool lit = false;
      for (const Block& x : pat) lit = lit || x == needs[n].lit;
      if (!lit) continue;
      ++times[n];
      for (const Block& other : pat) {
        if (other == needs[n].lit) continue;
        if (unknown(needs[n].region, other))
          return QString("level %1 pattern %2: block (%3,%4 %5x%6) contaminates an observation")
              .arg(plan.level).arg(k).arg(other.x).arg(other.y).arg(other.w).arg(other.h);
      }
    }
  }
  auto derived = [&](const Block& x) {
    for (const Block& d : plan.derived)
      if (d == x) return true;
    return false;
  };
  for (size_t n = 0; n < needs.size(); ++n) {
    const int expected = derived(needs[n].lit) ? 0 : 1;
    if (times[n] != expected)
      return QString("level %1: a needed block is lit %2 times").arg(plan.level).arg(times[n]);
  }
  // A derived block's siblings (the other halves of the needed block it belongs to) are lit.
  for (const auto& [a, b] : plan.unresolved)
    for (const Block& side : {a, b}) {
      int unlit = 0;
      for (const Block& child : Halves::Split(side)) unlit += derived(child) ? 1 : 0;
      if (unlit > 1)
        return QString("level %1: %2 children of one block derived").arg(plan.level).arg(unlit);
    }
  return {};
}

SceneOptions SceneSize(int w, int h) {
  SceneOptions so;
  so.width = w;
  so.height = h;
  return so;
}

}  // namespace

class TestEngine : public QObject {
  Q_OBJECT
 private slots:
  void eachObservedImageIsJudgedOnItsOwn() {
    // Seven images the estimate fits, one it misses by 60%: pooled, the miss is diluted to 23%
    // of the signal (within the default 0.25); judged on its own, it fails.
    const Image fit = Image::Constant(16, 1, 1.0), var = Image::Constant(16, 1, 1e-12);
    std::vector<Rank1Evidence> images(8);
    for (int k = 0; k < 7; ++k) images[size_t(k)].Add(fit, fit, var);
    images[7].Add(fit, Image(fit * 0.4), var);
    Rank1TestOptions o;
    QVERIFY(!Rank1JudgeAll(images, o).accept);
    QVERIFY(std::abs(Rank1JudgeAll(images, o).misfit - 0.6) < 1e-12);
    o.per_child = false;
    QVERIFY(Rank1JudgeAll(images, o).accept);
    // Within noise, each image passes on its own.
    o.per_child = true;
    const Image noisy = Image::Constant(16, 1, 1.0);
    std::vector<Rank1Evidence> quiet(2);
    quiet[0].Add(noisy, Image(noisy * 0.4), Image::Constant(16, 1, 1.0));
    quiet[1].Add(noisy, noisy, Image::Constant(16, 1, 1.0));
    QVERIFY(Rank1JudgeAll(quiet, o).accept && Rank1JudgeAll(quiet, o).within_noise);
  }

  void noiseAllowanceIsOneTestPerNode() {
    // The chi-square bound is the quantile (Wilson-Hilferty): chi2 at 99.9% for 10 values is
    // 29.588 (tables); the normal approximation gives 10 (1 + 3.09 sqrt(0.2)) = 23.8.
    QVERIFY(std::abs(ChiSquareBound(10, 3.0902, true) - 29.588) < 0.3);
    QVERIFY(std::abs(ChiSquareBound(10, 3.0902, false) - 23.82) < 0.01);
    // Large counts: the two agree.
    QVERIFY(std::abs(ChiSquareBound(100000, 3, true) / ChiSquareBound(100000, 3, false) - 1) < 1e-4);
    // m images share one test's false-alarm rate Q(3) = 0.00135.
    QCOMPARE(SharedSignificance(3, 1), 3.0);
    for (int m : {2, 8, 16}) {
      const double z = SharedSignificance(3, m);
      QVERIFY(z > 3);
      QVERIFY(std::abs(0.5 * std::erfc(z / std::sqrt(2.0)) * m / (0.5 * std::erfc(3 / std::sqrt(2.0))) - 1) < 1e-9);
    }
    // A node judged on 8 images of 12 values each, its estimate exact and the noise Gaussian:
    // at the corrected bound it is split for noise alone about as often as one 3-sigma test
    // fails (0.135%), at the uncorrected one about ten times as often as that.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 1.0);
    Rank1TestOptions corrected, plain;
    plain.corrected = false;
    corrected.tolerance = plain.tolerance = 0;
    int split_corrected = 0, split_plain = 0;
    const int nodes = 20000;
    for (int k = 0; k < nodes; ++k) {
      std::vector<Rank1Evidence> images(8);
      for (Rank1Evidence& e : images) {
        Image m(12, 1);
        for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, 0) = 1.0 + noise(rng);
        e.Add(m, Image::Constant(12, 1, 1.0), Image::Constant(12, 1, 1.0));
      }
      split_corrected += !Rank1JudgeAll(images, corrected).accept;
      split_plain += !Rank1JudgeAll(images, plain).accept;
    }
    qInfo("split for noise alone: %d corrected, %d uncorrected, of %d", split_corrected, split_plain, nodes);
    QVERIFY(split_corrected < 0.003 * nodes);
    QVERIFY(split_plain > 0.03 * nodes);
  }

  void scaledEvidenceIsThePredictionsEvidence() {
    // AddScaled takes the prediction profile * diag(frac) and its variance without forming
    // them: the same four sums as Add on the formed images, bit for bit, with weights, with
    // excluded values and with a zero variance that misses (chi^2 infinite).
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 2.0);
    const Eigen::Index rows = 37, cols = 3;
    auto random_image = [&] {
      Image m(rows, cols);
      for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
      return m;
    };
    const Image measured = random_image(), var = random_image(), profile = random_image(),
                profile_var = random_image(), weight = random_image();
    Image exclude = Image::Zero(rows, cols);
    for (Eigen::Index i = 0; i < exclude.size(); i += 5) exclude.data()[i] = 1;
    Image var0 = var;
    var0(4, 1) = 0;  // value 41: not excluded
    Image profile_var0 = profile_var;
    profile_var0(4, 1) = 0;
    const Eigen::RowVectorXd frac = Eigen::RowVector3d(0.25, 0.5, 1.5);
    for (int variant = 0; variant < 3; ++variant) {
      const Image& v = variant == 2 ? var0 : var;
      const Image& pv = variant == 2 ? profile_var0 : profile_var;
      const Image w = variant >= 1 ? weight : Image();
      const Image ex = variant >= 1 ? exclude : Image();
      Rank1Evidence formed, scaled;
      formed.Add(measured, profile * frac.asDiagonal(), v + pv * frac.cwiseProduct(frac).asDiagonal(), w, ex);
      scaled.AddScaled(measured, v, profile, pv, frac, w, ex);
      QCOMPARE(scaled.count, formed.count);
      QVERIFY(scaled.misfit2 == formed.misfit2);
      QVERIFY(scaled.signal2 == formed.signal2);
      QVERIFY(scaled.chi2 == formed.chi2);
      QVERIFY(formed.count > 0 && formed.misfit2 > 0);
      if (variant == 2) QVERIFY(std::isinf(scaled.chi2));
    }
  }

  void missingLightIsWhatTheTensorLacks() {
    // A bright diagonal on a dim uniform background whose entries, and the sums of its small
    // blocks, are below the noise: empty leaves cut part of it away. The report's missing light,
    // measured against the floodlit capture alone, must be what the tensor lacks against the
    // truth, within the noise of the floodlit capture's sum (16 sigma over 256 pixels: 0.06%).
    const int w = 16, h = 16;
    DenseTransport t;
    t.width = w;
    t.height = h;
    const int64_t n = t.rays();
    Eigen::MatrixXf m = Eigen::MatrixXf::Constant(n, n, 2e-4f);
    for (int64_t i = 0; i < n; ++i) m(i, i) = 1.0f;
    t.channel.push_back(m);
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-2;
    mo.seed = sp::test::kSeed;
    DenseMeasurement meas(t, mo);
    const AcquisitionResult r = Acquire(meas, AcquisitionOptions{});
    QVERIFY(r.complete);
    const double truth = m.cast<double>().sum();
    const double lacks = (truth - r.tensor->Render(Image::Ones(n, 1)).sum()) / truth;
    // The truth the empty leaves hold (mirrors counted) is more than the tensor lacks: part of a
    // culled block's light leaks into the residuals of the blocks lit with it later, and the
    // leaves made from those residuals hold it instead.
    double in_empty = 0;
    for (const Node& nd : r.tensor->nodes()) {
      if (nd.kind != NodeKind::kEmpty) continue;
      const Block a = r.tensor->tree().block(nd.a), b = r.tensor->tree().block(nd.b);
      in_empty += (nd.a == nd.b ? 1.0 : 2.0) * 2e-4 * double(a.size()) * double(b.size());
    }
    qInfo("missing light %.3f%%, the tensor lacks %.3f%% of the truth, its empty leaves hold %.3f%%",
          100 * r.missing_light, 100 * lacks, 100 * in_empty / truth);
    QVERIFY(lacks > 0.003);
    QVERIFY(std::abs(lacks - r.missing_light) < 3 * 16 * mo.noise_sigma / truth);
    QCOMPARE(r.levels.back().missing_light, r.missing_light);
    QVERIFY(std::abs(r.levels.front().missing_light) < 1e-6);  // level 0 renders the capture itself
    // Noise-free, nothing is missing but float rounding.
    QVERIFY(std::abs(Run(sp::test::Diagonal(16, 16, sp::test::kSeed)).missing_light) < 1e-6);
    // keep_dim_light keeps children that are significant together at the parent's estimate:
    // less light goes missing (same noise draws).
    DenseMeasurement again(t, mo);
    AcquisitionOptions keep;
    keep.keep_dim_light = true;
    const AcquisitionResult k = Acquire(again, keep);
    int64_t dim_kept = 0;
    for (const LevelStats& l : k.levels) dim_kept += l.dim_kept;
    qInfo("with dim light kept: %lld leaves, missing light %.3f%%", static_cast<long long>(dim_kept),
          100 * k.missing_light);
    QVERIFY(dim_kept > 0);
    QVERIFY(std::abs(k.missing_light) < std::abs(r.missing_light));
  }

  void boundsSavePatternsAndKeepTheLight() {
    // Sparse transport: the bounds leave most dark pairs out before they are lit, which saves
    // patterns at the same error (same noise draws). On the dim uniform background of
    // missingLightIsWhatTheTensorLacks, where every small pair is below the noise but their
    // total is not, what is left out must stay below the noise in total: the tensor may lack no
    // more light than without the bounds, within the floodlit sum's noise.
    struct Case {
      DenseTransport t;
      double noise;
    };
    DenseTransport haze;
    haze.width = haze.height = 16;
    Eigen::MatrixXf hm = Eigen::MatrixXf::Constant(256, 256, 2e-4f);
    for (int64_t i = 0; i < 256; ++i) hm(i, i) = 1.0f;
    haze.channel.push_back(hm);
    const std::vector<Case> cases = {{SparseGlow(16, 16), 1e-3}, {haze, 1e-2}};
    for (size_t c = 0; c < cases.size(); ++c) {
      const DenseTransport& t = cases[c].t;
      const int64_t n = t.rays();
      const double truth = t.channel[0].cast<double>().sum();
      double lacks[2] = {0, 0}, err[2] = {0, 0}, in_pruned = 0;
      int64_t patterns[2] = {0, 0}, pruned = 0;
      // The true light of the pairs the plans leave out (mirrors counted).
      const Eigen::MatrixXd exact = t.channel[0].cast<double>();
      AcquisitionCallbacks cb;
      cb.on_plan = [&](const LevelPlan& plan) {
        for (const auto& [p, q] : plan.pruned) {
          double s = 0;
          for (int y = p.y; y < p.y + p.h; ++y)
            for (int x = p.x; x < p.x + p.w; ++x)
              for (int yy = q.y; yy < q.y + q.h; ++yy)
                for (int xx = q.x; xx < q.x + q.w; ++xx) s += exact(int64_t(y) * t.width + x, int64_t(yy) * t.width + xx);
          in_pruned += (p == q ? 1.0 : 2.0) * s;
        }
      };
      for (int on = 0; on < 2; ++on) {
        DenseMeasurementOptions mo;
        mo.noise_sigma = cases[c].noise;
        mo.seed = sp::test::kSeed;
        DenseMeasurement m(t, mo);
        AcquisitionOptions o;
        o.prune_by_bounds = on == 1;
        const AcquisitionResult r = Acquire(m, o, on ? cb : AcquisitionCallbacks{});
        QVERIFY(r.complete);
        patterns[on] = r.patterns;
        err[on] = r.error.entrywise;
        lacks[on] = (truth - r.tensor->Render(Image::Ones(n, 1)).sum()) / truth;
        if (on)
          for (const LevelStats& l : r.levels) pruned += l.pruned;
      }
      qInfo("case %zu: %lld -> %lld patterns, %lld pairs left out holding %.4f%% of the light, entry-wise "
            "error %.3f%% -> %.3f%%, light lacking %.3f%% -> %.3f%%",
            c, static_cast<long long>(patterns[0]), static_cast<long long>(patterns[1]),
            static_cast<long long>(pruned), 100 * in_pruned / truth, 100 * err[0], 100 * err[1], 100 * lacks[0],
            100 * lacks[1]);
      QVERIFY(pruned > 0);
      if (c == 0) {
        QVERIFY(in_pruned < 1e-9 * truth);  // only dark pairs were left out
        QVERIFY(patterns[1] < patterns[0]);
        QVERIFY(err[1] <= 1.1 * err[0]);
      } else {
        // The haze's pairs left out hold real light, but no more goes missing than culling
        // alone loses, within the noise of the floodlit sum (16 sigma over 256 pixels).
        QVERIFY(in_pruned > 0);
        QVERIFY(lacks[1] <= lacks[0] + 3 * 16 * cases[c].noise / truth);
      }
    }
  }

  void shrinkingChildrenLowersTheirError() {
    // A split node's children take measured images; pulled toward the parent's estimate by the
    // James-Stein rule, their expected squared error falls whatever the scene. Averaged over
    // noise draws on a scene with many pixel leaves, the entry-wise error must fall.
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    const Eigen::MatrixXd exact = t.channel[0].cast<double>();
    double err[2] = {0, 0};
    int64_t pixels = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed)
      for (int shrink = 0; shrink < 2; ++shrink) {
        DenseMeasurementOptions mo;
        mo.noise_sigma = 1e-4 * FloodMax(t);
        mo.seed = seed;
        DenseMeasurement meas(t, mo);
        AcquisitionOptions o;
        o.shrink_children = shrink == 1;
        const AcquisitionResult r = Acquire(meas, o);
        QVERIFY(r.complete && TensorFinite(*r.tensor));
        for (int64_t j = 0; j < t.rays(); ++j) {
          Image ray = Image::Zero(t.rays(), 1);
          ray(j, 0) = 1;
          err[shrink] += (r.tensor->Render(ray).col(0) - exact.col(j)).squaredNorm();
        }
        if (shrink) pixels += r.tensor->counts().pixel;
      }
    qInfo("entry-wise squared error: measured %.4g, shrunk %.4g (%lld pixel leaves)", err[0], err[1],
          static_cast<long long>(pixels));
    QVERIFY(pixels > 1000);
    QVERIFY(err[1] < err[0]);
  }

  void shrunkChildrenKeepTheirMeasuredTotals() {
    // Signal at the noise floor (the dark scene: each pixel about as noisy as it is bright),
    // where a child's total over its block is measured far better than its pixels. Shrinking
    // the pixels toward the parent's rank-1 estimate must not shrink the total with them: a
    // quadrant's light in a quadrant is what its images sum to. After level 1, the 16 quadrant
    // pairs' sums in the tensor against the exact ones; then, over a whole acquisition, no
    // class of light worse than the floodlit image alone gives (level 0).
    SceneOptions so;
    so.width = so.height = 64;
    so.channels = 1;
    const std::shared_ptr<const SceneTransport> scene = MakeScene("dark", so);
    // 0: images as measured, 1: shrunk, totals kept (the default), 2: shrunk whole.
    double share[3] = {0, 0, 0};
    for (const int mode : {0, 1, 2}) {
      VirtualLab lab(scene, CameraModelOptions{}, sp::test::kSeed);
      AcquisitionOptions o;
      o.shrink_keeps_totals = mode == 1;
      o.shrink_children = mode != 0;
      o.max_levels = 1;
      o.evaluate_error = false;
      const AcquisitionResult r = Acquire(lab, o);
      auto quadrant = [&](int i) {
        Image m = Image::Zero(64 * 64, 1);
        for (int y = 0; y < 32; ++y)
          for (int x = 0; x < 32; ++x) m((i / 2 * 32 + y) * 64 + i % 2 * 32 + x, 0) = 1;
        return m;
      };
      double off = 0, total = 0;
      for (int j = 0; j < 4; ++j) {
        const Image lit = quadrant(j), got = r.tensor->Render(lit), exact = lab.Exact(lit);
        for (int i = 0; i < 4; ++i) {
          const Image seen = quadrant(i);
          off += std::abs(got.cwiseProduct(seen).sum() - exact.cwiseProduct(seen).sum());
          total += exact.cwiseProduct(seen).sum();
        }
      }
      qInfo("quadrant sums after level 1, %s: %.2f%% off", mode == 0 ? "as measured" : mode == 1 ? "totals kept" : "shrunk whole",
            100 * off / total);
      share[mode] = off / total;
    }
    // Kept totals are as far off as the measured images' own sums (their noise), where shrinking
    // the totals with the pixels (the rule without the scale) puts them far off.
    QVERIFY2(share[1] <= 1.05 * share[0], qPrintable(QString("%1 against %2 as measured").arg(share[1]).arg(share[0])));
    QVERIFY(share[2] > 5 * share[1]);
    VirtualLab lab(scene, CameraModelOptions{}, sp::test::kSeed);
    const AcquisitionResult r = Acquire(lab, AcquisitionOptions{});
    QVERIFY(r.complete && TensorFinite(*r.tensor) && r.levels.size() > 3);
    const ErrorByClass& first = r.levels.front().error;
    qInfo("point, line, block4, floodlit light after level 0: %.4f %.4f %.4f %.4f, at the end: %.4f %.4f %.4f %.4f",
          first.of(LightClass::kPoint).rms, first.of(LightClass::kLine).rms, first.of(LightClass::kBlock4).rms,
          first.of(LightClass::kFloodlit).rms, r.error.of(LightClass::kPoint).rms, r.error.of(LightClass::kLine).rms,
          r.error.of(LightClass::kBlock4).rms, r.error.of(LightClass::kFloodlit).rms);
    for (const LevelStats& l : r.levels)
      for (const LightClass c : {LightClass::kPoint, LightClass::kLine, LightClass::kBlock4, LightClass::kFloodlit})
        QVERIFY2(l.error.of(c).rms <= first.of(c).rms,
                 qPrintable(QString("%1 light after level %2: %3, after level 0: %4")
                                .arg(LightClassName(c)).arg(l.level).arg(l.error.of(c).rms).arg(first.of(c).rms)));
  }

  void noisyPixelDoesNotSpoilItsNeighbours() {
    // Off the diagonal a pixel leaf T[i,j] is measured twice: at i while j is lit, and at j
    // while i is lit. One ray that is far noisier than the rest (a bright pixel's shot noise)
    // must not lend its noise to the entries it shares with quiet rays: they are combined by
    // their noise, and come out at the quiet ray's precision, not at half the noisy one's.
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    const Eigen::MatrixXd exact = t.channel[0].cast<double>();
    const double sigma = 1e-4 * FloodMax(t), loud = 30 * sigma;
    const int64_t noisy = 7 * 16 + 7;
    DenseMeasurementOptions mo;
    mo.noise_sigma = sigma;
    mo.seed = sp::test::kSeed;
    DenseMeasurement dense(t, mo);
    NoisyRays meas(dense, {noisy}, loud);
    const AcquisitionResult r = Acquire(meas, AcquisitionOptions{});
    QVERIFY(r.complete && TensorFinite(*r.tensor));
    double err2 = 0;
    int64_t count = 0;
    const HierarchicalTensor& ht = *r.tensor;
    for (int32_t i = 0; i < int32_t(ht.nodes().size()); ++i) {
      const Node& n = ht.node(i);
      if (n.kind != NodeKind::kPixel || n.diagonal()) continue;
      const Block& a = ht.tree().block(n.a);
      const Block& b = ht.tree().block(n.b);
      const int64_t ra = int64_t(a.y) * 16 + a.x, rb = int64_t(b.y) * 16 + b.x;
      if (ra != noisy && rb != noisy) continue;
      const double d = ht.PixelValue(i)[0] - exact(ra, rb);
      err2 += d * d;
      ++count;
    }
    const double rms = std::sqrt(err2 / double(std::max<int64_t>(count, 1)));
    qInfo("%lld pixel leaves share the noisy ray: RMS error %.2f sigma (the noisy ray: %.0f sigma)",
          static_cast<long long>(count), rms / sigma, loud / sigma);
    QVERIFY(count >= 4);
    QVERIFY2(rms < 2 * sigma, qPrintable(QString("RMS error %1 sigma").arg(rms / sigma)));
  }

  void noisySideDoesNotSetTheTotal() {
    // Off the diagonal a block's estimate c r^T / s has the total (sum c)(sum r) / s, which
    // follows the noisier sum. With each side scaled to s (the sums combined by their noise),
    // the quiet rays beside a noisy patch keep their light: under broad light, their error
    // must fall.
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    const double sigma = 1e-4 * FloodMax(t);
    std::vector<int64_t> noisy;
    for (int y = 4; y < 8; ++y)
      for (int x = 4; x < 8; ++x) noisy.push_back(int64_t(y) * 16 + x);
    std::vector<uint8_t> is_noisy(size_t(t.rays()), 0);
    for (const int64_t r : noisy) is_noisy[size_t(r)] = 1;
    double err[2] = {0, 0};
    for (int rescale = 0; rescale < 2; ++rescale)
      for (uint64_t seed = 1; seed <= 4; ++seed) {
        DenseMeasurementOptions mo;
        mo.noise_sigma = sigma;
        mo.seed = seed;
        DenseMeasurement dense(t, mo);
        NoisyRays meas(dense, noisy, 100 * sigma);
        AcquisitionOptions o;
        o.rescale_sides = rescale == 1;
        const AcquisitionResult r = Acquire(meas, o);
        QVERIFY(r.complete && TensorFinite(*r.tensor));
        std::mt19937_64 rng(seed);
        for (int k = 0; k < 8; ++k) {  // random 4x4-block mosaics
          Image p = Image::Zero(t.rays(), 1);
          for (int by = 0; by < 16; by += 4)
            for (int bx = 0; bx < 16; bx += 4)
              if (rng() & 1)
                for (int y = by; y < by + 4; ++y)
                  for (int x = bx; x < bx + 4; ++x) p(y * 16 + x, 0) = 1;
          const Image d = r.tensor->Render(p) - DenseMeasurement(t, {}).Exact(p);
          for (int64_t i = 0; i < t.rays(); ++i)
            if (!is_noisy[size_t(i)]) err[rescale] += d.row(i).squaredNorm();
        }
      }
    qInfo("quiet rays' squared error under block mosaics: sides as measured %.4g, scaled to the total %.4g",
          err[0], err[1]);
    QVERIFY(err[1] < 0.8 * err[0]);
  }

  void blockNearTheThresholdIsUnbiased() {
    // A rank-1 block whose total stands k = 3, 4, 5 noise deviations above zero (the noise of
    // its two sums combined). It is kept when its measured total passes 3 deviations, and then
    // held at that total: over many noise draws the kept estimates' mean must be that of the
    // measured totals that pass (a normal truncated at 3 deviations), with no bias from dividing
    // by a noisy sum. Four rays in a row, unit diagonal, the block between the two halves t / 4
    // per entry. The estimate as c r^T / s (sides not scaled) is reported beside it.
    const double sigma = 1e-3;
    for (const double k : {3.0, 4.0, 5.0}) {
      const double t = k * sigma;
      DenseTransport dt;
      dt.width = 4;
      dt.height = 1;
      Eigen::MatrixXf m = Eigen::MatrixXf::Identity(4, 4);
      m.block(0, 2, 2, 2).setConstant(float(t / 4));
      m.block(2, 0, 2, 2).setConstant(float(t / 4));
      dt.channel = {m};
      Image lit = Image::Zero(4, 1);
      lit(2, 0) = lit(3, 0) = 1;
      double mean[2] = {0, 0}, se[2] = {0, 0};
      int kept = 0;
      for (int rescale = 1; rescale >= 0; --rescale) {
        const int draws = 2000;
        double sum = 0, sum2 = 0;
        kept = 0;
        for (int d = 0; d < draws; ++d) {
          DenseMeasurementOptions mo;
          mo.noise_sigma = sigma;
          mo.seed = uint64_t(d + 1);
          DenseMeasurement meas(dt, mo);
          AcquisitionOptions o;
          o.evaluate_error = false;
          o.rescale_sides = rescale == 1;
          // Both halves lit, so that each sum is one capture's (an unlit half would carry the
          // floodlit image's noise as well, and the total's deviation would not be sigma).
          o.unlit_child = UnlitChild::kNever;
          const AcquisitionResult r = Acquire(meas, o);
          const Image out = r.tensor->Render(lit);
          const double est = (out(0, 0) + out(1, 0)) / t;  // the block's total, in units of t
          if (est == 0) continue;  // culled
          sum += est;
          sum2 += est * est;
          ++kept;
        }
        mean[rescale] = sum / kept;
        se[rescale] = std::sqrt((sum2 / kept - mean[rescale] * mean[rescale]) / kept);
      }
      // The measured total s ~ N(t, sigma^2), kept when s > 3 sigma: its mean given that.
      const double z = 3 - k, phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
      const double pass = 0.5 * std::erfc(z / std::sqrt(2.0));
      const double truncated = (t + sigma * phi / pass) / t;
      qInfo("total at %.0f sigma: kept in %d of 2000 draws (expected %.0f); the kept totals' mean should be %.4f t: "
            "sides scaled %.4f t +- %.4f, as c r^T / s %.4f t",
            k, kept, 2000 * pass, truncated, mean[1], se[1], mean[0]);
      QVERIFY2(std::abs(mean[1] - truncated) < 4 * se[1],
               qPrintable(QString("at %1 sigma: %2 against %3").arg(k).arg(mean[1]).arg(truncated)));
    }
  }

  void saturatedValuesNeverEnterTheTensor() {
    // A camera that clips (sp::test::ClippingMeasurement) at L, below the floodlit image's
    // brightest pixels and above every single entry of T: the floodlit image and the coarse
    // levels clip, and the fine levels can measure what they clipped. Flagged, the clipped
    // values take what the parent's estimate predicts and enter no test, sum or leaf as
    // measurements; unflagged they enter as values.
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    const Eigen::MatrixXd exact = t.channel[0].cast<double>();
    // The floodlit image spans 0.35 to 1 of its brightest value here, single entries of T reach
    // 0.26 of it: at L = 0.3 of it every floodlit value clips, and so do a quarter of the values
    // of levels 1 to 3, while single rays do not.
    const double fmax = FloodMax(t), clip = 0.3 * fmax;
    auto entrywise = [&](const HierarchicalTensor& ht) {
      double num = 0;
      for (int64_t j = 0; j < t.rays(); ++j) {
        Image ray = Image::Zero(t.rays(), 1);
        ray(j, 0) = 1;
        num += (ht.Render(ray).col(0) - exact.col(j)).squaredNorm();
      }
      return std::sqrt(num) / exact.norm();
    };
    double err[3] = {0, 0, 0};
    int64_t flagged = 0;
    for (int mode = 0; mode < 3; ++mode) {  // 0: no clipping, 1: clipped and flagged, 2: clipped
      DenseMeasurementOptions mo;
      mo.noise_sigma = 1e-4 * fmax;
      mo.seed = sp::test::kSeed;
      DenseMeasurement dense(t, mo);
      sp::test::ClippingMeasurement clipping(dense, mode == 0 ? HUGE_VAL : clip, mode == 1);
      const AcquisitionResult r = Acquire(clipping, AcquisitionOptions{});
      QVERIFY(r.complete && TensorFinite(*r.tensor));
      err[mode] = entrywise(*r.tensor);
      if (mode == 1) {
        flagged = r.saturated;
        int64_t per_level = 0;
        for (const LevelStats& st : r.levels) per_level += st.saturated;
        QCOMPARE(per_level, r.saturated);
        QString per;
        for (const LevelStats& st : r.levels) per += QString(" %1").arg(st.saturated);
        qInfo("saturated values per level:%s", qPrintable(per));
        QVERIFY(r.levels.size() > 2 && r.levels[0].saturated > 0 && r.levels[1].saturated > 0);
      } else {
        QCOMPARE(r.saturated, int64_t(0));
      }
    }
    qInfo("entry-wise error: unclipped %.3f%%, clipped and flagged %.3f%%, clipped unflagged %.3f%% (%lld values flagged)",
          100 * err[0], 100 * err[1], 100 * err[2], static_cast<long long>(flagged));
    QVERIFY(flagged > 0);
    QVERIFY2(err[1] < 1.5 * err[0], qPrintable(QString("flagged %1 against %2 unclipped").arg(err[1]).arg(err[0])));
    QVERIFY2(err[2] > 2 * err[1], qPrintable(QString("unflagged %1 against %2 flagged").arg(err[2]).arg(err[1])));
  }

  void rankOneBlocksRecoveredToFloatPrecision_data() {
    QTest::addColumn<int>("channels");
    QTest::newRow("grey") << 1;
    QTest::newRow("rgb") << 3;
  }
  void rankOneBlocksRecoveredToFloatPrecision() {
    QFETCH(int, channels);
    const DenseTransport t = sp::test::RankOneQuadrants(16, 12, channels, sp::test::kSeed);
    const AcquisitionResult r = Run(t, 0, 1e-4);
    QVERIFY(r.complete);
    QVERIFY2(r.relit_error < 1e-6, qPrintable(QString("relit error %1").arg(r.relit_error)));
    // Level 1 splits the root into its 10 quadrant pairs; level 2 finds all of them rank-1.
    QCOMPARE(int(r.levels.size()), 3);
    QCOMPARE(r.levels[2].rank1, int64_t(10));
    QCOMPARE(r.levels[2].subdivided, int64_t(0));
    QCOMPARE(r.patterns, int64_t(1 + 4 + 16));
  }

  void diagonalNeedsConstantPatternsPerLevel() {
    // A flat diffuse plane (T diagonal): only diagonal nodes stay unresolved, and the four
    // quadrants of each can be lit together with those of every other diagonal node.
    const DenseTransport t = sp::test::Diagonal(32, 32, sp::test::kSeed);
    const AcquisitionResult r = Run(t);
    QVERIFY(r.complete);
    QCOMPARE(int(r.levels.size()), 6);
    for (size_t l = 1; l < r.levels.size(); ++l) QCOMPARE(r.levels[l].patterns, int64_t(4));
    QCOMPARE(r.patterns, int64_t(1 + 5 * 4));
    QVERIFY(r.relit_error < 1e-6);
    QCOMPARE(r.tensor->counts().pixel, int64_t(32 * 32));
  }

  void everyPatternIsSeparable_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<double>("noise");
    QTest::addColumn<int>("unlit");  // UnlitChild
    QTest::newRow("groove, noise-free") << "groove" << 0.0 << int(UnlitChild::kNever);
    QTest::newRow("groove, noisy") << "groove" << 1e-4 << int(UnlitChild::kNever);
    QTest::newRow("glow 13x11") << "glow" << 0.0 << int(UnlitChild::kNever);
    QTest::newRow("groove, noisy, a child unlit everywhere")
        << "groove" << 1e-4 << int(UnlitChild::kAlways);
    QTest::newRow("glow 13x11, a child unlit where needed")
        << "glow" << 0.0 << int(UnlitChild::kWhenNeeded);
    // -1: every child lit, and pairs below the noise by their bounds left out.
    QTest::newRow("groove, noisy, bounds") << "groove" << 1e-4 << -1;
    QTest::newRow("sparse, noisy, bounds") << "sparse" << 1e-3 << -1;
  }
  void everyPatternIsSeparable() {
    QFETCH(QString, scene);
    QFETCH(double, noise);
    QFETCH(int, unlit);
    DenseTransport t;
    if (scene == "groove") {
      t = sp::test::LabScene("groove-textured", 16, 16);
    } else if (scene == "sparse") {
      t = SparseGlow(16, 16);
    } else {
      t = sp::test::SmoothGlow(13, 11, 0.5, 3.0, sp::test::kSeed);
    }
    int levels_checked = 0;
    int64_t derived = 0, pruned = 0;
    QString fault;
    AcquisitionCallbacks cb;
    cb.on_plan = [&](const LevelPlan& plan) {
      ++levels_checked;
      derived += int64_t(plan.derived.size());
      pruned += int64_t(plan.pruned.size());
      if (fault.isEmpty()) fault = CheckSeparable(plan);
    };
    DenseMeasurementOptions mo;
    mo.noise_sigma = noise * FloodMax(t);
    mo.seed = sp::test::kSeed;
    DenseMeasurement m(t, mo);
    AcquisitionOptions o;
    o.test.tolerance = 0.1;
    o.unlit_child = unlit < 0 ? UnlitChild::kNever : UnlitChild(unlit);
    o.prune_by_bounds = unlit < 0;
    const AcquisitionResult r = Acquire(m, o, cb);
    QVERIFY2(fault.isEmpty(), qPrintable(fault));
    QCOMPARE(levels_checked, int(r.levels.size()) - 1);
    QVERIFY(levels_checked >= 3);
    QCOMPARE(derived > 0, o.unlit_child != UnlitChild::kNever);
    int64_t reported = 0;
    for (const LevelStats& l : r.levels) reported += l.pruned;
    // The plans leave pairs out of every unresolved node; those of the nodes that split become
    // empty leaves (the others became leaves whole).
    QVERIFY(reported <= pruned);
    QCOMPARE(reported > 0, o.prune_by_bounds);
  }

  void neverMorePatternsThanRays_data() {
    QTest::addColumn<int>("w");
    QTest::addColumn<int>("h");
    QTest::addColumn<int>("method");    // Method
    QTest::addColumn<double>("noise");  // relative to the brightest floodlit value
    const int sizes[][2] = {{1, 1}, {1, 2}, {2, 1},   {2, 2},   {1, 7},  {7, 1}, {3, 3},
                            {5, 3}, {4, 4}, {13, 11}, {16, 16}, {9, 17}, {31, 5}};
    for (const auto& wh : sizes)
      for (const int method : {int(Method::kSymmetric), int(Method::kDual)})
        for (const double noise : {0.0, 1e-3}) {
          QTest::newRow(qPrintable(QString("%1x%2 %3%4")
                                       .arg(wh[0])
                                       .arg(wh[1])
                                       .arg(method ? "dual" : "symmetric")
                                       .arg(noise > 0 ? ", noisy" : "")))
              << wh[0] << wh[1] << method << noise;
        }
  }
  void neverMorePatternsThanRays() {
    // With the unlit child where needed, a level takes at most all but one child of every block
    // it needs (the unlit child is the block less its lit siblings), so patterns so far plus the
    // rays still to light, less one per block, never exceed n: brute force's count is a bound,
    // whatever the tests decide. Scenes where little resolves early (a dense glow, tight
    // tolerance) are the hardest case for it.
    QFETCH(int, w);
    QFETCH(int, h);
    QFETCH(int, method);
    QFETCH(double, noise);
    const DenseTransport t =
        sp::test::SmoothGlow(w, h, 1.0, 1.5, sp::test::kSeed + uint64_t(w * 31 + h));
    DenseMeasurementOptions mo;
    mo.noise_sigma = noise * FloodMax(t);
    mo.seed = sp::test::kSeed;
    DenseMeasurement m(t, mo);
    AcquisitionOptions o;
    o.method = Method(method);
    o.test.tolerance = 0.001;
    o.unlit_child = UnlitChild::kWhenNeeded;
    const AcquisitionResult r = Acquire(m, o);
    QVERIFY(r.complete);
    QVERIFY(TensorFinite(*r.tensor));
    QVERIFY2(r.patterns <= int64_t(w) * h,
             qPrintable(QString("%1 patterns for %2 rays").arg(r.patterns).arg(int64_t(w) * h)));
    if (noise == 0 && o.method == Method::kSymmetric)
      QVERIFY2(r.relit_error < 5e-3, qPrintable(QString("relit error %1").arg(r.relit_error)));
  }

  void unlitChildOnlyWhereTheBoundNeedsIt() {
    // Where every child is lit, a dense 13x11 glow takes more patterns than its 143 rays.
    // When needed, a child is left unlit only at the levels that would break the bound: on a
    // diagonal transport, level 1 (four quadrants alone would be one pattern more than the three
    // rays they can save), and none after it (four patterns for many blocks).
    const DenseTransport glow = sp::test::SmoothGlow(13, 11, 1.0, 1.5, sp::test::kSeed);
    AcquisitionOptions o;
    o.test.tolerance = 0.001;
    int64_t patterns[2];
    for (const UnlitChild u : {UnlitChild::kNever, UnlitChild::kWhenNeeded}) {
      DenseMeasurement m(glow, {});
      o.unlit_child = u;
      patterns[u == UnlitChild::kWhenNeeded] = Acquire(m, o).patterns;
    }
    qInfo("13x11 glow: %lld patterns with every child lit, %lld with the unlit child where needed",
          static_cast<long long>(patterns[0]), static_cast<long long>(patterns[1]));
    QVERIFY(patterns[0] > 143);
    QVERIFY(patterns[1] <= 143);
    const DenseTransport diagonal = sp::test::Diagonal(32, 32, sp::test::kSeed);
    DenseMeasurement m(diagonal, {});
    o = AcquisitionOptions{};
    o.unlit_child = UnlitChild::kWhenNeeded;
    const AcquisitionResult r = Acquire(m, o);
    QVERIFY(r.complete && r.relit_error < 1e-6);
    QCOMPARE(r.levels[1].patterns, int64_t(3));
    QCOMPARE(r.levels[1].derived_blocks, int64_t(1));
    for (size_t l = 2; l < r.levels.size(); ++l) {
      QCOMPARE(r.levels[l].patterns, int64_t(4));
      QCOMPARE(r.levels[l].derived_blocks, int64_t(0));
    }
  }

  void unlitChildEverywhereCostsLittleError() {
    // One child unlit at every level against every child lit, with noise: at least a fifth
    // fewer patterns, and the error by class no more than 30% above.
    const DenseTransport t = sp::test::LabScene("groove-textured", 24, 24);
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4 * FloodMax(t);
    mo.seed = sp::test::kSeed;
    AcquisitionResult with, without;
    for (const bool derive : {true, false}) {
      DenseMeasurement m(t, mo);
      AcquisitionOptions o;
      o.unlit_child = derive ? UnlitChild::kAlways : UnlitChild::kNever;
      (derive ? with : without) = Acquire(m, o);
    }
    qInfo("derived: %lld patterns, error %.3f%%; every child lit: %lld patterns, error %.3f%%",
          static_cast<long long>(with.patterns), 100 * with.relit_error,
          static_cast<long long>(without.patterns), 100 * without.relit_error);
    QVERIFY(with.complete && without.complete);
    QVERIFY(with.patterns * 5 <= without.patterns * 4);
    for (const LightClass c :
         {LightClass::kPoint, LightClass::kLine, LightClass::kEdge, LightClass::kSmooth})
      QVERIFY2(with.error.of(c).rms <= 1.3 * without.error.of(c).rms + 1e-4,
               qPrintable(QString("%1: %2 against %3")
                              .arg(int(c))
                              .arg(with.error.of(c).rms)
                              .arg(without.error.of(c).rms)));
  }

  void errorFallsAsToleranceTightens() {
    const DenseTransport t = sp::test::SmoothGlow(16, 16, 2.0, 4.0, sp::test::kSeed);
    std::vector<double> errors;
    std::vector<int64_t> patterns;
    for (double tol : {0.5, 0.2, 0.05, 0.01, 0.001}) {
      const AcquisitionResult r = Run(t, 0, tol);
      errors.push_back(r.relit_error);
      patterns.push_back(r.patterns);
    }
    for (size_t k = 1; k < errors.size(); ++k) {
      QVERIFY2(errors[k] <= errors[k - 1] * 1.05 + 1e-9,
               qPrintable(QString("error rose from %1 to %2").arg(errors[k - 1]).arg(errors[k])));
      QVERIFY(patterns[k] >= patterns[k - 1]);
    }
    QVERIFY(errors.back() < errors.front() / 5);
    QVERIFY(errors.back() < 1e-3);
  }

  void oddAndTinySizes_data() {
    QTest::addColumn<int>("w");
    QTest::addColumn<int>("h");
    QTest::addColumn<double>("noise");  // relative to the brightest floodlit value
    for (const double noise : {0.0, 1e-4}) {
      const char* tag = noise > 0 ? ", noisy" : "";
      QTest::newRow(qPrintable(QString("1x1%1").arg(tag))) << 1 << 1 << noise;
      QTest::newRow(qPrintable(QString("1x7%1").arg(tag))) << 1 << 7 << noise;
      QTest::newRow(qPrintable(QString("7x1%1").arg(tag))) << 7 << 1 << noise;
      QTest::newRow(qPrintable(QString("5x3%1").arg(tag))) << 5 << 3 << noise;
      QTest::newRow(qPrintable(QString("13x11%1").arg(tag))) << 13 << 11 << noise;
    }
  }
  void oddAndTinySizes() {
    QFETCH(int, w);
    QFETCH(int, h);
    QFETCH(double, noise);
    const DenseTransport t = sp::test::SmoothGlow(w, h, 1.0, 2.0, sp::test::kSeed);
    const AcquisitionResult r = Run(t, noise * FloodMax(t), 0.01);
    QVERIFY(r.complete);
    r.tensor->Validate();
    QVERIFY(TensorFinite(*r.tensor));
    if (w == 1 && h == 1) QCOMPARE(r.patterns, int64_t(1));
    if (noise == 0) {
      QVERIFY2(r.relit_error < 5e-3, qPrintable(QString("relit error %1").arg(r.relit_error)));
      // One-ray-wide images are exactly rank 1 below the root: exact up to float rounding.
      if (w == 1 || h == 1) QVERIFY(r.relit_error < 1e-6);
      return;
    }
    // With noise: within a few times what one capture of each probe would show (brute force).
    DenseMeasurementOptions mo;
    mo.noise_sigma = noise * FloodMax(t);
    mo.seed = sp::test::kSeed + 1;
    DenseMeasurement once(t, mo);
    const ErrorReference ref = ErrorReference::From(once);
    const ErrorByClass single = ref.Evaluate([&](const Image& p) { return once.Acquire(Pattern::Full(p)).value; });
    qInfo("%dx%d: relit error %.4f%%, one capture of each probe %.4f%%, %lld patterns", w, h, 100 * r.relit_error,
          100 * single.headline, static_cast<long long>(r.patterns));
    QVERIFY2(r.relit_error < 3 * single.headline + 1e-3, qPrintable(QString("relit error %1").arg(r.relit_error)));
    QVERIFY(r.relit_error >= 0);
  }

  void stiffDynamicRange_data() {
    QTest::addColumn<double>("noise");  // relative to the brightest floodlit value
    QTest::newRow("noise-free") << 0.0;
    // A tenth of the largest indirect entry: float32 factors of the bright leaves round at
    // 6e-8 of their value, about the size of the indirect light itself.
    QTest::newRow("noisy") << 1e-8;
  }
  void stiffDynamicRange() {
    // Direct bounce 10^6 times the indirect light. Light the left half and look at the right
    // half, where only indirect light arrives: it must be measured, not buried in rounding.
    QFETCH(double, noise);
    const int w = 16, h = 16;
    DenseTransport t = sp::test::SmoothGlow(w, h, 1e-6 * w * h, 4.0, sp::test::kSeed);
    const AcquisitionResult r = Run(t, noise * FloodMax(t), 0.01);
    QVERIFY(r.complete);
    QVERIFY(TensorFinite(*r.tensor));
    Image p = Image::Zero(t.rays(), 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w / 2; ++x) p(y * w + x, 0) = 1;
    const Image exact = DenseMeasurement(t, {}).Exact(p);
    const Image approx = r.tensor->Render(p);
    double num = 0, den = 0;
    for (int y = 0; y < h; ++y)
      for (int x = w / 2; x < w; ++x) {
        num += std::pow(approx(y * w + x, 0) - exact(y * w + x, 0), 2);
        den += std::pow(exact(y * w + x, 0), 2);
      }
    QVERIFY(den > 0);
    const double indirect_error = std::sqrt(num / den);
    qInfo("indirect light error %.4f%%, relit error %.3g, %lld patterns", 100 * indirect_error, r.relit_error,
          static_cast<long long>(r.patterns));
    QVERIFY2(indirect_error < 0.05, qPrintable(QString("indirect light error %1").arg(indirect_error)));
    if (noise == 0) QVERIFY(r.relit_error < 1e-4);
  }

  void noiseAtTheFloor() {
    // Noise as large as the indirect light: no blown-up leaf, no NaN, dark transport culled.
    const DenseTransport t = sp::test::SmoothGlow(16, 16, 0.5, 2.0, sp::test::kSeed);
    const double indirect = 0.5 * 0.9 * 0.9 / 256;  // largest glow entry
    const AcquisitionResult r = Run(t, 3 * indirect, 0.1);
    QVERIFY(r.complete);
    QVERIFY(TensorFinite(*r.tensor));
    QVERIFY(r.tensor->counts().empty > 0);
    const Image exact = DenseMeasurement(t, {}).Exact(Image::Ones(t.rays(), 1));
    const Image approx = r.tensor->Render(Image::Ones(t.rays(), 1));
    QVERIFY(approx.maxCoeff() < 1.5 * exact.maxCoeff());
    QVERIFY2(r.relit_error < 0.05, qPrintable(QString("relit error %1").arg(r.relit_error)));
  }

  void darkBlockBesideBrightOne() {
    // A zero-energy region next to a bright one, under noise: sums there are noise of either
    // sign; the engine must never divide by them (no huge or non-finite factors).
    const int w = 16, h = 8;
    DenseTransport t = sp::test::SmoothGlow(w, h, 0.5, 3.0, sp::test::kSeed);
    Eigen::MatrixXf& m = t.channel[0];
    for (int64_t i = 0; i < t.rays(); ++i)
      for (int64_t j = 0; j < t.rays(); ++j)
        if (i % w >= w / 2 || j % w >= w / 2) m(i, j) = 0;
    const AcquisitionResult r = Run(t, 1e-3, 0.1);
    QVERIFY(TensorFinite(*r.tensor));
    float largest = 0;
    for (float f : r.tensor->factors()) largest = std::max(largest, std::abs(f));
    QVERIFY2(largest < 10, qPrintable(QString("largest factor %1").arg(largest)));
    const Image approx = r.tensor->Render(Image::Ones(t.rays(), 1));
    for (int y = 0; y < h; ++y)
      for (int x = w / 2; x < w; ++x) QVERIFY(std::abs(approx(y * w + x, 0)) < 0.02);
  }

  void allZeroSceneIsOnePattern() {
    DenseTransport t = sp::test::Diagonal(9, 7, 1);
    t.channel[0].setZero();
    const AcquisitionResult r = Run(t, 0);
    QVERIFY(r.complete);
    QCOMPARE(r.patterns, int64_t(1));
    QCOMPARE(r.storage_bytes, int64_t(0));
    QCOMPARE(r.relit_error, 0.0);
  }

  void nonFiniteCaptureIsRejected() {
    // A device that returns NaN on its third image.
    class Faulty : public DenseMeasurement {
     public:
      using DenseMeasurement::DenseMeasurement;
      Capture Acquire(const Pattern& p) override {
        Capture c = DenseMeasurement::Acquire(p);
        if (captures() == 3) c.value(5, 0) = std::numeric_limits<double>::quiet_NaN();
        return c;
      }
    };
    Faulty m(sp::test::Diagonal(8, 8, 1), {});
    try {
      Acquire(m, AcquisitionOptions{});
      QFAIL("a NaN capture was accepted");
    } catch (const MeasurementError& e) {
      const QString msg = e.what();
      QVERIFY2(msg.contains("non-finite") && msg.contains("capture 3") && msg.contains("pixel (5, 0)"),
               e.what());
    }
  }

  void reportsEveryLevelAndProgress() {
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    std::vector<LevelStats> seen;
    int64_t progress_calls = 0;
    AcquisitionCallbacks cb;
    cb.on_level = [&](const LevelStats& l) { seen.push_back(l); };
    cb.on_progress = [&](const AcquisitionProgress&) { ++progress_calls; };
    const AcquisitionResult r = Run(t, 1e-4 * FloodMax(t), 0.1, cb);
    QCOMPARE(seen.size(), r.levels.size());
    int64_t total = 0;
    for (size_t l = 0; l < seen.size(); ++l) {
      QCOMPARE(seen[l].level, int(l));
      QVERIFY(seen[l].relit_error >= 0);
      QVERIFY(seen[l].engine_s >= 0);
      total += seen[l].patterns;
    }
    QCOMPARE(total, r.patterns);
    QCOMPARE(progress_calls, r.patterns - 1);  // every pattern after the floodlit one
    // Progressive: the error after the last level is far below the floodlit estimate's.
    QVERIFY(seen.back().relit_error < seen.front().relit_error / 10);
  }

  void tensorAfterEveryLevelIsThatLevelsOwn() {
    // on_tensor hands out the progressive tensor of each level: the same nodes and factors, bit
    // for bit, as a run stopped after that level (max_levels), kept unchanged while the engine
    // goes on. Symmetric, dual, and with children unlit (their images derived).
    const DenseTransport t = sp::test::LabScene("groove-textured", 13, 11);
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4 * FloodMax(t);
    mo.seed = sp::test::kSeed;
    for (const auto& [method, unlit] :
         {std::pair{Method::kSymmetric, UnlitChild::kNever},
          std::pair{Method::kDual, UnlitChild::kNever},
          std::pair{Method::kSymmetric, UnlitChild::kWhenNeeded}}) {
      AcquisitionOptions o;
      o.method = method;
      o.unlit_child = unlit;
      std::vector<std::shared_ptr<const HierarchicalTensor>> copies;
      AcquisitionCallbacks cb;
      int levels_reported = 0;
      cb.on_level = [&](const LevelStats&) { ++levels_reported; };
      cb.on_tensor = [&](int level, std::shared_ptr<const HierarchicalTensor> tensor) {
        QCOMPARE(level, int(copies.size()));
        QCOMPARE(levels_reported, level + 1);  // after on_level
        copies.push_back(std::move(tensor));
      };
      DenseMeasurement m(t, mo);
      const AcquisitionResult r = Acquire(m, o, cb);
      QVERIFY(r.complete);
      QCOMPARE(copies.size(), r.levels.size());
      for (size_t l = 0; l < copies.size(); ++l) {
        QVERIFY(copies[l] && copies[l] != r.tensor);
        copies[l]->Validate();
        AcquisitionOptions stopped = o;
        stopped.max_levels = int(l);
        DenseMeasurement again(t, mo);
        const AcquisitionResult s = Acquire(again, stopped);
        QCOMPARE(copies[l]->nodes().size(), s.tensor->nodes().size());
        for (size_t i = 0; i < s.tensor->nodes().size(); ++i) {
          QCOMPARE(copies[l]->nodes()[i].kind, s.tensor->nodes()[i].kind);
          QCOMPARE(copies[l]->nodes()[i].factor, s.tensor->nodes()[i].factor);
        }
        QVERIFY(copies[l]->factors() == s.tensor->factors());
        // Unresolved nodes remain until the last level.
        QCOMPARE(copies[l]->counts().unresolved > 0, l + 1 < copies.size());
      }
      QVERIFY(copies.back()->factors() == r.tensor->factors());
    }
  }

  // The rank-1 tests and the children's estimates run on the engine's threads, and the renders
  // on theirs; what the threads decide is applied in the nodes' order, so one thread or four
  // give the same acquisition, bit for bit. Through the virtual lab at 64x64 RGB, whose last
  // level tests more nodes than one chunk holds and whose tensor is large enough for threaded
  // renders.
  void tensorIsTheSameOnAnyNumberOfThreads() {
    std::vector<AcquisitionResult> runs;
    for (const int threads : {1, 2, 4}) {
      HierarchicalTensor::SetRenderThreads(threads);
      VirtualLab lab(MakeScene("groove-textured", SceneSize(64, 64)), CameraModelOptions{}, sp::test::kSeed);
      AcquisitionOptions o;
      o.evaluate_error = false;
      o.threads = threads;
      runs.push_back(Acquire(lab, o));
    }
    HierarchicalTensor::SetRenderThreads(0);
    const HierarchicalTensor& one = *runs[0].tensor;
    QVERIFY(one.factors().size() >= HierarchicalTensor::kThreadedFactors);
    int64_t most_tested = 0;
    for (const LevelStats& l : runs[0].levels) most_tested = std::max(most_tested, l.tested);
    QVERIFY2(most_tested > 4096, qPrintable(QString("at most %1 nodes tested in a level").arg(most_tested)));
    for (const AcquisitionResult& r : runs) {
      QVERIFY(r.complete);
      QCOMPARE(r.patterns, runs[0].patterns);
      const HierarchicalTensor& t = *r.tensor;
      QCOMPARE(t.nodes().size(), one.nodes().size());
      for (size_t i = 0; i < t.nodes().size(); ++i) {
        const Node &x = t.nodes()[i], &y = one.nodes()[i];
        QVERIFY(x.a == y.a && x.b == y.b && x.kind == y.kind && x.first_child == y.first_child &&
                x.child_count == y.child_count && x.factor == y.factor);
      }
      QCOMPARE(t.factors().size(), one.factors().size());
      QVERIFY(std::memcmp(t.factors().data(), one.factors().data(), t.factors().size() * sizeof(float)) == 0);
    }
  }

  void dualPhotographyHasNoRankOneLeaves() {
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4 * FloodMax(t);
    DenseMeasurement m1(t, mo), m2(t, mo);
    AcquisitionOptions dual;
    dual.method = Method::kDual;
    const AcquisitionResult d = Acquire(m1, dual);
    const AcquisitionResult s = Acquire(m2, AcquisitionOptions{});
    // No rank-1 test ever accepts; the only factored leaves are coarse estimates kept below
    // the noise floor.
    int64_t coarse = 0;
    for (const LevelStats& l : d.levels) {
      QCOMPARE(l.rank1, int64_t(0));
      coarse += l.coarse;
    }
    QCOMPARE(d.tensor->counts().rank1, coarse);
    QVERIFY(d.patterns > s.patterns);
    QVERIFY(d.relit_error < 0.01);
  }

  // A pattern budget stops before the level that would exceed it; the unresolved blocks keep
  // their coarse estimates, so the result is a finite approximation between the levels'.
  void patternBudgetKeepsCoarseEstimates_data() {
    QTest::addColumn<bool>("dual");
    QTest::newRow("symmetric") << false;
    QTest::newRow("dual") << true;
  }
  // The guard on the noise model. With the noise told right it is quiet on every scene of the
  // virtual lab, odd sizes included, and the floodlit noise ratio (claimed over what the
  // floodlit image's neighbour differences allow) stays near 1 or below; with the variance
  // claimed 10^4 times too large (the user guide's screen grab before its noise was known: the
  // root passed as rank 1 after 5 patterns) it fires, marks the result and the tensor suspect,
  // and does what it is set to: report, tighten (every variance scaled down to the bound), or
  // stop after level 0.
  void guardQuietWhenTheNoiseIsRight() {
    QString ratios;
    for (const SceneInfo& info : SceneCatalog())
      for (const auto& [w, h] : {std::pair{16, 16}, std::pair{13, 11}}) {
        VirtualLab lab(MakeScene(info.name, SceneSize(w, h)), CameraModelOptions{}, sp::test::kSeed);
        AcquisitionOptions o;
        o.evaluate_error = false;
        const AcquisitionResult r = Acquire(lab, o);
        QVERIFY2(r.guarded == 0 && !r.suspect && r.tensor->suspect().empty(),
                 qPrintable(QString::fromStdString(info.name + ": " + r.suspect_reason)));
        QVERIFY2(r.floodlit_noise_ratio < 2, qPrintable(QString::fromStdString(info.name) + ": " +
                                                         QString::number(r.floodlit_noise_ratio)));
        ratios += QString(" %1 %2x%3 %4;").arg(QString::fromStdString(info.name)).arg(w).arg(h).arg(r.floodlit_noise_ratio, 0, 'g', 3);
      }
    qInfo("floodlit noise ratios:%s", qPrintable(ratios));
  }

  void guardFiresOnOverstatedNoise_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<bool>("coherent");  // the floodlit image's structure is coherent below the root
    QTest::newRow("book") << "book" << true;
    QTest::newRow("subsurface") << "subsurface" << true;
    QTest::newRow("groove-textured") << "groove-textured" << false;  // its texture is per pixel
  }
  void guardFiresOnOverstatedNoise() {
    QFETCH(QString, scene);
    QFETCH(bool, coherent);
    const int n = 32;
    auto run = [&](double claimed, GuardAction action, int64_t from = 0) {
      VirtualLab lab(MakeScene(scene.toStdString(), SceneSize(n, n)), CameraModelOptions{}, sp::test::kSeed);
      sp::test::ClaimedNoise m(lab, claimed, from);
      AcquisitionOptions o;
      o.evaluate_error = false;
      o.guard = action;
      return Acquire(m, o);
    };
    const AcquisitionResult right = run(1, GuardAction::kTighten);
    QVERIFY(right.complete && !right.suspect && right.guarded == 0);
    const AcquisitionResult report = run(1e4, GuardAction::kReport);
    const AcquisitionResult tighten = run(1e4, GuardAction::kTighten);
    const AcquisitionResult stop = run(1e4, GuardAction::kStop);
    qInfo("%s: %lld patterns with the noise right (floodlit ratio %.3g); claimed 10^4 times too "
          "large: ratio %.3g, report %lld patterns (%lld blocks guarded), tighten %lld, stop %lld: %s",
          qPrintable(scene), static_cast<long long>(right.patterns), right.floodlit_noise_ratio,
          report.floodlit_noise_ratio, static_cast<long long>(report.patterns),
          static_cast<long long>(report.guarded), static_cast<long long>(tighten.patterns),
          static_cast<long long>(stop.patterns), report.suspect_reason.c_str());
    // Reported: the floodlit image is smoother than the claim, and the whole transport passed as
    // rank 1 at level 1; the run says both.
    QVERIFY(report.complete && report.suspect && report.floodlit_noise_ratio > 16);
    QVERIFY(report.suspect_reason.find("varies from pixel to pixel less than its claimed noise") !=
            std::string::npos);
    QVERIFY(report.suspect_reason.find("accepted as rank 1 at level 1") != std::string::npos);
    QCOMPARE(report.guarded, int64_t(1));
    QCOMPARE(report.patterns, int64_t(5));
    QCOMPARE(report.tensor->suspect(), report.suspect_reason);
    // Tightened: measured on with the variance scaled down to the bound, the hierarchy goes on.
    QVERIFY(tighten.complete && tighten.suspect);
    QVERIFY(tighten.patterns > 10 * report.patterns);
    QVERIFY(tighten.suspect_reason.find("scaled down") != std::string::npos);
    // Stopped after level 0.
    QVERIFY(!stop.complete && stop.guard_stopped && stop.suspect);
    QCOMPARE(stop.levels.size(), size_t(1));
    // Overstated only after the floodlit capture: the floodlit check cannot see it; the diagonal
    // guard can where the floodlit image is coherent over the blocks it doubts, and tightens by
    // splitting them (a texture that changes from pixel to pixel hides it: there only the
    // validation's noise check tells).
    const AcquisitionResult later = run(1e4, GuardAction::kTighten, 1);
    QVERIFY(later.floodlit_noise_ratio < 2);
    if (coherent) {
      QVERIFY(later.suspect && later.guarded > 1);
      QVERIFY(later.suspect_reason.find("measured further") != std::string::npos);
      QVERIFY(later.patterns > report.patterns);
    }
    // So overstated that the floodlit capture itself is within the noise: the root culled.
    const AcquisitionResult culled = run(1e6, GuardAction::kReport);
    QVERIFY(culled.suspect_reason.find("culled as empty at level 0") != std::string::npos);
    AcquisitionOptions o;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, [&] {
      o.guard = static_cast<GuardAction>(7);
      o.Check();
    }());
  }

  void patternBudgetKeepsCoarseEstimates() {
    QFETCH(bool, dual);
    const DenseTransport t = sp::test::LabScene("groove-textured", 16, 16);
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4 * FloodMax(t);
    mo.seed = sp::test::kSeed;
    AcquisitionOptions o;
    o.method = dual ? Method::kDual : Method::kSymmetric;
    DenseMeasurement full_m(t, mo);
    const AcquisitionResult full = Acquire(full_m, o);
    QVERIFY(full.complete && !full.budget_reached);
    QVERIFY(full.levels.size() >= 4);
    // A budget that admits the first three levels and falls inside the fourth.
    int64_t three = 0;
    for (size_t l = 0; l < 3; ++l) three += full.levels[l].patterns;
    o.max_patterns = three + full.levels[3].patterns / 2;
    DenseMeasurement m(t, mo);
    const AcquisitionResult r = Acquire(m, o);
    QVERIFY(r.budget_reached);
    QVERIFY(!r.complete);
    QCOMPARE(r.patterns, three);
    QVERIFY(r.patterns <= o.max_patterns);
    QCOMPARE(r.levels.size(), size_t(4));  // the stopped level is reported, with no patterns
    QCOMPARE(r.levels.back().patterns, int64_t(0));
    QCOMPARE(r.levels.back().coarse, full.levels[2].unresolved);
    QCOMPARE(r.tensor->counts().unresolved, int64_t(0));
    QVERIFY(TensorFinite(*r.tensor));
    // The coarse estimates are worth keeping: better than the floodlit image alone, not as good
    // as the complete run.
    QVERIFY2(r.relit_error < full.levels.front().relit_error, qPrintable(QString::number(r.relit_error)));
    QVERIFY(r.relit_error > full.relit_error);
    o.max_patterns = -2;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, o.Check());
  }
};

SP_TEST_MAIN(TestEngine)
#include "test_engine.moc"

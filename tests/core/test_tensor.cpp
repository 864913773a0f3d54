// The block tree and the hierarchical tensor's rendering: full, incremental and dual.

#include <cstring>
#include <random>

#include "core/tensor/hierarchical_tensor.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

// A 6x5 tensor with a subdivided root: rank-1, pixel and empty leaves and one unresolved node.
HierarchicalTensor SampleTensor(int channels) {
  HierarchicalTensor t(6, 5, channels);
  const auto q = t.tree().children(0);  // 4 quadrants: 3x3, 3x3, 3x2, 3x2
  std::vector<std::pair<BlockId, BlockId>> pairs;
  for (size_t i = 0; i < q.size(); ++i)
    for (size_t j = i; j < q.size(); ++j) pairs.emplace_back(q[i], q[j]);
  const int32_t first = t.Subdivide(0, pairs);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.1, 1.0);
  for (int32_t k = 0; k < int32_t(pairs.size()); ++k) {
    const Node& n = t.node(first + k);
    const int64_t na = t.tree().block(n.a).size(), nb = t.tree().block(n.b).size();
    Image u(na, channels), v(nb, channels);
    for (int64_t i = 0; i < u.size(); ++i) u.data()[i] = uni(rng);
    for (int64_t i = 0; i < v.size(); ++i) v.data()[i] = uni(rng);
    if (n.diagonal()) v = u;
    if (k == 2) t.SetEmpty(first + k);
    else t.SetRank1(first + k, u, v, k == 5 ? NodeKind::kUnresolved : NodeKind::kRank1);
  }
  // Subdivide the first diagonal node further, down to pixels of its first quadrant pair.
  const Node d = t.node(first);
  const auto dq = t.tree().children(d.a);
  std::vector<std::pair<BlockId, BlockId>> dp;
  for (size_t i = 0; i < dq.size(); ++i)
    for (size_t j = i; j < dq.size(); ++j) dp.emplace_back(dq[i], dq[j]);
  const int32_t f2 = t.Subdivide(first, dp);
  for (int32_t k = 0; k < int32_t(dp.size()); ++k) {
    const Node& n = t.node(f2 + k);
    const Block a = t.tree().block(n.a), b = t.tree().block(n.b);
    if (a.is_pixel() && b.is_pixel()) {
      t.SetPixel(f2 + k, Eigen::RowVectorXd::Constant(channels, 0.5 + k));
    } else {
      Image u = Image::Constant(a.size(), channels, 0.3), v = Image::Constant(b.size(), channels, 0.2 + k);
      if (n.diagonal()) v = u;
      t.SetRank1(f2 + k, u, v, NodeKind::kRank1);
    }
  }
  return t;
}

// The dense matrix the tensor stands for (channel c), leaves and unresolved estimates.
Eigen::MatrixXd Dense(const HierarchicalTensor& t, int c, bool include_unresolved) {
  const int64_t n = t.rays();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int32_t i = 0; i < int32_t(t.nodes().size()); ++i) {
    const Node& nd = t.node(i);
    const Block a = t.tree().block(nd.a), b = t.tree().block(nd.b);
    Eigen::MatrixXd blk;
    if (nd.kind == NodeKind::kPixel) blk = Eigen::MatrixXd::Constant(1, 1, t.PixelValue(i)[c]);
    else if (nd.kind == NodeKind::kRank1 || (include_unresolved && nd.kind == NodeKind::kUnresolved))
      blk = t.U(i).col(c) * t.V(i).col(c).transpose();
    else continue;
    for (int64_t p = 0; p < a.size(); ++p)
      for (int64_t q = 0; q < b.size(); ++q) {
        const int64_t ri = t.tree().ray(a.x + int(p % a.w), a.y + int(p / a.w));
        const int64_t rj = t.tree().ray(b.x + int(q % b.w), b.y + int(q / b.w));
        m(ri, rj) += blk(p, q);
        if (!nd.diagonal()) m(rj, ri) += blk(p, q);
      }
  }
  return m;
}

// A w x h tensor grown at random: each node is subdivided with probability 0.75 down to
// `depth`, and each leaf is rank-1, empty, unresolved or (on two single rays) a pixel.
HierarchicalTensor RandomTensor(int w, int h, int channels, int depth, uint32_t seed) {
  HierarchicalTensor t(w, h, channels);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<int32_t> open{0};
  while (!open.empty()) {
    const int32_t i = open.back();
    open.pop_back();
    const Node n = t.node(i);
    const Block a = t.tree().block(n.a), b = t.tree().block(n.b);
    if (a.is_pixel() && b.is_pixel()) {
      Eigen::RowVectorXd v(channels);
      for (int c = 0; c < channels; ++c) v[c] = uni(rng);
      t.SetPixel(i, v);
      continue;
    }
    if (n.level < depth && uni(rng) < 0.75) {
      const auto ca = t.tree().children(n.a), cb = t.tree().children(n.b);
      std::vector<std::pair<BlockId, BlockId>> pairs;
      for (size_t x = 0; x < ca.size(); ++x)
        for (size_t y = n.diagonal() ? x : 0; y < cb.size(); ++y) pairs.emplace_back(ca[x], cb[y]);
      const int32_t first = t.Subdivide(i, pairs);
      for (int32_t k = 0; k < int32_t(pairs.size()); ++k) open.push_back(first + k);
      continue;
    }
    const double kind = uni(rng);
    if (kind < 0.15) {
      t.SetEmpty(i);
      continue;
    }
    Image u(a.size(), channels), v(b.size(), channels);
    for (int64_t q = 0; q < u.size(); ++q) u.data()[q] = uni(rng);
    for (int64_t q = 0; q < v.size(); ++q) v.data()[q] = uni(rng);
    if (n.diagonal()) v = u;
    t.SetRank1(i, u, v, kind < 0.3 ? NodeKind::kUnresolved : NodeKind::kRank1);
  }
  return t;
}

// The render that walks the tree and prunes by block (a region of interest that is not
// Everywhere() takes that path, whatever it covers).
Image PrunedRender(const HierarchicalTensor& t, const Image& p, bool include_unresolved) {
  const std::vector<uint8_t> all(size_t(t.rays()), 1);
  Image out = Image::Zero(t.rays(), t.channels());
  t.RenderInto(p, Coverage(all.data(), t.width(), t.height()), include_unresolved, out);
  return out;
}

Image RandomPattern(int64_t rays, int channels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Image p(rays, channels);
  for (int64_t i = 0; i < p.size(); ++i) p.data()[i] = uni(rng);
  return p;
}

}  // namespace

class TestTensor : public QObject {
  Q_OBJECT
 private slots:
  void blockTreeSplitsOddSizes_data() {
    QTest::addColumn<int>("w");
    QTest::addColumn<int>("h");
    QTest::newRow("1x1") << 1 << 1;
    QTest::newRow("1x7") << 1 << 7;
    QTest::newRow("5x3") << 5 << 3;
    QTest::newRow("13x11") << 13 << 11;
    QTest::newRow("310x350") << 310 << 350;
  }
  void blockTreeSplitsOddSizes() {
    QFETCH(int, w);
    QFETCH(int, h);
    BlockTree tree(w, h);
    // Every block's children tile it exactly; pixels are their own only child.
    for (BlockId id = 0; id < BlockId(tree.block_count()); ++id) {
      const Block b = tree.block(id);
      const auto kids = tree.children(id);
      if (b.is_pixel()) {
        QCOMPARE(kids, std::vector<BlockId>{id});
        continue;
      }
      QVERIFY(kids.size() == 2 || kids.size() == 4);
      int64_t area = 0;
      for (BlockId k : kids) {
        const Block c = tree.block(k);
        QVERIFY(c.x >= b.x && c.y >= b.y && c.x + c.w <= b.x + b.w && c.y + c.h <= b.y + b.h);
        QVERIFY(c.w >= 1 && c.h >= 1);
        area += c.size();
      }
      QCOMPARE(area, b.size());
    }
    int pixels = 0;
    for (BlockId id = 0; id < BlockId(tree.block_count()); ++id)
      pixels += tree.block(id).is_pixel();
    QCOMPARE(pixels, w * h);
  }

  void rejectsEmptyImage() { QVERIFY_THROWS_EXCEPTION(std::invalid_argument, BlockTree(0, 3)); }

  void renderMatchesDenseMatrix_data() {
    QTest::addColumn<int>("channels");
    QTest::newRow("grey") << 1;
    QTest::newRow("rgb") << 3;
  }
  void renderMatchesDenseMatrix() {
    QFETCH(int, channels);
    const HierarchicalTensor t = SampleTensor(channels);
    t.Validate();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    Image p(t.rays(), channels);
    for (int64_t i = 0; i < p.size(); ++i) p.data()[i] = uni(rng);
    for (bool unresolved : {true, false}) {
      const Image r = t.Render(p, unresolved);
      for (int c = 0; c < channels; ++c) {
        const Eigen::VectorXd want = Dense(t, c, unresolved) * p.col(c);
        QVERIFY2((r.col(c) - want).norm() <= 1e-6 * want.norm(),
                 "render differs from the dense matrix");
      }
    }
    // The dense matrix is symmetric, so the dual image equals the relit one.
    const Image d = t.RenderTranspose(p);
    for (int c = 0; c < channels; ++c) {
      const Eigen::VectorXd want = Dense(t, c, true).transpose() * p.col(c);
      QVERIFY((d.col(c) - want).norm() <= 1e-6 * want.norm());
    }
  }

  // The flat render (a full image under broad light) and the pruned walk of the tree are two
  // routes to one sum: on random trees, with and without the unresolved estimates.
  void flatRenderEqualsThePrunedWalk_data() {
    QTest::addColumn<int>("channels");
    QTest::addColumn<int>("w");
    QTest::addColumn<int>("h");
    QTest::newRow("grey 13x11") << 1 << 13 << 11;
    QTest::newRow("rgb 16x16") << 3 << 16 << 16;
    QTest::newRow("rgb 1x7") << 3 << 1 << 7;
  }
  void flatRenderEqualsThePrunedWalk() {
    QFETCH(int, channels);
    QFETCH(int, w);
    QFETCH(int, h);
    for (uint32_t seed : {1u, 2u, 3u}) {
      const HierarchicalTensor t = RandomTensor(w, h, channels, 6, seed);
      t.Validate();
      const Image p = RandomPattern(t.rays(), channels, seed + 10);
      for (bool unresolved : {true, false}) {
        const Image flat = t.Render(p, unresolved), walked = PrunedRender(t, p, unresolved);
        QVERIFY2((flat - walked).norm() <= 1e-12 * walked.norm(),
                 "flat render differs from the tree walk");
        for (int c = 0; c < channels; ++c) {
          const Eigen::VectorXd want = Dense(t, c, unresolved) * p.col(c);
          QVERIFY((flat.col(c) - want).norm() <= 1e-6 * want.norm());
        }
      }
    }
  }

  // The parts of a full render are fixed and added in order, and the tree walk's threads each
  // write their own quadrants in the walk's order: one thread or four give the same image bit
  // for bit, on a tensor large enough to be rendered on threads. The walk is taken for sparse
  // light (a few blocks lit, as the engine's patterns) and for a region of the pixels.
  void renderIsTheSameOnAnyNumberOfThreads() {
    const HierarchicalTensor t = RandomTensor(48, 40, 3, 8, 7);
    QVERIFY(t.factors().size() >= HierarchicalTensor::kThreadedFactors);
    const Image p = RandomPattern(t.rays(), 3, 8);
    Image sparse = Image::Zero(t.rays(), 3);
    std::vector<uint8_t> region(size_t(t.rays()), 0);
    for (int y = 0; y < t.height(); ++y)
      for (int x = 0; x < t.width(); ++x) {
        const int64_t r = t.tree().ray(x, y);
        if ((x / 6 + y / 5) % 7 == 0) sparse.row(r) = p.row(r);
        if ((x / 4 + 2 * (y / 4)) % 3 == 1) region[size_t(r)] = 1;
      }
    QVERIFY(4 * (sparse.array() != 0).rowwise().any().count() < t.rays());
    std::vector<Image> images, walks, regions;
    for (int threads : {1, 2, 3, 4}) {
      HierarchicalTensor::SetRenderThreads(threads);
      QCOMPARE(HierarchicalTensor::RenderThreads(), threads);
      images.push_back(t.Render(p));
      walks.push_back(t.Render(sparse));
      regions.push_back(Image::Zero(t.rays(), 3));
      t.RenderInto(sparse, Coverage(region.data(), t.width(), t.height()), false, regions.back());
    }
    HierarchicalTensor::SetRenderThreads(0);
    for (const std::vector<Image>* set : {&images, &walks, &regions})
      for (const Image& im : *set)
        QVERIFY(std::memcmp(im.data(), (*set)[0].data(), size_t(im.size()) * sizeof(double)) == 0);
    const Image walked = PrunedRender(t, p, true);
    QVERIFY((images[0] - walked).norm() <= 1e-12 * walked.norm());
    for (int c = 0; c < 3; ++c) {
      const Eigen::VectorXd want = Dense(t, c, true) * sparse.col(c);
      QVERIFY((walks[0].col(c) - want).norm() <= 1e-6 * want.norm());
      const Eigen::VectorXd known = Dense(t, c, false) * sparse.col(c);
      for (int64_t r = 0; r < t.rays(); ++r)
        if (region[size_t(r)]) QVERIFY(std::abs(regions[0](r, c) - known[r]) <= 1e-6 * known.norm());
    }
  }

  // The flat render's list of leaves is rebuilt after any change, and a copy of the tensor
  // changed on its own renders its own leaves.
  void renderFollowsChangesToTheTensor() {
    HierarchicalTensor t = SampleTensor(3);
    const Image p = RandomPattern(t.rays(), 3, 4);
    const Image before = t.Render(p);
    HierarchicalTensor copy = t;
    // Turn the unresolved node into a leaf and change a pixel leaf's value, in the copy only.
    int32_t unresolved = -1, pixel = -1;
    for (int32_t i = 0; i < int32_t(copy.nodes().size()); ++i) {
      if (copy.node(i).kind == NodeKind::kUnresolved) unresolved = i;
      if (copy.node(i).kind == NodeKind::kPixel) pixel = i;
    }
    QVERIFY(unresolved >= 0 && pixel >= 0);
    copy.Resolve(unresolved);
    copy.SetPixel(pixel, Eigen::RowVectorXd::Constant(3, 9.0));
    const Image changed = copy.Render(p, false);
    for (int c = 0; c < 3; ++c) {
      const Eigen::VectorXd want = Dense(copy, c, false) * p.col(c);
      QVERIFY((changed.col(c) - want).norm() <= 1e-9 * want.norm());
    }
    QVERIFY((changed - t.Render(p, false)).norm() > 1e-3 * before.norm());
    QVERIFY((t.Render(p) - before).norm() == 0);
  }

  void incrementalUpdateTouchesOnlyTheChange() {
    const HierarchicalTensor t = SampleTensor(3);
    Image p = Image::Constant(t.rays(), 3, 0.25);
    Image out = t.Render(p);
    // Paint a 2x2 patch at (3, 2).
    const Block patch{3, 2, 2, 2};
    Image delta = Image::Zero(t.rays(), 3);
    for (int y = patch.y; y < patch.y + patch.h; ++y)
      for (int x = patch.x; x < patch.x + patch.w; ++x) delta.row(t.tree().ray(x, y)) << 0.5, 0.1, 0.7;
    t.RenderDelta(delta, patch, out);
    const Image full = t.Render(p + delta);
    QVERIFY((out - full).norm() <= 1e-9 * full.norm());
  }

  void roiLimitsTheRenderedPixels() {
    const HierarchicalTensor t = SampleTensor(1);
    const Image p = Image::Ones(t.rays(), 1);
    std::vector<uint8_t> mask(size_t(t.rays()), 0);
    mask[7] = mask[20] = 1;
    Image out = Image::Zero(t.rays(), 1);
    t.RenderInto(p, Coverage(mask.data(), t.width(), t.height()), true, out);
    const Image full = t.Render(p);
    QCOMPARE(out(7, 0), full(7, 0));
    QCOMPARE(out(20, 0), full(20, 0));
    // Pixel (5, 0) lies in a quadrant with no ROI pixel: no node writes to it.
    QVERIFY(full(5, 0) > 0);
    QCOMPARE(out(5, 0), 0.0);
  }

  void storageCountsLeafFactorsOnly() {
    const HierarchicalTensor t = SampleTensor(1);
    int64_t values = 0;
    for (int32_t i = 0; i < int32_t(t.nodes().size()); ++i) {
      const Node& n = t.node(i);
      if (n.kind == NodeKind::kRank1) values += t.tree().block(n.a).size() + t.tree().block(n.b).size();
      if (n.kind == NodeKind::kPixel) values += 1;
    }
    QCOMPARE(t.storage_bytes(), values * 4);
    const TensorCounts c = t.counts();
    QCOMPARE(c.empty, int64_t(1));
    QCOMPARE(c.unresolved, int64_t(1));
    QCOMPARE(c.subdivided, int64_t(2));
  }

  void validateCatchesBrokenStructure() {
    HierarchicalTensor t = SampleTensor(1);
    std::vector<Node> nodes = t.nodes();
    std::vector<float> factors = t.factors();
    nodes[2].factor = int64_t(factors.size()) + 10;
    HierarchicalTensor broken(6, 5, 1);
    broken.Assign(nodes, factors);
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, broken.Validate());
    nodes = t.nodes();
    factors[size_t(nodes[4].factor)] = std::numeric_limits<float>::quiet_NaN();
    broken.Assign(nodes, factors);
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, broken.Validate());
  }
};

SP_TEST_MAIN(TestTensor)
#include "test_tensor.moc"

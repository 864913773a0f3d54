// The G^2 scheduler: colourings are proper and economical on graphs of known chromatic number.

#include <algorithm>
#include <random>

#include "core/engine/scheduler.h"
#include "tests/test_main.h"

using sp::core::ColourDSatur;
using sp::core::GreedyCliqueSize;
using sp::core::IteratedGreedy;
using sp::core::ScheduleLitBlocks;
using sp::core::SquareGraph;

namespace {

std::vector<std::vector<int32_t>> Graph(int n, const std::vector<std::pair<int32_t, int32_t>>& edges) {
  std::vector<std::vector<int32_t>> g(static_cast<size_t>(n));
  for (auto [a, b] : edges) {
    g[size_t(a)].push_back(b);
    g[size_t(b)].push_back(a);
  }
  for (auto& adj : g) std::sort(adj.begin(), adj.end());
  return g;
}

// A random graph on n vertices with a planted k-colouring (vertex v in class v % k): each pair of
// vertices in different classes is an edge with probability `density`. Seeded, so fixed.
std::vector<std::vector<int32_t>> Planted(int n, int k, double density, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::pair<int32_t, int32_t>> e;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (i % k != j % k && double(rng() >> 11) * 0x1.0p-53 < density) e.emplace_back(i, j);
  return Graph(n, e);
}

int Colours(const std::vector<int32_t>& c) { return 1 + *std::max_element(c.begin(), c.end()); }

bool Proper(const std::vector<std::vector<int32_t>>& g, const std::vector<int32_t>& c) {
  for (size_t v = 0; v < g.size(); ++v)
    for (int32_t u : g[v])
      if (c[v] == c[size_t(u)]) return false;
  return true;
}

// DSatur as written down: among the uncoloured vertices, the one with the most distinct colours
// among its neighbours, then the highest degree, then the lowest index, takes the smallest colour
// none of its neighbours has. A plain O(n^2) scan, for checking the fast one against.
std::vector<int32_t> ReferenceDSatur(const std::vector<std::vector<int32_t>>& g) {
  const size_t n = g.size();
  std::vector<int32_t> colour(n, -1);
  for (size_t step = 0; step < n; ++step) {
    size_t best = n;
    size_t best_saturation = 0;
    for (size_t v = 0; v < n; ++v) {
      if (colour[v] >= 0) continue;
      std::vector<int32_t> seen;
      for (int32_t u : g[v])
        if (colour[size_t(u)] >= 0) seen.push_back(colour[size_t(u)]);
      std::sort(seen.begin(), seen.end());
      const size_t saturation = size_t(std::unique(seen.begin(), seen.end()) - seen.begin());
      if (best == n || saturation > best_saturation ||
          (saturation == best_saturation && g[v].size() > g[best].size())) {
        best = v;
        best_saturation = saturation;
      }
    }
    int32_t c = 0;
    while (std::any_of(g[best].begin(), g[best].end(), [&](int32_t u) { return colour[size_t(u)] == c; })) ++c;
    colour[best] = c;
  }
  return colour;
}

}  // namespace

class TestScheduler : public QObject {
  Q_OBJECT
 private slots:
  void knownChromaticNumbers_data() {
    QTest::addColumn<int>("n");
    QTest::addColumn<QString>("kind");
    QTest::addColumn<int>("expected");
    QTest::newRow("odd cycle C5") << 5 << "cycle" << 3;
    QTest::newRow("even cycle C8") << 8 << "cycle" << 2;
    QTest::newRow("complete K7") << 7 << "complete" << 7;
    QTest::newRow("grid 6x6 (bipartite)") << 36 << "grid" << 2;
    QTest::newRow("isolated vertices") << 10 << "none" << 1;
  }
  void knownChromaticNumbers() {
    QFETCH(int, n);
    QFETCH(QString, kind);
    QFETCH(int, expected);
    std::vector<std::pair<int32_t, int32_t>> e;
    if (kind == "cycle")
      for (int i = 0; i < n; ++i) e.emplace_back(i, (i + 1) % n);
    if (kind == "complete")
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) e.emplace_back(i, j);
    if (kind == "grid")
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 6; ++x) {
          if (x + 1 < 6) e.emplace_back(y * 6 + x, y * 6 + x + 1);
          if (y + 1 < 6) e.emplace_back(y * 6 + x, (y + 1) * 6 + x);
        }
    const auto g = Graph(n, e);
    const auto c = ColourDSatur(g);
    QVERIFY(Proper(g, c));
    QCOMPARE(Colours(c), expected);
    // The clique bound is a clique's size: at most the chromatic number, equal to it on these.
    QCOMPARE(GreedyCliqueSize(g), kind == "cycle" && n % 2 ? 2 : expected);
  }

  void cliqueBoundFindsAPlantedClique() {
    // A sparse random graph with a clique on 9 of its 80 vertices added.
    auto g = Planted(80, 80, 0.05, 7);
    std::vector<std::pair<int32_t, int32_t>> e;
    for (size_t v = 0; v < g.size(); ++v)
      for (int32_t u : g[v])
        if (int32_t(v) < u) e.emplace_back(int32_t(v), u);
    const std::vector<int32_t> members = {3, 11, 17, 29, 40, 41, 55, 62, 78};
    for (size_t i = 0; i < members.size(); ++i)
      for (size_t j = i + 1; j < members.size(); ++j) e.emplace_back(members[i], members[j]);
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    g = Graph(80, e);
    const int clique = GreedyCliqueSize(g);
    QVERIFY2(clique >= 9, qPrintable(QString::number(clique)));
    QVERIFY(clique <= Colours(ColourDSatur(g)));
    QCOMPARE(GreedyCliqueSize({}), 0);
  }

  // G^2 and the clique search run on threads; the schedule is the same on any number of them.
  // Graphs of 3,000 vertices, above the size from which the threads are used.
  void scheduleIsTheSameOnAnyNumberOfThreads() {
    for (const uint64_t seed : {3u, 4u}) {
      std::mt19937_64 rng(seed);
      std::vector<std::pair<int32_t, int32_t>> e;
      const int n = 3000;
      for (int k = 0; k < 6 * n; ++k) e.emplace_back(int32_t(rng() % n), int32_t(rng() % n));
      std::vector<sp::core::Schedule> runs;
      for (const int threads : {1, 2, 4}) runs.push_back(ScheduleLitBlocks(n, e, {}, false, threads));
      QVERIFY(runs[0].clique_bound >= 3);
      for (const sp::core::Schedule& s : runs) {
        QCOMPARE(s.patterns, runs[0].patterns);
        QCOMPARE(s.square_edges, runs[0].square_edges);
        QCOMPARE(s.clique_bound, runs[0].clique_bound);
        QCOMPARE(s.dsatur_colours, runs[0].dsatur_colours);
      }
      std::vector<std::vector<int32_t>> g(static_cast<size_t>(n));
      for (auto [a, b] : e)
        if (a != b) {
          g[size_t(a)].push_back(b);
          g[size_t(b)].push_back(a);
        }
      for (auto& adj : g) {
        std::sort(adj.begin(), adj.end());
        adj.erase(std::unique(adj.begin(), adj.end()), adj.end());
      }
      const auto sq = SquareGraph(g, 1);
      QCOMPARE(SquareGraph(g, 4), sq);
      QCOMPARE(GreedyCliqueSize(sq, 4), GreedyCliqueSize(sq, 1));
    }
  }

  void dsaturTakesTheVerticesInDSaturOrder() {
    // Random graphs with many ties in saturation and degree: the colouring is the reference's,
    // vertex for vertex.
    for (const uint64_t seed : {5u, 6u, 7u}) {
      std::mt19937_64 rng(seed);
      const int n = 300;
      std::vector<std::pair<int32_t, int32_t>> e;
      for (int k = 0; k < 3 * n; ++k) {
        const int32_t a = int32_t(rng() % n), b = int32_t(rng() % n);
        if (a != b) e.emplace_back(a, b);
      }
      auto g = Graph(n, e);
      for (auto& adj : g) adj.erase(std::unique(adj.begin(), adj.end()), adj.end());
      QCOMPARE(ColourDSatur(g), ReferenceDSatur(g));
      const auto sq = SquareGraph(g, 1);
      QCOMPARE(ColourDSatur(sq), ReferenceDSatur(sq));
    }
  }

  void iteratedGreedyNeverAddsColours() {
    // Graphs with a planted 5-colouring, where DSatur often needs more: iterated greedy keeps
    // the colouring proper, never takes more colours than DSatur's, and saves some over them.
    int dsatur_total = 0, greedy_total = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const auto g = Planted(150, 5, 0.25, seed);
      const auto start = ColourDSatur(g);
      const int clique = GreedyCliqueSize(g);
      const auto c = IteratedGreedy(g, start, clique);
      QVERIFY(Proper(g, c));
      QVERIFY(Colours(c) <= Colours(start));
      QVERIFY(Colours(c) >= clique);
      dsatur_total += Colours(start);
      greedy_total += Colours(c);
    }
    qInfo("planted 5-colourable graphs, 20 seeds: DSatur %d colours, iterated greedy %d", dsatur_total,
          greedy_total);
    QVERIFY(greedy_total < dsatur_total);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, IteratedGreedy(Graph(3, {}), {0, 0}));
  }

  void squareOfAPath() {
    // Path 0-1-2-3-4: in the square, i and j are adjacent iff |i - j| <= 2.
    const auto sq = SquareGraph(Graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}));
    QCOMPARE(sq[0], (std::vector<int32_t>{1, 2}));
    QCOMPARE(sq[2], (std::vector<int32_t>{0, 1, 3, 4}));
    QCOMPARE(sq[4], (std::vector<int32_t>{2, 3}));
  }

  void scheduleSeparatesSecondNeighbours() {
    // Star: 0 unknown to 1, 2, 3. Leaves must not share a pattern with each other (they share
    // the unknown neighbour 0), nor with 0. 4 is isolated and may join any pattern.
    const auto s = ScheduleLitBlocks(5, {{0, 1}, {0, 2}, {0, 3}, {2, 2}});
    QCOMPARE(int(s.patterns.size()), 4);
    QCOMPARE(s.conflict_edges, int64_t(3));
    QCOMPARE(s.square_edges, int64_t(6));
    QCOMPARE(s.clique_bound, 4);
    QCOMPARE(s.dsatur_colours, 4);
    std::vector<int> seen(5, 0);
    for (const auto& p : s.patterns)
      for (int32_t v : p) ++seen[size_t(v)];
    QCOMPARE(seen, (std::vector<int>{1, 1, 1, 1, 1}));
  }

  void unlitVertexStillSeparatesItsNeighbours() {
    // The same star with its centre 0 not lit (its image derived): 1, 2 and 3 still share the
    // unknown region 0 and need a pattern each; 0 is in no pattern; 4 joins one of them.
    const auto s = ScheduleLitBlocks(5, {{0, 1}, {0, 2}, {0, 3}}, {0, 1, 1, 1, 1});
    QCOMPARE(int(s.patterns.size()), 3);
    QCOMPARE(s.square_edges, int64_t(3));
    std::vector<int> seen(5, 0);
    for (const auto& p : s.patterns)
      for (int32_t v : p) ++seen[size_t(v)];
    QCOMPARE(seen, (std::vector<int>{0, 1, 1, 1, 1}));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, ScheduleLitBlocks(3, {{0, 1}}, {1, 1}));
  }

  void recolouredScheduleStaysSeparable() {
    // A random sparse G on 300 vertices: with recolouring the schedule keeps every block in one
    // pattern, no two blocks of a pattern adjacent in G^2, and takes no more patterns than
    // DSatur's, nor fewer than the clique bound.
    std::mt19937_64 rng(3);
    std::vector<std::pair<int32_t, int32_t>> e;
    for (int k = 0; k < 1500; ++k) e.emplace_back(int32_t(rng() % 300), int32_t(rng() % 300));
    const auto plain = ScheduleLitBlocks(300, e);
    const auto recoloured = ScheduleLitBlocks(300, e, {}, true);
    QCOMPARE(int(plain.patterns.size()), plain.dsatur_colours);
    QCOMPARE(recoloured.dsatur_colours, plain.dsatur_colours);
    QVERIFY(int(recoloured.patterns.size()) <= plain.dsatur_colours);
    QVERIFY(int(recoloured.patterns.size()) >= recoloured.clique_bound);
    qInfo("random G: clique bound %d, DSatur %d, recoloured %d", recoloured.clique_bound, plain.dsatur_colours,
          int(recoloured.patterns.size()));
    std::vector<std::pair<int32_t, int32_t>> undirected = e;
    const auto sq = SquareGraph(Graph(300, [&] {
      std::vector<std::pair<int32_t, int32_t>> d;
      for (auto [x, y] : undirected)
        if (x != y) d.emplace_back(std::min(x, y), std::max(x, y));
      std::sort(d.begin(), d.end());
      d.erase(std::unique(d.begin(), d.end()), d.end());
      return d;
    }()));
    std::vector<int32_t> colour(300, -1);
    for (size_t p = 0; p < recoloured.patterns.size(); ++p)
      for (int32_t v : recoloured.patterns[p]) {
        QCOMPARE(colour[size_t(v)], -1);
        colour[size_t(v)] = int32_t(p);
      }
    QVERIFY(std::find(colour.begin(), colour.end(), -1) == colour.end());
    QVERIFY(Proper(sq, colour));
  }

  void rejectsOutOfRangeEdges() {
    QVERIFY_THROWS_EXCEPTION(std::out_of_range, ScheduleLitBlocks(3, {{0, 3}}));
  }
};

SP_TEST_MAIN(TestScheduler)
#include "test_scheduler.moc"

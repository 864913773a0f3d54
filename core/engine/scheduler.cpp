#include "core/engine/scheduler.h"

#include <algorithm>
#include <atomic>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

#include "core/base/parallel.h"

namespace sp::core {

namespace {

// The most threads G^2 and the clique search run on.
constexpr int kMostSchedulerThreads = 8;

}  // namespace

std::vector<std::vector<int32_t>> SquareGraph(const std::vector<std::vector<int32_t>>& g, int threads) {
  const size_t n = g.size();
  std::vector<std::vector<int32_t>> sq(n);
  threads = n >= 1024 ? ThreadsFor(threads, kMostSchedulerThreads) : 1;
  // Each thread's marks: mark[y] == x once y is listed for x.
  std::vector<std::vector<int32_t>> marks(size_t(threads), std::vector<int32_t>(n, -1));
  ParallelForOnThreads(n, threads, [&](size_t x, int t) {
    std::vector<int32_t>& mark = marks[size_t(t)];
    std::vector<int32_t>& out = sq[x];
    mark[x] = int32_t(x);
    for (int32_t k : g[x]) {
      if (mark[size_t(k)] != int32_t(x)) {
        mark[size_t(k)] = int32_t(x);
        out.push_back(k);
      }
      for (int32_t y : g[size_t(k)]) {
        if (mark[size_t(y)] != int32_t(x)) {
          mark[size_t(y)] = int32_t(x);
          out.push_back(y);
        }
      }
    }
    std::sort(out.begin(), out.end());
  }, 64);
  return sq;
}

std::vector<int32_t> ColourDSatur(const std::vector<std::vector<int32_t>>& g) {
  const int32_t n = int32_t(g.size());
  std::vector<int32_t> colour(static_cast<size_t>(n), -1);
  // Distinct neighbour colours per vertex, kept as sorted small vectors.
  std::vector<std::vector<int32_t>> seen(static_cast<size_t>(n));
  // Order: highest saturation, then highest degree, then lowest index.
  using Key = std::tuple<int32_t, int32_t, int32_t>;  // (-saturation, -degree, vertex)
  std::set<Key> queue;
  for (int32_t v = 0; v < n; ++v) queue.insert({0, -int32_t(g[size_t(v)].size()), v});
  std::vector<char> used;
  while (!queue.empty()) {
    const int32_t v = std::get<2>(*queue.begin());
    queue.erase(queue.begin());
    // Smallest colour not among the neighbours' colours.
    const std::vector<int32_t>& s = seen[size_t(v)];
    int32_t c = 0;
    for (int32_t k : s) {
      if (k == c) ++c;
      else if (k > c) break;
    }
    colour[size_t(v)] = c;
    for (int32_t u : g[size_t(v)]) {
      if (colour[size_t(u)] >= 0) continue;
      std::vector<int32_t>& su = seen[size_t(u)];
      auto it = std::lower_bound(su.begin(), su.end(), c);
      if (it != su.end() && *it == c) continue;
      queue.erase({-int32_t(su.size()), -int32_t(g[size_t(u)].size()), u});
      su.insert(it, c);
      queue.insert({-int32_t(su.size()), -int32_t(g[size_t(u)].size()), u});
    }
  }
  return colour;
}

namespace {

int32_t ColourCount(const std::vector<int32_t>& colour) {
  int32_t count = 0;
  for (int32_t c : colour) count = std::max(count, c + 1);
  return count;
}

}  // namespace

int32_t GreedyCliqueSize(const std::vector<std::vector<int32_t>>& g, int threads) {
  const int32_t n = int32_t(g.size());
  if (n == 0) return 0;
  // Starts: the vertices of highest degree, at most kStarts of them (a large clique holds
  // vertices of high degree), which keeps the search to O(kStarts * clique * degree).
  constexpr int32_t kStarts = 512;
  auto by_degree = [&](int32_t x, int32_t y) { return g[size_t(x)].size() > g[size_t(y)].size(); };
  std::vector<int32_t> starts(static_cast<size_t>(n));
  for (int32_t v = 0; v < n; ++v) starts[size_t(v)] = v;
  std::stable_sort(starts.begin(), starts.end(), by_degree);
  if (n > kStarts) starts.resize(size_t(kStarts));
  // Per thread: adjacent[x], how many members of the clique so far x is adjacent to (zero
  // between starts), and the scratch lists.
  threads = n >= 1024 ? ThreadsFor(threads, kMostSchedulerThreads) : 1;
  struct Scratch {
    std::vector<int32_t> adjacent, order, touched;
  };
  std::vector<Scratch> scratch(static_cast<size_t>(threads));
  for (Scratch& sc : scratch) sc.adjacent.assign(static_cast<size_t>(n), 0);
  // The largest clique so far: a start whose degree cannot beat it is skipped, which changes
  // which starts are searched but not the largest size found.
  std::atomic<int32_t> best{1};
  ParallelForOnThreads(starts.size(), threads, [&](size_t k, int t) {
    const int32_t v = starts[k];
    std::vector<int32_t>& adjacent = scratch[size_t(t)].adjacent;
    std::vector<int32_t>& order = scratch[size_t(t)].order;
    std::vector<int32_t>& touched = scratch[size_t(t)].touched;
    const std::vector<int32_t>& nv = g[size_t(v)];
    if (int32_t(nv.size()) + 1 <= best.load()) return;  // no clique from v can beat the best
    order.assign(nv.begin(), nv.end());
    std::stable_sort(order.begin(), order.end(), by_degree);
    int32_t size = 1;
    touched.assign(nv.begin(), nv.end());
    for (int32_t x : nv) adjacent[size_t(x)] = 1;
    // One pass: a neighbour that misses a member now misses it for good, as members only join.
    for (int32_t u : order) {
      if (adjacent[size_t(u)] != size) continue;
      ++size;
      for (int32_t y : g[size_t(u)]) {
        if (adjacent[size_t(y)] == 0) touched.push_back(y);
        ++adjacent[size_t(y)];
      }
    }
    for (int32_t x : touched) adjacent[size_t(x)] = 0;
    for (int32_t seen = best.load(); size > seen && !best.compare_exchange_weak(seen, size);) {
    }
  }, 4);
  return best.load();
}

std::vector<int32_t> IteratedGreedy(const std::vector<std::vector<int32_t>>& g,
                                    std::vector<int32_t> colour, int32_t lower_bound, int rounds,
                                    int patience) {
  const size_t n = g.size();
  if (colour.size() != n) throw std::invalid_argument("IteratedGreedy: one colour per vertex expected");
  int32_t colours = ColourCount(colour);
  std::vector<int32_t> best = colour;
  int32_t best_colours = colours;
  // A fixed generator, drawn from by hand so that the order does not depend on the library.
  std::mt19937_64 rng(20061);
  std::vector<int32_t> next(n);
  size_t max_degree = 0;
  for (const auto& adj : g) max_degree = std::max(max_degree, adj.size());
  std::vector<int32_t> used;  // used[c] == v: colour c is taken by a neighbour of v
  int stale = 0;
  for (int round = 0; round < rounds && best_colours > lower_bound && stale < patience; ++round) {
    // The colour classes, and their order for this round.
    std::vector<std::vector<int32_t>> classes(static_cast<size_t>(colours));
    for (size_t v = 0; v < n; ++v) classes[size_t(colour[v])].push_back(int32_t(v));
    std::vector<int32_t> order(static_cast<size_t>(colours));
    for (int32_t c = 0; c < colours; ++c) order[size_t(c)] = c;
    auto by = [&](auto key) {
      std::stable_sort(order.begin(), order.end(), [&](int32_t x, int32_t y) { return key(x) > key(y); });
    };
    switch (round % 4) {
      case 0: std::reverse(order.begin(), order.end()); break;
      case 1: by([&](int32_t c) { return classes[size_t(c)].size(); }); break;
      case 2:
        by([&](int32_t c) {
          int64_t degree = 0;
          for (int32_t v : classes[size_t(c)]) degree += int64_t(g[size_t(v)].size());
          return degree;
        });
        break;
      default:
        for (size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[size_t(rng() % k)]);
    }
    // First fit in that order.
    std::fill(next.begin(), next.end(), -1);
    used.assign(max_degree + 1, -1);  // first fit takes a colour <= the vertex's degree
    int32_t count = 0;
    for (int32_t c : order)
      for (int32_t v : classes[size_t(c)]) {
        for (int32_t u : g[size_t(v)])
          if (next[size_t(u)] >= 0) used[size_t(next[size_t(u)])] = v;
        int32_t k = 0;
        while (used[size_t(k)] == v) ++k;
        next[size_t(v)] = k;
        count = std::max(count, k + 1);
      }
    colour.swap(next);
    colours = count;
    if (colours < best_colours) {
      best = colour;
      best_colours = colours;
      stale = 0;
    } else {
      ++stale;
    }
  }
  return best;
}

Schedule ScheduleLitBlocks(int32_t vertex_count,
                           const std::vector<std::pair<int32_t, int32_t>>& unknown,
                           const std::vector<uint8_t>& lit, bool recolour, int threads) {
  if (!lit.empty() && lit.size() != size_t(vertex_count))
    throw std::invalid_argument("ScheduleLitBlocks: one lit flag per vertex expected");
  std::vector<std::vector<int32_t>> g(static_cast<size_t>(vertex_count));
  for (const auto& [x, y] : unknown) {
    if (x < 0 || y < 0 || x >= vertex_count || y >= vertex_count)
      throw std::out_of_range("ScheduleLitBlocks: edge names a vertex out of range");
    if (x == y) continue;
    g[size_t(x)].push_back(y);
    g[size_t(y)].push_back(x);
  }
  Schedule s;
  for (auto& adj : g) {
    std::sort(adj.begin(), adj.end());
    adj.erase(std::unique(adj.begin(), adj.end()), adj.end());
    s.conflict_edges += int64_t(adj.size());
  }
  s.conflict_edges /= 2;
  auto sq = SquareGraph(g, threads);
  // G^2 among the lit vertices only, renumbered in order.
  std::vector<int32_t> vertex;  // lit vertex k is vertex[k]
  std::vector<int32_t> index(size_t(vertex_count), -1);
  for (int32_t v = 0; v < vertex_count; ++v)
    if (lit.empty() || lit[size_t(v)]) {
      index[size_t(v)] = int32_t(vertex.size());
      vertex.push_back(v);
    }
  if (vertex.size() < size_t(vertex_count)) {
    std::vector<std::vector<int32_t>> sub(vertex.size());
    for (size_t k = 0; k < vertex.size(); ++k)
      for (int32_t u : sq[size_t(vertex[k])])
        if (index[size_t(u)] >= 0) sub[k].push_back(index[size_t(u)]);
    sq.swap(sub);
  }
  for (const auto& adj : sq) s.square_edges += int64_t(adj.size());
  s.square_edges /= 2;
  std::vector<int32_t> colour = ColourDSatur(sq);
  s.dsatur_colours = ColourCount(colour);
  s.clique_bound = GreedyCliqueSize(sq, threads);
  if (recolour && s.dsatur_colours > s.clique_bound) colour = IteratedGreedy(sq, std::move(colour), s.clique_bound);
  const int32_t count = ColourCount(colour);
  s.patterns.resize(size_t(count));
  for (size_t k = 0; k < vertex.size(); ++k) s.patterns[size_t(colour[k])].push_back(vertex[k]);
  return s;
}

}  // namespace sp::core

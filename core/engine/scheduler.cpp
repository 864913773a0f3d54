#include "core/engine/scheduler.h"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <tuple>

namespace sp::core {

std::vector<std::vector<int32_t>> SquareGraph(const std::vector<std::vector<int32_t>>& g) {
  const size_t n = g.size();
  std::vector<std::vector<int32_t>> sq(n);
  std::vector<int32_t> mark(n, -1);
  for (size_t x = 0; x < n; ++x) {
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
  }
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

Schedule ScheduleLitBlocks(int32_t vertex_count,
                           const std::vector<std::pair<int32_t, int32_t>>& unknown,
                           const std::vector<uint8_t>& lit) {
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
  auto sq = SquareGraph(g);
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
  const std::vector<int32_t> colour = ColourDSatur(sq);
  int32_t count = 0;
  for (int32_t c : colour) count = std::max(count, c + 1);
  s.patterns.resize(size_t(count));
  for (size_t k = 0; k < vertex.size(); ++k) s.patterns[size_t(colour[k])].push_back(vertex[k]);
  return s;
}

}  // namespace sp::core

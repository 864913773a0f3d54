#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace sp::core {

// The patterns of one level: each is a set of lit-block indices that may be lit together.
struct Schedule {
  std::vector<std::vector<int32_t>> patterns;
  int64_t conflict_edges = 0;   // edges of G (pairs with unknown transport)
  int64_t square_edges = 0;     // edges of G^2
};

// Schedules the lit blocks of one level (paper section 5.2). `unknown` lists the pairs of lit
// blocks whose transport is not yet known (the edges of the conflict graph G; self pairs are
// ignored). Two blocks may share a pattern iff no block has unknown transport to both, i.e. iff
// they are not adjacent in G^2, so the patterns are the colour classes of G^2. Colours with
// DSatur (Brelaz 1979), ties broken by degree and then by index, so the result is deterministic.
// `lit` (one flag per vertex; empty: all) names the blocks to light: a block that is not lit
// (its image is derived from others) still joins two neighbours as a region of G, but gets no
// colour and is in no pattern.
Schedule ScheduleLitBlocks(int32_t vertex_count,
                           const std::vector<std::pair<int32_t, int32_t>>& unknown,
                           const std::vector<uint8_t>& lit = {});

// Adjacency lists of the square of a graph given by adjacency lists (sorted, no self loops).
std::vector<std::vector<int32_t>> SquareGraph(const std::vector<std::vector<int32_t>>& g);

// DSatur colouring of a graph given by sorted adjacency lists; returns one colour per vertex.
std::vector<int32_t> ColourDSatur(const std::vector<std::vector<int32_t>>& g);

}  // namespace sp::core

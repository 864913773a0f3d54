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
  // Colours of G^2 (the patterns) as DSatur found them, before iterated greedy recolouring.
  int32_t dsatur_colours = 0;
  // Size of a clique of G^2 found by a greedy search: no colouring, so no schedule of this
  // level, can take fewer patterns.
  int32_t clique_bound = 0;
};

// Schedules the lit blocks of one level (paper section 5.2). `unknown` lists the pairs of lit
// blocks whose transport is not yet known (the edges of the conflict graph G; self pairs are
// ignored). Two blocks may share a pattern iff no block has unknown transport to both, i.e. iff
// they are not adjacent in G^2, so the patterns are the colour classes of G^2. Colours with
// DSatur (Brelaz 1979), ties broken by degree and then by index, and with `recolour` then by
// iterated greedy (IteratedGreedy) while the colours stand above the clique bound; the result
// is deterministic: the same on any number of `threads` (G^2 and the clique search run on
// them; 0: one per core).
// `lit` (one flag per vertex; empty: all) names the blocks to light: a block that is not lit
// (its image is derived from others) still joins two neighbours as a region of G, but gets no
// colour and is in no pattern.
Schedule ScheduleLitBlocks(int32_t vertex_count,
                           const std::vector<std::pair<int32_t, int32_t>>& unknown,
                           const std::vector<uint8_t>& lit = {}, bool recolour = false,
                           int threads = 1);

// Adjacency lists of the square of a graph given by adjacency lists (sorted, no self loops),
// each vertex's on one of `threads` threads (0: one per core).
std::vector<std::vector<int32_t>> SquareGraph(const std::vector<std::vector<int32_t>>& g, int threads = 1);

// DSatur colouring of a graph given by sorted adjacency lists; returns one colour per vertex.
std::vector<int32_t> ColourDSatur(const std::vector<std::vector<int32_t>>& g);

// Iterated greedy recolouring (Culberson and Luo 1996): the vertices are listed colour class by
// colour class, the classes in a new order each round (reversed, largest first, the most
// constrained first, or shuffled by a fixed seed), and coloured first-fit in that order. A round
// never takes more colours than the colouring it starts from. Stops after `rounds` rounds, after
// `patience` rounds without a colour saved, or on reaching `lower_bound`. Returns the colouring
// with the fewest colours, numbered from 0.
std::vector<int32_t> IteratedGreedy(const std::vector<std::vector<int32_t>>& g,
                                    std::vector<int32_t> colour, int32_t lower_bound = 0,
                                    int rounds = 16, int patience = 8);

// Size of a clique found greedily: from each of the 512 vertices of highest degree (all of them
// in smaller graphs), its neighbours are added in order of falling degree when they are
// adjacent to the whole clique so far. A lower bound on the colours of any proper colouring.
// Sorted adjacency lists, no self loops. The starts are searched on `threads` threads (0: one
// per core); the size found does not depend on them.
int32_t GreedyCliqueSize(const std::vector<std::vector<int32_t>>& g, int threads = 1);

}  // namespace sp::core

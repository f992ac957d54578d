// Cell grid hot loops: the O(N) rebuild and the pair query of the collision search, against the
// O(N²) brute force that the grid replaces.
//
// Scenes are the paper's slab (H = 1.75σ, square in x–y, side from the density) in two starts:
//  - Lattice: the two-layer square crystal of lattice_placement at ρ = 0.75. Its particles are
//    numbered in site order, so neighbours in space are neighbours in memory.
//  - Disordered: random_placement at ρ = 0.4. In this slab insertion jams near ρ = 0.48 (at
//    N = 65536 it stops short there, and at ρ = 0.5 already for N = 512); 0.4 leaves a margin
//    and places 65536 spheres in about a second. Its particles are numbered in insertion
//    order, so a neighbour is anywhere in memory: the realistic case after a simulation has
//    mixed the particles.
// Both starts are hard-sphere configurations, so the "pairs" counter (pairs closer than 1σ per
// particle) is zero: the benchmark times finding and rejecting the candidates, which is the cost
// the collision search pays. The "candidates" counter is the candidate pairs per particle.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>

#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/brute_force.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/pairs_within.hpp"
#include "scenes.hpp"

namespace {

using granlayer::Index;

using bench::Disordered;
using bench::Lattice;
using bench::Scene;
using bench::scene;

// Contact range: the cell size and the cutoff of the collision search.
template <class S>
constexpr S contact = S(1);

template <class S, class Start>
void BM_CellGrid_Rebuild(benchmark::State& state) {
  const Index n = state.range(0);
  const Scene<S>& s = scene<S, Start>(n);
  granlayer::CellGrid<S> grid(s.slab, contact<S>);
  for (auto _ : state) {
    grid.rebuild(s.positions);
    benchmark::DoNotOptimize(grid.particles_in(0).data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

template <class Structure, class S>
void time_pairs_within(benchmark::State& state, Structure& structure, const Scene<S>& s) {
  const Index n = s.positions.cols();
  structure.rebuild(s.positions);
  std::int64_t candidates = 0;
  structure.for_each_candidate_pair([&](Index, Index) { ++candidates; });
  std::int64_t pairs = 0;
  for (auto _ : state) {
    pairs = 0;
    granlayer::for_each_pair_within(structure, s.slab, s.positions, contact<S>,
                                    [&](Index, Index, const auto&, S) { ++pairs; });
    benchmark::DoNotOptimize(pairs);
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["candidates"] = double(candidates) / double(n);
  state.counters["pairs"] = double(pairs) / double(n);
}

template <class S, class Start>
void BM_CellGrid_PairsWithin(benchmark::State& state) {
  const Scene<S>& s = scene<S, Start>(state.range(0));
  granlayer::CellGrid<S> grid(s.slab, contact<S>);
  time_pairs_within(state, grid, s);
}

template <class S, class Start>
void BM_BruteForce_PairsWithin(benchmark::State& state) {
  const Scene<S>& s = scene<S, Start>(state.range(0));
  granlayer::BruteForcePairs<S> all;
  time_pairs_within(state, all, s);
}

// The grid's ladder reaches 65536 (positions 0.75 MB in float, 1.5 MB in double, past the
// per-core L2); the brute force stops at 4096, where one query already takes milliseconds.
void grid_ladder(benchmark::internal::Benchmark* b) { b->RangeMultiplier(2)->Range(512, 65536); }
void brute_ladder(benchmark::internal::Benchmark* b) { b->RangeMultiplier(2)->Range(512, 4096); }

}  // namespace

BENCHMARK_TEMPLATE(BM_CellGrid_Rebuild, float, Lattice)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_Rebuild, double, Lattice)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_Rebuild, float, Disordered)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_Rebuild, double, Disordered)->Apply(grid_ladder);

BENCHMARK_TEMPLATE(BM_CellGrid_PairsWithin, float, Lattice)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_PairsWithin, double, Lattice)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_PairsWithin, float, Disordered)->Apply(grid_ladder);
BENCHMARK_TEMPLATE(BM_CellGrid_PairsWithin, double, Disordered)->Apply(grid_ladder);

BENCHMARK_TEMPLATE(BM_BruteForce_PairsWithin, float, Lattice)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_BruteForce_PairsWithin, double, Lattice)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_BruteForce_PairsWithin, float, Disordered)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_BruteForce_PairsWithin, double, Disordered)->Apply(brute_ladder);

BENCHMARK_MAIN();

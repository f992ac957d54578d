// The event-driven engine's neighbour updates alone, on melted slab states (H = 1.75σ,
// ρ = 0.75, 20 collisions per sphere from the lattice): a shell-list rebuild (ShellLists::exit:
// the sphere leaves its old partners' lists, gets a new centre and finds its new partners in
// the cells around it) and a cell crossing (CellCrossing::exit: the sphere moves to the next
// cell). Spheres are visited in a fixed random order, each moved a skin length (for lists) or
// one cell (for cells) and back on its next visit, so the state stays the melted one. Items
// are updates. In a run at ρ = 0.75 there are about 0.2 rebuilds per collision with the
// default skin, and 1.9 cell crossings with cells (docs/notes/performance-log.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <numeric>
#include <vector>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;

namespace {

struct MeltedSlab {
  Slab<> slab;
  Matrix3X<double> positions;
};

const MeltedSlab& melted_slab(Index n) {
  static std::map<Index, MeltedSlab> cache;
  auto found = cache.find(n);
  if (found == cache.end()) {
    const Slab<> slab = square_slab_for_density<double>(n, 0.75);
    Random random(2048);
    const Matrix3X<double> r = lattice_placement(slab, n, random);
    Matrix3X<double> v(3, n);
    thermal_velocities(v, 1.0, random);
    EventDrivenEngine<Slab<>> engine({.geometry = slab, .positions = r, .velocities = v});
    engine.run_collisions(20 * n);
    found = cache.emplace(n, MeltedSlab{slab, engine.positions()}).first;
  }
  return found->second;
}

std::vector<Index> visiting_order(Index n) {
  std::vector<Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Index{0});
  Random random(7);
  for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[random.below(k)]);
  return order;
}

void BM_ShellLists_Rebuild(benchmark::State& state) {
  const Index n = state.range(0);
  const MeltedSlab& scene = melted_slab(n);
  Matrix3X<double> r = scene.positions;
  ShellLists lists;
  lists.setup(scene.slab, n);
  for (Index i = 0; i < n; ++i) lists.insert(i, r.col(i));
  lists.finish_insertion();
  const std::vector<Index> order = visiting_order(n);
  const double skin = ShellListOptions{}.skin * scene.slab.diameter;
  std::vector<int> away(static_cast<std::size_t>(n), 0);
  std::size_t k = 0;
  for (auto _ : state) {
    const Index i = order[k++ % order.size()];
    // Out along x by the skin, back on the next visit.
    int& out = away[std::size_t(i)];
    const Vec3<double> moved = r.col(i) + Vec3<double>(out ? -skin : skin, 0, 0);
    out = 1 - out;
    r.col(i) = moved + lists.exit(i, 0, moved, [&](Index j) { return Vec3<double>(r.col(j)); });
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_list_length"] = lists.mean_list_length();
}

void BM_CellCrossing_Exit(benchmark::State& state) {
  const Index n = state.range(0);
  const MeltedSlab& scene = melted_slab(n);
  CellCrossing cells;
  cells.setup(scene.slab, n);
  for (Index i = 0; i < n; ++i) cells.insert(i, scene.positions.col(i));
  const std::vector<Index> order = visiting_order(n);
  std::vector<int> away(static_cast<std::size_t>(n), 0);
  std::size_t k = 0;
  for (auto _ : state) {
    const Index i = order[k++ % order.size()];
    int& out = away[std::size_t(i)];
    const int code = out ? 0 : 1;  // −x back, +x out
    out = 1 - out;
    benchmark::DoNotOptimize(
        cells.exit(i, code, scene.positions.col(i), [](Index) { return Vec3<double>::Zero().eval(); }));
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_ShellLists_Rebuild)->Arg(2048)->Arg(16384)->Arg(131072);
BENCHMARK(BM_CellCrossing_Exit)->Arg(2048)->Arg(16384)->Arg(131072);

BENCHMARK_MAIN();

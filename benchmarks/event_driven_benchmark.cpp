// Whole-run throughput of the event-driven engine: sphere–sphere collisions per second of an
// elastic slab (H = 1.75σ), for both neighbour schemes, over a size ladder at ρ = 0.60 and 0.75
// and a density ladder at N = 2048. Each state is melted from the lattice start (20 collisions
// per sphere) before timing; the timed loop runs on from there, so later iterations continue
// the same trajectory. Items are sphere–sphere collisions; plate collisions and neighbour
// events are reported per collision as counters.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <type_traits>
#include <utility>

#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/make_forcing.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/compressed_placement.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/collisional_pressure.hpp"

using namespace granlayer;

namespace {

struct Cells : HardSpherePolicies {
  using neighbors = CellCrossing;
};
struct Lists : HardSpherePolicies {
  using neighbors = ShellLists;
};
// The pressure observer on: its cost is the difference to Lists on the same state.
struct ListsMeasured : Lists {
  using observer = CollisionalPressure;
};

// Driven scenes (N = 2048, ρ = 0.75): each forcing with the global sink (elastic collisions,
// the paper's kick 0.1 √(2T)), and global kicks with inelastic collisions (e = e_wall = 0.9,
// kick 0.1 √2, TC model 1e-6). Their cost is read as a ratio to Lists, the unforced elastic run.
template <class F, class D>
struct Driven : Lists {
  using forcing = F;
  using dissipation = D;
};
using GlobalKickSink = Driven<GlobalKick, GlobalSink>;
using LocalKickSink = Driven<LocalKick, GlobalSink>;
using HotWallSink = Driven<HotWall, GlobalSink>;
using GlobalKickInelastic = Driven<GlobalKick, InelasticCollisions>;
// The same scene with rough spheres (β = β_w = 0, e = e_w = 0.9): the cost of a spin per sphere
// and of the tangential impulse, read as a ratio to GlobalKickInelastic.
struct GlobalKickRough : GlobalKickInelastic {
  using collision = RoughHardSphereCollision<double>;
};

template <class Policies>
typename Policies::collision benchmark_rule() {
  if constexpr (std::is_same_v<Policies, GlobalKickRough>) {
    return {.restitution = 0.9, .wall_restitution = 0.9, .tangential_restitution = 0,
            .wall_tangential_restitution = 0};
  } else {
    constexpr bool inelastic = std::is_same_v<Policies, GlobalKickInelastic>;
    return {inelastic ? 0.9 : 1.0, inelastic ? 0.9 : 1.0};
  }
}

template <class Forcing>
Forcing paper_forcing() {
  return make_forcing<Forcing>(KickOptions{.kick = 0.1 * std::sqrt(2.0)});
}

template <class Policies>
std::unique_ptr<EventDrivenEngine<Slab<>, Policies>> melted_slab(Index n, double density) {
  const Slab<> slab = square_slab_for_density<double>(n, density);
  Random random(2048);
  const Matrix3X<double> r = lattice_placement(slab, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  constexpr bool inelastic = !std::is_same_v<typename Policies::dissipation, GlobalSink> &&
                             !std::is_same_v<typename Policies::forcing, NoForcing>;
  using Engine = EventDrivenEngine<Slab<>, Policies>;
  auto engine = std::make_unique<Engine>(
      typename Engine::Setup{.geometry = slab,
                             .positions = r,
                             .velocities = v,
                             .collision = benchmark_rule<Policies>(),
                             .options = {.tc_duration = inelastic ? 1e-6 : 0.0},
                             .forcing = paper_forcing<typename Policies::forcing>()});
  engine->run_collisions(20 * n);
  return engine;
}

template <class Policies>
void run(benchmark::State& state, Index n, double density) {
  auto engine = melted_slab<Policies>(n, density);
  const EventCounts before = engine->counts();
  const std::int64_t per_iteration = std::max<std::int64_t>(1000, n);
  for (auto _ : state) engine->run_collisions(per_iteration);
  const EventCounts after = engine->counts();
  const double collisions = double(after.collisions - before.collisions);
  state.SetItemsProcessed(after.collisions - before.collisions);
  state.counters["wall_per_collision"] = double(after.wall_collisions - before.wall_collisions) / collisions;
  state.counters["exits_per_collision"] = double(after.cell_crossings - before.cell_crossings) / collisions;
  state.counters["stale_per_collision"] = double(after.stale - before.stale) / collisions;
}

template <class Policies>
void BM_EventDriven_SizeLadder(benchmark::State& state) {
  run<Policies>(state, state.range(0), double(state.range(1)) / 100.0);
}

template <class Policies>
void BM_EventDriven_DensityLadder(benchmark::State& state) {
  run<Policies>(state, 2048, double(state.range(0)) / 100.0);
}

template <class Policies>
void BM_EventDriven_Observer(benchmark::State& state) {
  run<Policies>(state, 2048, 0.75);
}

template <class Policies>
void BM_EventDriven_Forcing(benchmark::State& state) {
  run<Policies>(state, 2048, 0.75);
}

// A 50:50 binary slab (H = 1.75 small diameters) at the packing fraction of the paper's
// ρ = 0.75, η = 0.3927, diameter ratio state.range(0)/100 (100: one size stored per sphere, the
// cost of storage alone): its cost is read as a ratio to Lists at ρ = 0.75. Started by
// compression (init/compressed_placement.hpp) and melted for 20 collisions per sphere.
struct MixedLists : Lists {
  using sizes = MixedSpheres;
};

void BM_EventDriven_Mixture(benchmark::State& state) {
  const Index n = 2048;
  const double ratio = double(state.range(0)) / 100;
  ArrayX<double> d(n);
  for (Index i = 0; i < n; ++i) d[i] = i % 2 == 0 ? 1.0 : ratio;
  const double eta = 0.75 * std::numbers::pi / 6;
  const double height = 1.75;
  const double side = std::sqrt(std::numbers::pi / 6 * d.cube().sum() / (eta * height));
  const Slab<> slab{.lx = side, .ly = side, .height = height, .diameter = ratio};
  Random random(2048);
  const CompressedPlacement start = compressed_placement(slab, d, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  using Engine = EventDrivenEngine<Slab<>, MixedLists>;
  auto engine = std::make_unique<Engine>(Engine::Setup{
      .geometry = slab, .positions = start.positions, .velocities = v, .diameters = d});
  engine->run_collisions(20 * n);
  const std::int64_t before = engine->counts().collisions;
  for (auto _ : state) engine->run_collisions(n);
  state.SetItemsProcessed(engine->counts().collisions - before);
}

}  // namespace

BENCHMARK(BM_EventDriven_Mixture)->Arg(100)->Arg(110)->Arg(140)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Observer, Lists)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Observer, ListsMeasured)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, Lists)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, GlobalKickSink)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, LocalKickSink)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, HotWallSink)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, GlobalKickInelastic)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_Forcing, GlobalKickRough)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_SizeLadder, Cells)
    ->ArgsProduct({benchmark::CreateRange(512, 131072, 4), {60, 75}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_SizeLadder, Lists)
    ->ArgsProduct({benchmark::CreateRange(512, 131072, 4), {60, 75}})
    ->Unit(benchmark::kMillisecond);
// Up to a million spheres, where memory latency decides (docs/performance.md).
BENCHMARK_TEMPLATE(BM_EventDriven_SizeLadder, Lists)
    ->ArgsProduct({{262144, 1048576}, {75}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_DensityLadder, Cells)
    ->DenseRange(30, 85, 5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_EventDriven_DensityLadder, Lists)
    ->DenseRange(30, 85, 5)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

// The soft-sphere engine on the paper's vibrated layer (N = 2000, L = 44σ, H = 1.75σ, 60 Hz,
// Γ = 3, the paper's contacts, dt = t_c/50): whole steps with each optional effect on and off,
// the force loop alone, the neighbour-list rebuilds and the kick-drift integrator, and the same
// scene driven by random pair kicks besides (global and local), and with frictional contacts.
// Items are particle-steps, so the output reads in particle-steps per second. Each scene starts
// from the same state, settled for 0.1 s of the full scene (a lattice melted by the plates).
#include <benchmark/benchmark.h>

#include <cmath>
#include <type_traits>

#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/xy_bins.hpp"

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;
constexpr Index spheres = 2000;

Slab<> paper_slab() {
  return {.lx = 44 * sigma, .ly = 44 * sigma, .height = 1.75 * sigma, .diameter = sigma};
}
VibratedPlates<> paper_plates() { return VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80); }

// The full scene: rough rotating spheres, vibrated plates, gravity, no probe.
struct Paper : SoftSpherePolicies<> {};
// One effect removed, or one probe added. Without spin the shear force still acts (on the
// contact point's velocity from translation alone); without shear nothing can make spheres spin.
struct NoSpin : Paper {
  using store = SoftSphereStore<>;
};
struct NoRotation : Paper {
  using store = SoftSphereStore<>;
  using collision = SmoothSpringDashpot<>;
};
struct NoGravityScene : Paper {
  using body_force = NoGravity;
};
struct WithTotals : Paper {
  using probe = PlateWorkTotals<>;
};
struct WithMap : Paper {
  using probe = PlateWorkMap<>;
};
// Pair kicks on top, at granlayer-soft's default rate (100 pair kicks per second per sphere: 2.8
// per step here) but 1e-9 m/s each: the scene runs as without them (real kicks would heat it,
// and a hotter layer rebuilds its lists more often), so the difference is what drawing and
// giving the kicks costs.
struct GlobalKicks : Paper {
  using forcing = TimedKicks<GlobalKick>;
};
struct LocalKicks : Paper {
  using forcing = TimedKicks<LocalKick>;
};
// Coulomb friction with tangential springs (μ = μ_w = 0.5, k_t = 2/7 Y) in place of the
// paper's viscous shear, beside Paper: what keeping and carrying each contact's history costs.
struct Frictional : Paper {
  using collision = FrictionalSpringDashpot<>;
};

// The settled paper scene, computed once.
const RoughSphereStore<>& settled_state() {
  static const RoughSphereStore<> state = [] {
    Random random(7);
    RoughSphereStore<> store(spheres);
    store.positions() = lattice_placement(paper_slab(), spheres, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    TimeSteppedEngine<Paper> engine({.geometry = paper_slab(),
                                     .particles = store,
                                     .collision = SpringDashpot<>::paper(),
                                     .plates = paper_plates()});
    engine.run_for(0.1);
    return engine.particles();
  }();
  return state;
}

template <class Policies>
auto make_engine(TimeStepOptions<> options = {}) {
  using Store = typename Policies::store;
  using Contact = typename Policies::collision;
  const RoughSphereStore<>& settled = settled_state();
  Store store(spheres);
  store.positions() = settled.positions();
  store.velocities() = settled.velocities();
  if constexpr (Store::template has<field::AngularVelocity>) {
    store.angular_velocities() = settled.angular_velocities();
  }
  Contact contacts{};
  if constexpr (RemembersContacts<Contact>) {
    contacts = Contact::with_friction(SpringDashpot<>::paper(), 0.5, 0.5);
  } else if constexpr (Contact::has_shear) {
    contacts = SpringDashpot<>::paper();
  } else {
    contacts = SmoothSpringDashpot<>::paper();
  }
  typename Policies::probe probe = [] {
    if constexpr (std::is_same_v<typename Policies::probe, PlateWorkMap<>>) {
      return PlateWorkMap<>(XYBins<>(44 * sigma, 44 * sigma, 0.25 * sigma));
    } else {
      return typename Policies::probe{};
    }
  }();
  typename Policies::body_force gravity{};
  typename Policies::forcing forcing = [] {
    if constexpr (std::is_same_v<typename Policies::forcing, NoForcing>) {
      return NoForcing{};
    } else {
      return typename Policies::forcing(TimedKickOptions{.kick = 1e-9, .rate = 100});
    }
  }();
  return TimeSteppedEngine<Policies>({.geometry = paper_slab(),
                                      .particles = store,
                                      .collision = contacts,
                                      .options = options,
                                      .forcing = std::move(forcing),
                                      .plates = paper_plates(),
                                      .body_force = gravity,
                                      .probe = std::move(probe),
                                      .seed = 7});
}

constexpr Index steps_per_iteration = 200;

template <class Policies>
void BM_TimeStepped_Step(benchmark::State& state) {
  auto engine = make_engine<Policies>({.threads = int(state.range(0))});
  for (auto _ : state) engine.run(steps_per_iteration);
  state.SetItemsProcessed(state.iterations() * steps_per_iteration * spheres);
  state.counters["threads"] = double(engine.threads());
  state.counters["list_pairs_per_sphere"] = double(engine.listed_pairs()) / spheres;
}
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, Paper)->Arg(1)->Arg(2)->UseRealTime();

// The same scene with the threads' bands sized by their measured speeds (ThreadShares), and
// the spheres of thread 0's band at the end, as a share of all.
template <class Policies>
void BM_TimeStepped_StepBySpeed(benchmark::State& state) {
  auto engine = make_engine<Policies>(
      {.threads = int(state.range(0)), .thread_shares = ThreadShares::by_speed});
  for (auto _ : state) engine.run(steps_per_iteration);
  state.SetItemsProcessed(state.iterations() * steps_per_iteration * spheres);
  state.counters["threads"] = double(engine.threads());
  state.counters["first_share"] = double(engine.thread_spheres().front()) / spheres;
}
BENCHMARK_TEMPLATE(BM_TimeStepped_StepBySpeed, Paper)->Arg(2)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, NoSpin)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, NoRotation)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, NoGravityScene)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, WithTotals)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, WithMap)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, GlobalKicks)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, LocalKicks)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_TimeStepped_Step, Frictional)->Arg(1)->UseRealTime();

// Skin and near-list margin (in diameters): the neighbour trade-off of docs/performance.md.
void BM_TimeStepped_Skin(benchmark::State& state) {
  const double skin = double(state.range(0)) / 100;
  const double margin = double(state.range(1)) / 100;
  auto engine = make_engine<Paper>({.skin = skin, .near_margin = margin});
  const auto before = engine.list_refreshes();
  const Index steps_before = engine.steps();
  for (auto _ : state) engine.run(steps_per_iteration);
  state.SetItemsProcessed(state.iterations() * steps_per_iteration * spheres);
  const double thousands = double(engine.steps() - steps_before) / 1000;
  state.counters["rebuilds_per_1000_steps"] =
      double(engine.list_refreshes().rebuilds - before.rebuilds) / thousands;
  state.counters["near_refreshes_per_1000_steps"] =
      double(engine.list_refreshes().near_refreshes - before.near_refreshes) / thousands;
}
BENCHMARK(BM_TimeStepped_Skin)
    ->ArgsProduct({{10, 20, 30, 50, 80}, {0}})
    ->ArgsProduct({{30, 50, 80}, {5, 10, 20}})
    ->UseRealTime();

// The force loop alone: the forces of one state, recomputed (pairs, plates, spins).
void BM_TimeStepped_Forces(benchmark::State& state) {
  auto engine = make_engine<Paper>();
  for (auto _ : state) engine.refresh_forces();
  state.SetItemsProcessed(state.iterations() * spheres);
}
BENCHMARK(BM_TimeStepped_Forces);

// Rebuilding the Verlet list from cells, and the near list from it.
void BM_VerletList_Rebuild(benchmark::State& state) {
  const double skin = double(state.range(0)) / 100;
  VerletList<> list(paper_slab(), sigma, skin * sigma);
  const Matrix3X<double>& r = settled_state().positions();
  for (auto _ : state) list.rebuild(r);
  state.SetItemsProcessed(state.iterations() * spheres);
  state.counters["pairs_per_sphere"] = double(list.pair_count()) / spheres;
}
BENCHMARK(BM_VerletList_Rebuild)->Arg(30)->Arg(50);

void BM_VerletList_RebuildFrom(benchmark::State& state) {
  VerletList<> outer(paper_slab(), sigma, 0.5 * sigma);
  VerletList<> near(paper_slab(), sigma, 0.1 * sigma);
  const Matrix3X<double>& r = settled_state().positions();
  outer.rebuild(r);
  for (auto _ : state) near.rebuild_from(outer, r);
  state.SetItemsProcessed(state.iterations() * spheres);
  state.counters["pairs_per_sphere"] = double(near.pair_count()) / spheres;
}
BENCHMARK(BM_VerletList_RebuildFrom);

// The integrator's whole-array passes as the engine runs them: v += a dt, ω += α dt, r += v dt
// and the accumulators cleared; the baseline a plain loop over the same arrays.
void BM_Integrator_KickDrift(benchmark::State& state) {
  RoughSphereStore<> store = settled_state();
  const double dt = 1.4e-5;
  for (auto _ : state) {
    store.velocities().noalias() += dt * store.forces();
    store.velocities().row(2).array() -= dt * 9.80;
    store.angular_velocities().noalias() += dt * store.torques();
    store.positions().noalias() += dt * store.velocities();
    store.forces().setZero();
    store.torques().setZero();
    benchmark::DoNotOptimize(store.positions().data());
  }
  state.SetItemsProcessed(state.iterations() * spheres);
}
BENCHMARK(BM_Integrator_KickDrift);

}  // namespace

BENCHMARK_MAIN();

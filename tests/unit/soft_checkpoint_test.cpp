// Checkpoint and restart of the soft-sphere engine: a run of 2K steps and a run of K,
// checkpoint, restart and K end in the same state bit for bit, with the plates vibrating (the
// restart lands mid-period), spin, gravity and the energy map's sums, and with pair kicks
// (their credit, count and random generator).
#include <catch2/catch.hpp>

#include <string>

#include "granlayer/checkpoint/checkpoint.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "support/engine_state.hpp"
#include "support/scratch_files.hpp"
#include "support/soft_scenes.hpp"

using namespace granlayer;
using granlayer::testing::file_bytes;
using granlayer::testing::same_state;
using granlayer::testing::scratch_file;

namespace {

struct Mapped : SoftSpherePolicies<> {
  using probe = PlateWorkMap<>;
};
struct SmoothTotals : granlayer::testing::SmoothFree {
  using probe = PlateWorkTotals<>;
};
template <class Rule>
struct KickedTotals : SmoothTotals {
  using forcing = TimedKicks<Rule>;
};
// Rough spheres, vibrated plates and gravity kicked too, without a probe.
struct KickedPaper : SoftSpherePolicies<> {
  using forcing = TimedKicks<LocalKick>;
};

constexpr double sigma = 1.19063e-3;  // m, the paper's spheres
const Slab<> slab{.lx = 12 * sigma, .ly = 12 * sigma, .height = 1.75 * sigma, .diameter = sigma};

template <class Engine>
void check_restart_is_exact(Engine straight, const std::string& name) {
  // 1234 steps of dt = t_c/50 ≈ 5.3e-6 s: 6.5 ms, a restart at 0.4 of a 60 Hz period.
  constexpr Index half = 1234;
  Engine interrupted = straight;
  // The straight run stops at the same step too: within one run() the second half kick of a
  // step and the first of the next are fused into one, so run(2K) and run(K) + run(K) differ
  // by rounding even without a checkpoint (the runners stop at every sample anyway).
  straight.run(half);
  straight.run(half);
  interrupted.run(half);
  Index kicks_at_save = 0;
  if constexpr (Engine::driven) kicks_at_save = interrupted.forcing().kicks();
  const auto file = scratch_file("soft_" + name);
  save_checkpoint(file, interrupted);
  Engine resumed = load_checkpoint<Engine>(file);
  REQUIRE(same_state(resumed, interrupted));
  resumed.run(half);
  interrupted.run(half);
  CHECK(resumed.time() == straight.time());
  CHECK((resumed.particles().positions() == straight.particles().positions()));
  CHECK((resumed.particles().velocities() == straight.particles().velocities()));
  CHECK(same_state(resumed, straight));
  CHECK(same_state(interrupted, straight));
  CHECK(same_state(resumed, interrupted));
  if constexpr (Engine::probing) {
    CHECK(resumed.energy_accounts().plate_work[0] == straight.energy_accounts().plate_work[0]);
  }
  if constexpr (Engine::driven) {
    // Kicks came on both sides of the restart, drawn from the restored generator.
    CHECK(kicks_at_save > 0);
    CHECK(resumed.forcing().kicks() > kicks_at_save);
    CHECK(resumed.forcing().kicks() == straight.forcing().kicks());
    CHECK(resumed.forcing().credit() == straight.forcing().credit());
    if constexpr (Engine::probing) {
      CHECK(resumed.energy_accounts().injected_by_kicks ==
            straight.energy_accounts().injected_by_kicks);
    }
  }
  std::filesystem::remove(file);
  (void)kicks_at_save;
}

}  // namespace

TEST_CASE("a restarted soft-sphere run continues bit for bit", "[checkpoint]") {
  Random random(5);
  SECTION("vibrated rough spheres with gravity and an energy map") {
    RoughSphereStore<> store(100);
    store.positions() = lattice_placement(slab, 100, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    TimeSteppedEngine<Mapped> engine(
        {.geometry = slab,
         .particles = store,
         .collision = SpringDashpot<>::paper(),
         .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
         .probe = PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma))});
    check_restart_is_exact(engine, "vibrated");
  }
  SECTION("smooth spheres, still plates, no gravity, plate work totals") {
    SoftSphereStore<> store(100);
    store.positions() = lattice_placement(slab, 100, random);
    thermal_velocities(store.velocities(), 1e-2, random);
    TimeSteppedEngine<SmoothTotals> engine(
        {.geometry = slab, .particles = store, .collision = SmoothSpringDashpot<>::paper()});
    check_restart_is_exact(engine, "smooth");
  }
  SECTION("vibrated rough spheres with an energy map, on two threads") {
    // The spheres are renumbered at every list rebuild (1234 steps hold several): the order,
    // the threads' shares and their lists are state too.
    RoughSphereStore<> store(100);
    store.positions() = lattice_placement(slab, 100, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    TimeSteppedEngine<Mapped> engine(
        {.geometry = slab,
         .particles = store,
         .collision = SpringDashpot<>::paper(),
         .options = {.threads = 2},
         .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
         .probe = PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma))});
    check_restart_is_exact(engine, "vibrated_two_threads");
  }
  // 200 spheres (ρ = 0.79): the lattice start lists neighbours for the local kicks.
  const auto kicked_store = [&](auto store) {
    store.positions() = lattice_placement(slab, 200, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    return store;
  };
  // About 0.6 pair kicks per step.
  const TimedKickOptions kicks{.kick = 0.01, .rate = 600};
  SECTION("smooth spheres with global kicks and plate work totals") {
    TimeSteppedEngine<KickedTotals<GlobalKick>> engine(
        {.geometry = slab,
         .particles = kicked_store(SoftSphereStore<>(200)),
         .collision = SmoothSpringDashpot<>::paper(),
         .forcing = TimedKicks<GlobalKick>(kicks),
         .seed = 9});
    check_restart_is_exact(engine, "global_kicks");
  }
  SECTION("smooth spheres with local kicks and plate work totals") {
    TimeSteppedEngine<KickedTotals<LocalKick>> engine(
        {.geometry = slab,
         .particles = kicked_store(SoftSphereStore<>(200)),
         .collision = SmoothSpringDashpot<>::paper(),
         .forcing = TimedKicks<LocalKick>(kicks),
         .seed = 9});
    check_restart_is_exact(engine, "local_kicks");
  }
  SECTION("vibrated rough spheres with gravity and local kicks") {
    TimeSteppedEngine<KickedPaper> engine(
        {.geometry = slab,
         .particles = kicked_store(RoughSphereStore<>(200)),
         .collision = SpringDashpot<>::paper(),
         .forcing = TimedKicks<LocalKick>(kicks),
         .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
         .seed = 9});
    check_restart_is_exact(engine, "vibrated_kicks");
  }
}

TEST_CASE("a restarted run with shares by speed agrees with the straight one to rounding",
          "[checkpoint]") {
  // The bands follow the timing, so no two runs sum the forces at the same edges: the restart
  // is held to the thread-count test's bound, not bit for bit (physics/soft_sphere_test.cpp).
  Random random(3);
  RoughSphereStore<> store(100);
  store.positions() = lattice_placement(slab, 100, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  using Engine = TimeSteppedEngine<Mapped>;
  Engine straight({.geometry = slab,
                   .particles = store,
                   .collision = SpringDashpot<>::paper(),
                   .options = {.threads = 2, .thread_shares = ThreadShares::by_speed},
                   .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
                   .probe = PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma))});
  constexpr Index half = 1234;
  Engine interrupted = straight;
  straight.run(half);
  straight.run(half);
  interrupted.run(half);
  const auto file = scratch_file("soft_by_speed");
  save_checkpoint(file, interrupted);
  Engine resumed = load_checkpoint<Engine>(file);
  std::filesystem::remove(file);
  resumed.run(half);
  CHECK(resumed.time() == straight.time());
#if defined(_OPENMP)
  CHECK(resumed.thread_spheres().size() == 2);
#endif
  const double difference =
      (resumed.particles().positions() - straight.particles().positions()).cwiseAbs().maxCoeff();
  CAPTURE(difference / sigma);
  CHECK(difference < 1e-9 * sigma);
  CHECK_THAT(resumed.energy_accounts().plate_work[0],
             Catch::Matchers::WithinRel(straight.energy_accounts().plate_work[0], 1e-9));
}

TEST_CASE("the same seed gives the same kicks, another seed others", "[checkpoint]") {
  Random random(5);
  SoftSphereStore<> store(200);
  store.positions() = lattice_placement(slab, 200, random);
  const auto run = [&](std::uint64_t seed) {
    TimeSteppedEngine<KickedTotals<GlobalKick>> engine(
        {.geometry = slab,
         .particles = store,
         .collision = SmoothSpringDashpot<>::paper(),
         .forcing = TimedKicks<GlobalKick>(TimedKickOptions{.kick = 0.01, .rate = 600}),
         .seed = seed});
    engine.run(200);
    return engine;
  };
  CHECK(same_state(run(4), run(4)));
  CHECK_FALSE(same_state(run(4), run(5)));
}

TEST_CASE("a soft-sphere checkpoint is not read as another composition", "[checkpoint]") {
  Random random(5);
  RoughSphereStore<> store(50);
  store.positions() = lattice_placement(slab, 50, random);
  TimeSteppedEngine<Mapped> engine(
      {.geometry = slab,
       .particles = store,
       .collision = SpringDashpot<>::paper(),
       .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
       .probe = PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma))});
  const auto file = scratch_file("soft_kind");
  save_checkpoint(file, engine);
  CHECK_THROWS_WITH(load_checkpoint<TimeSteppedEngine<SoftSpherePolicies<>>>(file),
                    Catch::Contains("holds a state of"));
  // Nor a kicked scene as the same scene without kicks.
  CHECK_THROWS_WITH(load_checkpoint<TimeSteppedEngine<KickedPaper>>(file),
                    Catch::Contains("holds a state of"));
  std::filesystem::remove(file);
}

// Checkpoint and restart of the soft-sphere engine: a run of 2K steps and a run of K,
// checkpoint, restart and K end in the same state bit for bit, with the plates vibrating (the
// restart lands mid-period), spin, gravity and the energy map's sums.
#include <catch2/catch.hpp>

#include <string>

#include "granlayer/checkpoint/checkpoint.hpp"
#include "granlayer/engine/time_stepped.hpp"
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
  std::filesystem::remove(file);
}

}  // namespace

TEST_CASE("a restarted soft-sphere run continues bit for bit", "[checkpoint]") {
  Random random(5);
  SECTION("vibrated rough spheres with gravity and an energy map") {
    RoughSphereStore<> store(100);
    store.positions() = lattice_placement(slab, 100, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    TimeSteppedEngine<Mapped> engine(store, slab, SpringDashpot<>::paper(), {},
                                     VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80), {},
                                     PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma)));
    check_restart_is_exact(engine, "vibrated");
  }
  SECTION("smooth spheres, still plates, no gravity, plate work totals") {
    SoftSphereStore<> store(100);
    store.positions() = lattice_placement(slab, 100, random);
    thermal_velocities(store.velocities(), 1e-2, random);
    const SpringDashpot<> paper = SpringDashpot<>::paper();
    TimeSteppedEngine<SmoothTotals> engine(store, slab, {.sphere = paper.sphere, .plate = paper.plate});
    check_restart_is_exact(engine, "smooth");
  }
}

TEST_CASE("a soft-sphere checkpoint is not read as another composition", "[checkpoint]") {
  Random random(5);
  RoughSphereStore<> store(50);
  store.positions() = lattice_placement(slab, 50, random);
  TimeSteppedEngine<Mapped> engine(store, slab, SpringDashpot<>::paper(), {},
                                   VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80), {},
                                   PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma)));
  const auto file = scratch_file("soft_kind");
  save_checkpoint(file, engine);
  CHECK_THROWS_WITH(load_checkpoint<TimeSteppedEngine<SoftSpherePolicies<>>>(file),
                    Catch::Contains("holds a state of"));
  std::filesystem::remove(file);
}

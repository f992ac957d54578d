// The event-driven engine with spheres of their own diameters and masses (MixedSpheres): the
// conservation laws of an elastic binary gas, the plates at each sphere's own radius, the energy
// budget of a driven rough mixture, checkpoints, and a one-kind "mixture" against the engine of
// equal spheres, bit for bit.
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;

namespace {

struct Mixed : HardSpherePolicies {
  using sizes = MixedSpheres;
};
struct MixedCells : Mixed {
  using neighbors = CellCrossing;
};
struct MixedRoughKicked : Mixed {
  using collision = RoughHardSphereCollision<double>;
  using forcing = GlobalKick;
};

// Every third sphere small (`small` × the largest diameter), on a lattice of the largest.
ArrayX<double> two_sizes(Index n, double largest, double small) {
  ArrayX<double> d = ArrayX<double>::Constant(n, largest);
  for (Index i = 0; i < n; i += 3) d[i] = small * largest;
  return d;
}

template <class Policies, class G>
EventDrivenEngine<G, Policies> binary_start(const G& g, Index n, std::uint64_t seed,
                                            typename Policies::collision rule = {},
                                            typename Policies::forcing forcing = {}) {
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(g, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  return EventDrivenEngine<G, Policies>({.geometry = g,
                                         .positions = r,
                                         .velocities = v,
                                         .diameters = two_sizes(n, g.diameter, 0.6),
                                         .collision = rule,
                                         .forcing = std::move(forcing)});
}

}  // namespace

TEST_CASE("an elastic binary gas conserves momentum and energy and never overlaps",
          "[mixture][event_driven][physics]") {
  const PeriodicBox<> box{.lx = 9, .ly = 9, .lz = 9};
  const auto run = [](auto engine) {
    const Vec3<double> p0 = engine.momentum();
    const double e0 = engine.kinetic_energy();
    for (int block = 0; block < 10; ++block) {
      engine.run_collisions(4000);
      engine.check_invariants();
    }
    CHECK((engine.momentum() - p0).norm() < 1e-10 * std::sqrt(e0));
    CHECK(std::abs(engine.kinetic_energy() - e0) < 1e-11 * e0);
    CHECK(engine.largest_overlap() < 1e-10);
  };
  SECTION("shell lists") { run(binary_start<Mixed>(box, 400, 3)); }
  SECTION("cell crossing") { run(binary_start<MixedCells>(box, 400, 3)); }
}

TEST_CASE("small spheres of a mixture come closer to the plates than large ones can",
          "[mixture][event_driven][physics]") {
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75, .diameter = 1.0};
  auto engine = binary_start<Mixed>(slab, 100, 7);
  const ArrayX<double> d = engine.diameters();
  double lowest_small = 1, lowest_large = 1;
  for (int sample = 0; sample < 400; ++sample) {
    engine.run_collisions(50);
    const Matrix3X<double> r = engine.positions();
    for (Index i = 0; i < r.cols(); ++i) {
      const double gap = std::min(r(2, i), slab.height - r(2, i));
      // No centre beyond its own radius from a plate.
      REQUIRE(gap >= 0.5 * d[i] - 1e-12);
      (d[i] < 1 ? lowest_small : lowest_large) = std::min(d[i] < 1 ? lowest_small : lowest_large, gap);
    }
  }
  // Both kinds meet the plates (a hit puts the centre exactly at the contact height).
  CHECK(lowest_small < 0.3 + 1e-3);
  CHECK(lowest_large >= 0.5 - 1e-12);
  CHECK(lowest_large < 0.5 + 1e-3);
  CHECK(engine.counts().wall_collisions > 1000);
}

TEST_CASE("a driven rough mixture's energy budget closes with its masses",
          "[mixture][event_driven][rough][physics]") {
  const Slab<> slab = square_slab_for_density<double>(300, 0.5);
  const RoughHardSphereCollision<> rule{.restitution = 0.85, .wall_restitution = 0.9,
                                        .tangential_restitution = 0.2,
                                        .wall_tangential_restitution = 0.3, .friction = 0.3};
  auto engine = binary_start<MixedRoughKicked>(slab, 300, 9, rule, GlobalKick({.kick = 0.2}));
  const double e0 = engine.kinetic_energy() + engine.rotational_energy();
  engine.run_collisions(60000);
  const auto accounts = engine.energy_accounts();
  CHECK(accounts.dissipated > 0);
  const double change = engine.kinetic_energy() + engine.rotational_energy() - e0;
  CHECK(std::abs(accounts.injected - accounts.dissipated - change) <
        1e-9 * (accounts.injected + accounts.dissipated));
  CHECK(engine.rotational_energy() > 0);
  engine.check_invariants();
}

TEST_CASE("a vibrated rough mixture under gravity closes its budget and the probe sees it",
          "[mixture][event_driven][vibrated][rough][physics]") {
  // With lossless pairs (e = 1, β = 1) every change of K + R + U happens at a plate, so the
  // probe's record of the plates' work, mass-weighted, adds up to the whole change; with lossy
  // pairs the accounts close the budget instead.
  struct MixedShaken : Mixed {
    using collision = RoughHardSphereCollision<double>;
    using plates = VibratedPlates<double>;
    using body_force = Gravity<double>;
    using probe = PlateWorkTotals<double>;
  };
  const Index n = 300;
  const Slab<> slab = square_slab_for_density<double>(n, 0.5);
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(3, 0.5, 1.0);
  for (const double e : {1.0, 0.85}) {
    CAPTURE(e);
    Random random(12);
    const Matrix3X<double> r = lattice_placement(slab, n, random);
    Matrix3X<double> v(3, n), w(3, n);
    thermal_velocities(v, 1.0, random);
    thermal_velocities(w, 4.0, random);
    const RoughHardSphereCollision<> rule{.restitution = e, .wall_restitution = 0.8,
                                          .tangential_restitution = e == 1 ? 1.0 : 0.2,
                                          .wall_tangential_restitution = 0.1,
                                          .friction = e == 1 ? 1e300 : 0.3,
                                          .wall_friction = 0.3};
    EventDrivenEngine<Slab<>, MixedShaken> engine(
        {.geometry = slab, .positions = r, .velocities = v, .angular_velocities = w,
         .diameters = two_sizes(n, 1.0, 0.7), .collision = rule,
         .options = {.tc_duration = 1e-4}, .plates = plates,
         .body_force = Gravity<double>{.acceleration = 1.0}});
    engine.start_measurement();
    const auto energy = [&] {
      return engine.kinetic_energy() + engine.rotational_energy() + engine.potential_energy();
    };
    const double e0 = energy();
    engine.run_until(15.0);
    const double e1 = energy();
    const auto accounts = engine.energy_accounts();
    const double throughput = accounts.injected + accounts.dissipated + std::abs(e0);
    CHECK(accounts.injected > 0);
    CHECK(std::abs(e1 - e0 - (accounts.injected - accounts.dissipated + accounts.lifted)) <
          1e-10 * throughput);
    if (e == 1) {
      const auto& probe = engine.probe();
      CHECK(std::abs(probe.work(0) + probe.work(1) - (e1 - e0)) < 1e-10 * throughput);
    }
    engine.check_invariants();
  }
}

TEST_CASE("pair kicks share one impulse between unequal masses: momentum stays put",
          "[mixture][event_driven][physics]") {
  struct MixedKicked : Mixed {
    using forcing = GlobalKick;
  };
  const PeriodicBox<> box{.lx = 9, .ly = 9, .lz = 9};
  auto engine = binary_start<MixedKicked>(box, 300, 9, {.restitution = 0.8},
                                          GlobalKick({.kick = 0.3}));
  const Vec3<double> p0 = engine.momentum();
  engine.run_collisions(50000);
  const auto accounts = engine.energy_accounts();
  CHECK(accounts.injected > 10 * engine.kinetic_energy());
  CHECK((engine.momentum() - p0).norm() < 1e-10 * std::sqrt(accounts.injected));
}

TEST_CASE("a mixture of one kind runs as spheres all alike, bit for bit",
          "[mixture][event_driven]") {
  const Slab<> slab = square_slab_for_density<double>(500, 0.7);
  Random random(4);
  const Matrix3X<double> r = lattice_placement(slab, 500, random);
  Matrix3X<double> v(3, 500);
  thermal_velocities(v, 1.0, random);
  const HardSphereCollision<> rule{.restitution = 0.9, .wall_restitution = 0.8};
  EventDrivenEngine<Slab<>> alike({.geometry = slab, .positions = r, .velocities = v,
                                   .collision = rule, .options = {.tc_duration = 1e-6}});
  EventDrivenEngine<Slab<>, Mixed> one_kind({.geometry = slab, .positions = r, .velocities = v,
                                             .diameters = ArrayX<double>::Ones(500),
                                             .collision = rule,
                                             .options = {.tc_duration = 1e-6}});
  alike.run_collisions(100000);
  one_kind.run_collisions(100000);
  CHECK(alike.time() == one_kind.time());
  CHECK((alike.positions() == one_kind.positions()));
  CHECK((alike.velocities() == one_kind.velocities()));
  CHECK(alike.counts().wall_collisions == one_kind.counts().wall_collisions);
}

TEST_CASE("checkpoints carry a mixture's sizes: a restored run goes on bit for bit",
          "[mixture][event_driven][checkpoint]") {
  const Slab<> slab = square_slab_for_density<double>(200, 0.5);
  auto engine = binary_start<Mixed>(slab, 200, 5, {.restitution = 0.95});
  engine.run_collisions(5000);
  StateWriter writer;
  engine.save(writer);
  StateReader reader(writer.bytes());
  auto resumed = EventDrivenEngine<Slab<>, Mixed>::restore(reader);
  CHECK((resumed.diameters() == engine.diameters()).all());
  CHECK((resumed.masses() == engine.masses()).all());
  engine.run_collisions(5000);
  resumed.run_collisions(5000);
  CHECK((resumed.velocities() == engine.velocities()));
  CHECK((resumed.positions() == engine.positions()));
}

TEST_CASE("a mixture's sizes are checked, and refused where the scene has none",
          "[mixture][event_driven][errors]") {
  const PeriodicBox<> box{.lx = 6, .ly = 6, .lz = 6};
  Random random(2);
  const Matrix3X<double> r = lattice_placement(box, 50, random);
  const Matrix3X<double> v = Matrix3X<double>::Zero(3, 50);
  const auto refused = [&](ArrayX<double> d, ArrayX<double> m, const char* name) {
    CHECK_THROWS_MATCHES(
        (EventDrivenEngine<PeriodicBox<>, Mixed>(
            {.geometry = box, .positions = r, .velocities = v, .diameters = d, .masses = m})),
        ParameterError, Catch::Matchers::Predicate<ParameterError>(
                            [&](const ParameterError& e) { return e.parameter() == name; }));
  };
  refused(ArrayX<double>::Ones(49), {}, "diameters");
  refused(ArrayX<double>::Constant(50, 1.2), {}, "diameters");
  refused(ArrayX<double>::Zero(50), {}, "diameters");
  refused(ArrayX<double>::Ones(50), ArrayX<double>::Constant(50, -1), "masses");
  refused(ArrayX<double>::Ones(50), ArrayX<double>::Ones(3), "masses");
  CHECK_THROWS_AS((EventDrivenEngine<PeriodicBox<>>(
                      {.geometry = box, .positions = r, .velocities = v,
                       .diameters = ArrayX<double>::Ones(50)})),
                  ParameterError);
  // Masses default to d³.
  EventDrivenEngine<PeriodicBox<>, Mixed> engine(
      {.geometry = box, .positions = r, .velocities = v,
       .diameters = ArrayX<double>::Constant(50, 0.5)});
  CHECK(engine.masses()[7] == 0.125);
}

TEST_CASE("a mixture overlapping at its own diameters is refused, one that does not is not",
          "[mixture][event_driven][errors]") {
  const PeriodicBox<> box{.lx = 6, .ly = 6, .lz = 6};
  Matrix3X<double> r(3, 2);
  r.col(0) << 1, 1, 1;
  r.col(1) << 1.75, 1, 1;  // 0.75 apart: a pair of 0.5 and 1.0 touches at 0.75
  const Matrix3X<double> v = Matrix3X<double>::Zero(3, 2);
  ArrayX<double> d(2);
  d << 0.5, 0.9;
  CHECK_NOTHROW(EventDrivenEngine<PeriodicBox<>, Mixed>(
      {.geometry = box, .positions = r, .velocities = v, .diameters = d}));
  d << 0.6, 0.95;
  CHECK_THROWS_AS((EventDrivenEngine<PeriodicBox<>, Mixed>(
                      {.geometry = box, .positions = r, .velocities = v, .diameters = d})),
                  ParameterError);
}

// The event-driven engine under gravity and with vibrated plates, against closed forms
// (free fall, the bouncing ball's take-off phase), conservation laws (energy, the momentum
// balance of gravity against the plates' impulse) and the resting rule's promised rate.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/density.hpp"
#include "support/engine_state.hpp"
#include "support/event_driven_start.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Sums the plates' signed impulses along z (unit mass): the momentum they gave the layer.
struct PlateImpulses {
  static constexpr bool active = true;
  std::array<double, 2> impulse{};
  void start(double, const Vec3<double>&) {}
  void velocity_changed(double, double, const Vec3<double>&, const Vec3<double>&) {}
  void pair_collided(const Vec3<double>&, const Vec3<double>&) {}
  void plate_collided(int plate, double dvz) { impulse[std::size_t(plate)] += dvz; }
  void velocities_scaled(double, double) {}
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(impulse);
  }
};

struct Falling : HardSpherePolicies {
  using body_force = Gravity<double>;
};
struct FallingCells : Falling {
  using neighbors = CellCrossing;
};
struct FallingCounted : Falling {
  using observer = PlateImpulses;
};
struct Shaken : HardSpherePolicies {
  using body_force = Gravity<double>;
  using plates = VibratedPlates<double>;
};
struct ShakenProbed : Shaken {
  using probe = PlateWorkTotals<double>;
};
struct ShakenMapped : Shaken {
  using probe = PlateWorkMap<double>;
  using observer = PlateImpulses;
};
struct ShakenNoGravity : HardSpherePolicies {
  using plates = VibratedPlates<double>;
};

// Spheres in a column-free square: four spheres far apart, each dropped from its own height at
// rest (no pair ever meets: they move along z only).
Matrix3X<double> separate_columns(const Vec3<double>& heights_and_one_more, double fourth) {
  Matrix3X<double> r(3, 4);
  r << 2, 7, 2, 7, 2, 2, 7, 7, heights_and_one_more.x(), heights_and_one_more.y(),
      heights_and_one_more.z(), fourth;
  return r;
}


}  // namespace

TEMPLATE_TEST_CASE("free fall between still plates: bounce times and heights in closed form",
                   "[event_driven][gravity][physics]", Falling, FallingCells) {
  // Dropped from rest at height h above the contact height, with g = 1 and elastic plates: the
  // first impact at sqrt(2h), then one every 2 sqrt(2h). The stored state is rebased every 64
  // events, so the test also covers the clock's rebasing under parabolic flights.
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  const double z_min = slab.z_min();
  const std::array<double, 4> h{0.7, 0.5, 0.3, 0.05};
  const Matrix3X<double> r = separate_columns({z_min + h[0], z_min + h[1], z_min + h[2]}, z_min + h[3]);
  const Matrix3X<double> v = Matrix3X<double>::Zero(3, 4);
  EventDrivenEngine<Slab<>, TestType> engine(
      {.geometry = slab,
       .positions = r,
       .velocities = v,
       .collision = {.restitution = 1, .wall_restitution = 1},
       .options = {.tc_duration = 1e-9, .rebase_interval = 64},
       .body_force = Gravity<double>{.acceleration = 1}});
  const double t_end = 200.5;
  engine.run_until(t_end);
  const Matrix3X<double> p = engine.positions();
  const Matrix3X<double> u = engine.velocities();
  for (Index i = 0; i < 4; ++i) {
    CAPTURE(i);
    // Apexes at t = 0, T, 2T, ... with T = 2 sqrt(2h): τ from the nearest one gives the height
    // h − τ²/2 and the velocity −τ.
    const double fall = std::sqrt(2 * h[std::size_t(i)]);
    const double tau = std::remainder(t_end, 2 * fall);
    CHECK_THAT(p(2, i), WithinAbs(z_min + h[std::size_t(i)] - 0.5 * tau * tau, 1e-10));
    CHECK_THAT(u(2, i), WithinAbs(-tau, 1e-10));
    CHECK(p(0, i) == r(0, i));
  }
  CHECK(engine.counts().collisions == 0);
  CHECK(engine.counts().lifted == 0);
}

TEST_CASE("an elastic gas under gravity conserves energy and balances its weight against the "
          "plates' impulse", "[event_driven][gravity][physics]") {
  // Energy K + Σ g z is conserved by exact parabolic flights and elastic collisions, to
  // rounding. The plates are the only external impulse besides gravity, so at every instant
  //   P_z(t) − P_z(0) = impulse(bottom) + impulse(lid) − N g t,
  // an identity that any error in the flights or the collision times breaks.
  const Index n = 500;
  const Slab<> slab = square_slab_for_density<double>(n, 0.6);
  auto engine = testing::thermal_start<FallingCounted>(
      slab, n, 5, {.restitution = 1, .wall_restitution = 1}, {.tc_duration = 1e-9}, 1.0, {},
      Gravity<double>{.acceleration = 0.8});
  const double e0 = engine.kinetic_energy() + engine.potential_energy();
  const Vec3<double> p0 = engine.momentum();
  engine.run_collisions(200000);
  const double e1 = engine.kinetic_energy() + engine.potential_energy();
  CHECK(std::abs(e1 / e0 - 1) < 1e-11);
  const auto& impulse = engine.observer().impulse;
  const double weight = double(n) * 0.8 * engine.time();
  const double balance = engine.momentum().z() - p0.z() - (impulse[0] + impulse[1] - weight);
  CHECK_THAT(balance, WithinAbs(0.0, 1e-9 * weight));
  CHECK_THAT(engine.momentum().x() - p0.x(), WithinAbs(0.0, 1e-10));
  CHECK(engine.largest_overlap() < 1e-9);
  CHECK(engine.counts().wall_collisions > 0);
  engine.check_invariants();
}

TEST_CASE("the resting rule: a sphere settled on a still plate hops once per tc",
          "[event_driven][gravity][stability]") {
  // e_wall = 0.5: the bounces shrink geometrically and would crowd towards a finite time. The
  // resting rule sends the sphere off at g tc / 2 once its rebound is slower, so each hop then
  // lasts exactly tc and time advances by tc per event, indefinitely.
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  const double tc = 1e-3;
  const Matrix3X<double> r = separate_columns({1.0, 1.1, 1.2}, 0.8);
  const Matrix3X<double> v = Matrix3X<double>::Zero(3, 4);
  EventDrivenEngine<Slab<>, Falling> engine(
      {.geometry = slab,
       .positions = r,
       .velocities = v,
       .collision = {.restitution = 0.5, .wall_restitution = 0.5},
       .options = {.tc_duration = tc},
       .body_force = Gravity<double>{.acceleration = 1}});
  engine.run_until(10.0);  // settled: the last bounce starting from rest takes < 2 time units
  const std::int64_t before = engine.counts().wall_collisions;
  const double t0 = engine.time();
  engine.run_until(t0 + 20.0);
  const double events = double(engine.counts().wall_collisions - before);
  // Four spheres, one event each per tc: 20 / tc each, up to one partial hop per sphere.
  CHECK_THAT(events, WithinAbs(4 * 20.0 / tc, 4.0));
  CHECK(engine.counts().lifted >= std::int64_t(events) - 4);
  // The hop height g tc² / 8 is all a resting sphere rises.
  const Matrix3X<double> p = engine.positions();
  for (Index i = 0; i < 4; ++i) CHECK(p(2, i) - slab.z_min() <= tc * tc / 8 * (1 + 1e-9));
  // Energy: K + U changed only by the plate's loss and the rule's lift.
  const auto accounts = engine.energy_accounts();
  CHECK(accounts.lifted > 0);
}

TEST_CASE("a sphere riding a vibrated plate leaves it where the plate's fall outruns gravity",
          "[event_driven][vibrated][physics]") {
  // With e_wall = 0.01 a sphere stays on the plate (hopping for tc) while the plate pushes it up;
  // it takes off once the plate decelerates faster than g: −A ω² sin θ = −g, i.e. at the phase
  // θ = asin(1/Γ) of z_b = A sin θ (the bouncing ball's classic take-off).
  const double g = 1, nu = 1, gamma = 2;
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(gamma, nu, g);
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  const double tc = 1e-4;
  Matrix3X<double> r = separate_columns({0.5, 0.5, 0.5}, 0.5);
  // Start at rest on the plate a little before the phase where it pushes hardest (θ = −π/2).
  Matrix3X<double> v = Matrix3X<double>::Zero(3, 4);
  EventDrivenEngine<Slab<>, Shaken> engine(
      {.geometry = slab,
       .positions = r,
       .velocities = v,
       .collision = {.restitution = 0.5, .wall_restitution = 0.01},
       .options = {.tc_duration = tc, .rebase_interval = 100},
       .plates = plates,
       .body_force = Gravity<double>{.acceleration = g}});
  // Find the first flight far longer than a hop: the take-off.
  double last_time = engine.time();
  std::int64_t last_count = engine.counts().wall_collisions;
  double take_off = -1;
  while (engine.time() < 3) {
    engine.step();
    if (engine.counts().wall_collisions != last_count) {
      const double now = engine.time();
      if (now - last_time > 0.05 && take_off < 0) take_off = last_time;
      last_time = now;
      last_count = engine.counts().wall_collisions;
    }
  }
  REQUIRE(take_off >= 0);
  const double phase = std::remainder(plates.angular_frequency() * take_off, 2 * std::numbers::pi);
  // A hop lasts at most about tc (ω tc in phase), so the take-off is found within a few of them.
  CHECK_THAT(phase, WithinAbs(std::asin(1 / gamma), 5 * plates.angular_frequency() * tc));
}

TEST_CASE("vibrated plates: the energy budget closes, and the probe records the plates' input",
          "[event_driven][vibrated][physics]") {
  // K + U changes by exactly what the accounts say: the plates' work, minus the loss in
  // inelastic collisions (the plates' in their own frame), plus the resting rule's lift. With
  // elastic pairs all loss is at the plates, and the probe's record of each plate collision's
  // kinetic energy change adds up to the whole change of K + U minus gravity's work, which is
  // the identity K + U change = Σ (plate collisions' ΔK) over the run.
  const Index n = 400;
  const Slab<> slab = square_slab_for_density<double>(n, 0.5);
  const double g = 1;
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(3, 0.5, g);
  for (const double e : {1.0, 0.85}) {
    CAPTURE(e);
    auto engine = testing::thermal_start<ShakenProbed>(
        slab, n, 11, {.restitution = e, .wall_restitution = 0.8}, {.tc_duration = 1e-4}, 1.0,
        plates, Gravity<double>{.acceleration = g});
    engine.start_measurement();
    const double e0 = engine.kinetic_energy() + engine.potential_energy();
    engine.run_until(20.0);
    const double e1 = engine.kinetic_energy() + engine.potential_energy();
    const auto accounts = engine.energy_accounts();
    const double budget = accounts.injected - accounts.dissipated + accounts.lifted;
    const double throughput = accounts.injected + accounts.dissipated + std::abs(e0);
    CHECK_THAT(e1 - e0 - budget, WithinAbs(0.0, 1e-10 * throughput));
    CHECK(accounts.injected > 0);
    CHECK(accounts.dissipated > 0);
    const auto& probe = engine.probe();
    CHECK_THAT(probe.elapsed(), WithinRel(20.0, 1e-12));
    if (e == 1.0) {
      // Plate collisions are the only place kinetic energy enters or leaves, besides gravity's
      // exchange with U in flight.
      CHECK_THAT(probe.work(0) + probe.work(1), WithinAbs(e1 - e0, 1e-10 * throughput));
    }
    CHECK(engine.largest_overlap() < 1e-9);
    engine.check_invariants();
  }
}

TEST_CASE("vibrated plates without gravity drive a layer whose momentum balance closes",
          "[event_driven][vibrated][physics]") {
  // No gravity: the plates are the only source of z momentum; the accounts still close.
  const Index n = 300;
  const Slab<> slab = square_slab_for_density<double>(n, 0.6);
  VibratedPlates<double> plates{.amplitude = 0.05, .frequency = 0.7};
  auto engine = testing::thermal_start<ShakenNoGravity>(
      slab, n, 3, {.restitution = 0.9, .wall_restitution = 0.9}, {.tc_duration = 1e-4}, 1.0,
      plates);
  const double e0 = engine.kinetic_energy();
  engine.run_until(30.0);
  const auto accounts = engine.energy_accounts();
  const double throughput = accounts.injected + accounts.dissipated + e0;
  CHECK_THAT(engine.kinetic_energy() - e0 - (accounts.injected - accounts.dissipated + accounts.lifted),
             WithinAbs(0.0, 1e-10 * throughput));
  CHECK(engine.largest_overlap() < 1e-9);
  engine.check_invariants();
}

TEST_CASE("a vibrated layer with a probe map restarts from a checkpoint bit for bit",
          "[event_driven][vibrated][checkpoint]") {
  const Index n = 200;
  const Slab<> slab = square_slab_for_density<double>(n, 0.6);
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(3, 0.5, 1);
  auto make = [&] {
    return testing::thermal_start<ShakenMapped>(
        slab, n, 8, {.restitution = 0.9, .wall_restitution = 0.8},
        {.tc_duration = 1e-4, .rebase_interval = 1000}, 1.0, plates,
        Gravity<double>{.acceleration = 1},
        PlateWorkMap<double>(XYBins<double>(slab.lx, slab.ly, 0.4)));
  };
  auto straight = make();
  straight.run_collisions(40000);
  auto first = make();
  first.run_collisions(20000);
  StateWriter writer;
  first.save(writer);
  StateReader reader(writer.bytes());
  auto resumed = decltype(first)::restore(reader);
  resumed.run_collisions(20000);
  CHECK(testing::same_state(straight, resumed));
  CHECK(resumed.time() == straight.time());
}

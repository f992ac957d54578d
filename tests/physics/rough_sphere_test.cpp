// Rough hard spheres in the event-driven engine: energy budgets that include rotation, a
// sphere sliding on a plate under gravity until it rolls (the billiard ball: deceleration μg,
// rolling at v₀/(1 + q) from t = 2v₀/(7μg) for a solid sphere, and the angular momentum about
// the contact point conserved throughout), checkpoints that carry the spins, and the smooth
// limit β = −1.
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "support/event_driven_start.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

using Rule = RoughHardSphereCollision<double>;

struct Rough : HardSpherePolicies {
  using collision = Rule;
};
struct RoughKicked : Rough {
  using forcing = GlobalKick;
};
struct RoughFalling : Rough {
  using body_force = Gravity<double>;
};
struct RoughShaken : RoughFalling {
  using plates = VibratedPlates<double>;
  using probe = PlateWorkTotals<double>;
};

// Spins drawn at rotational temperature `t_rot`: I ⟨ω_x²⟩ = t_rot (unit mass, I = q σ²/4).
Matrix3X<double> thermal_spins(Index n, double t_rot, double q, double sigma, Random& random) {
  Matrix3X<double> w(3, n);
  thermal_velocities(w, t_rot / (q * sigma * sigma / 4), random);
  return w;
}

template <class Policies, class G>
EventDrivenEngine<G, Policies> spinning_start(const G& g, Index n, std::uint64_t seed, Rule rule,
                                              EventDrivenOptions options = {},
                                              typename Policies::forcing forcing = {},
                                              typename Policies::plates plates = {},
                                              typename Policies::body_force body_force = {}) {
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(g, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  return EventDrivenEngine<G, Policies>({.geometry = g,
                                         .positions = r,
                                         .velocities = v,
                                         .angular_velocities =
                                             thermal_spins(n, 1.0, rule.inertia, g.diameter, random),
                                         .collision = rule,
                                         .options = options,
                                         .forcing = std::move(forcing),
                                         .plates = plates,
                                         .body_force = body_force});
}

}  // namespace

TEST_CASE("kicked rough spheres: energy in minus energy out is the change of translational "
          "and rotational energy",
          "[rough][event_driven][physics]") {
  const Slab<> slab = square_slab_for_density<double>(400, 0.6);
  for (const Rule rule : {Rule{.restitution = 0.8, .wall_restitution = 0.9,
                               .tangential_restitution = 0, .wall_tangential_restitution = 0.5},
                          Rule{.restitution = 0.9, .tangential_restitution = 0.6,
                               .wall_tangential_restitution = 0.6, .friction = 0.1,
                               .wall_friction = 0.2}}) {
    CAPTURE(rule.friction);
    auto engine = spinning_start<RoughKicked>(slab, 400, 3, rule, {}, GlobalKick({.kick = 0.2}));
    const double e0 = engine.kinetic_energy() + engine.rotational_energy();
    engine.run_collisions(100000);
    const auto accounts = engine.energy_accounts();
    CHECK(accounts.injected > 0);
    CHECK(accounts.dissipated > 0);
    const double change = engine.kinetic_energy() + engine.rotational_energy() - e0;
    CHECK(std::abs(accounts.injected - accounts.dissipated - change) <
          1e-9 * (accounts.injected + accounts.dissipated));
    // Rotation takes its share: without it the budget would miss by the spins' change.
    CHECK(engine.rotational_energy() > 0.1 * engine.kinetic_energy());
    engine.check_invariants();
  }
}

TEST_CASE("vibrated rough spheres: the budget closes with rotation, and the probe sees it",
          "[rough][event_driven][vibrated][physics]") {
  // With lossless pairs (e = 1, β = 1: perfectly rough and elastic) every change of K + R + U
  // happens at a plate collision, so the probe's record of them adds up to the whole change.
  const Index n = 300;
  const Slab<> slab = square_slab_for_density<double>(n, 0.5);
  const double g = 1;
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(3, 0.5, g);
  for (const Rule rule : {Rule{.restitution = 1, .wall_restitution = 0.8,
                               .tangential_restitution = 1, .wall_tangential_restitution = 0,
                               .wall_friction = 0.3},
                          Rule{.restitution = 0.85, .wall_restitution = 0.8,
                               .tangential_restitution = 0.2, .wall_tangential_restitution = 0.2,
                               .friction = 0.3, .wall_friction = 0.3}}) {
    CAPTURE(rule.restitution);
    auto engine = spinning_start<RoughShaken>(slab, n, 11, rule, {.tc_duration = 1e-4}, {}, plates,
                                              Gravity<double>{.acceleration = g});
    engine.start_measurement();
    const auto energy = [&] {
      return engine.kinetic_energy() + engine.rotational_energy() + engine.potential_energy();
    };
    const double e0 = energy();
    engine.run_until(20.0);
    const double e1 = energy();
    const auto accounts = engine.energy_accounts();
    const double budget = accounts.injected - accounts.dissipated + accounts.lifted;
    const double throughput = accounts.injected + accounts.dissipated + std::abs(e0);
    CHECK_THAT(e1 - e0 - budget, WithinAbs(0.0, 1e-10 * throughput));
    CHECK(accounts.injected > 0);
    if (rule.restitution == 1) {
      const auto& probe = engine.probe();
      CHECK_THAT(probe.work(0) + probe.work(1), WithinAbs(e1 - e0, 1e-10 * throughput));
    }
    engine.check_invariants();
  }
}

TEST_CASE("a rough sphere sliding on a plate decelerates at mu g and rolls at v0/(1 + q)",
          "[rough][event_driven][gravity][physics]") {
  // One sphere under gravity g on the bottom plate, sliding at v₀ without spin. Coulomb
  // friction μ_w m g slows the centre and spins the sphere up until its contact point stops:
  // v(t) = v₀ − μ_w g t until t* = v₀ / (μ_w g (1 + 1/q)), then v = v₀/(1 + q) for good. The
  // plate's normal impulse over any stretch of time is g times it (momentum balance), however
  // the sphere bounces or hops, so the friction it allows is μ_w g on average to within one
  // hop's μ_w g tc.
  const double g = 1, v0 = 1, mu = 0.2, tc = 1e-4;
  const Slab<> slab{.lx = 6, .ly = 6, .height = 1.75};
  for (const double q : {0.4, 2.0 / 3.0}) {
    CAPTURE(q);
    Matrix3X<double> r(3, 1), v(3, 1);
    r << 3, 3, slab.z_min() + 1e-4;
    v << v0, 0, 0;
    EventDrivenEngine<Slab<>, RoughFalling> engine(
        {.geometry = slab,
         .positions = r,
         .velocities = v,
         .collision = {.wall_restitution = 0.5, .wall_tangential_restitution = 0,
                       .wall_friction = mu, .inertia = q},
         .options = {.tc_duration = tc},
         .body_force = Gravity<double>{.acceleration = g}});
    const double rolls_at = v0 / (mu * g * (1 + 1 / q));
    // Angular momentum about the contact point over m σ/2: n × v + q u, u = (σ/2) ω.
    const auto about_contact = [&] {
      const Vec3<double> n(0, 0, 1);
      const Vec3<double> u = engine.angular_velocities().col(0) * (slab.diameter / 2);
      return (n.cross(engine.velocities().col(0).eval()) + q * u).eval();
    };
    const Vec3<double> l0 = about_contact();
    const double slack = 5 * mu * g * tc;
    for (const double fraction : {0.25, 0.5, 0.9}) {
      engine.run_until(fraction * rolls_at);
      CHECK_THAT(engine.velocities()(0, 0), WithinAbs(v0 - mu * g * engine.time(), slack));
      CHECK((about_contact() - l0).norm() < 1e-12);
    }
    engine.run_until(2 * rolls_at);
    CHECK_THAT(engine.velocities()(0, 0), WithinAbs(v0 / (1 + q), slack));
    // Rolling: the contact point is still, u = n × v (ω along +y for a motion along +x).
    CHECK_THAT(engine.angular_velocities()(1, 0) * slab.diameter / 2,
               WithinAbs(v0 / (1 + q), slack));
    CHECK((about_contact() - l0).norm() < 1e-12);
    CHECK(engine.counts().lifted > 1000);
  }
}

TEST_CASE("a sphere spinning about the plate's normal keeps its spin while it rests",
          "[rough][event_driven][gravity][physics]") {
  // The contact point of a spin about the normal does not slip along the plate: no friction.
  const Slab<> slab{.lx = 6, .ly = 6, .height = 1.75};
  Matrix3X<double> r(3, 1), v = Matrix3X<double>::Zero(3, 1), w(3, 1);
  r << 3, 3, slab.z_min() + 1e-3;
  w << 0, 0, 5;
  EventDrivenEngine<Slab<>, RoughFalling> engine(
      {.geometry = slab, .positions = r, .velocities = v, .angular_velocities = w,
       .collision = {.wall_restitution = 0.5, .wall_tangential_restitution = 0,
                     .wall_friction = 0.3},
       .options = {.tc_duration = 1e-4},
       .body_force = Gravity<double>{.acceleration = 1}});
  CHECK(engine.angular_velocities() == w);
  engine.run_until(3.0);
  CHECK(engine.counts().lifted > 1000);
  CHECK((engine.angular_velocities() - w).norm() < 1e-12);
  CHECK(engine.velocities().col(0).head<2>().norm() < 1e-12);
}

TEST_CASE("checkpoints carry the spins: a restored rough run goes on bit for bit",
          "[rough][event_driven][checkpoint]") {
  const Index n = 300;
  const Slab<> slab = square_slab_for_density<double>(n, 0.5);
  const VibratedPlates<double> plates = VibratedPlates<double>::from_acceleration(3, 0.5, 1.0);
  auto engine = spinning_start<RoughShaken>(
      slab, n, 5,
      {.restitution = 0.9, .wall_restitution = 0.8, .tangential_restitution = 0.1,
       .wall_tangential_restitution = 0.1, .friction = 0.4, .wall_friction = 0.4},
      {.tc_duration = 1e-4}, {}, plates, Gravity<double>{.acceleration = 1});
  engine.run_until(2.0);
  StateWriter writer;
  engine.save(writer);
  StateReader reader(writer.bytes());
  auto resumed = EventDrivenEngine<Slab<>, RoughShaken>::restore(reader);
  engine.run_until(4.0);
  resumed.run_until(4.0);
  CHECK(resumed.counts().collisions == engine.counts().collisions);
  CHECK((resumed.velocities() == engine.velocities()));
  CHECK((resumed.angular_velocities() == engine.angular_velocities()));
  CHECK((engine.angular_velocities().array() != 0).any());
}

TEST_CASE("beta = -1 runs as the smooth rule does, to rounding", "[rough][event_driven]") {
  const Index n = 200;
  const Slab<> slab = square_slab_for_density<double>(n, 0.6);
  auto smooth = testing::thermal_start<HardSpherePolicies>(slab, n, 9, {.restitution = 0.9});
  auto rough = testing::thermal_start<Rough>(slab, n, 9, {.restitution = 0.9});
  // Over a few hundred collisions the rounding of two formulas stays far below the chaos that
  // would amplify it over thousands.
  smooth.run_collisions(300);
  rough.run_collisions(300);
  CHECK(rough.counts().wall_collisions == smooth.counts().wall_collisions);
  CHECK((rough.velocities() - smooth.velocities()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(rough.rotational_energy() == 0);
}

TEST_CASE("spins given to a rule that keeps none, or of the wrong size, are refused by name",
          "[rough][event_driven][refusal]") {
  const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10};
  Matrix3X<double> r(3, 2), v = Matrix3X<double>::Zero(3, 2);
  r << 3.5, 6.5, 5, 5, 5, 5;
  const auto refused = [&](auto make) {
    try {
      make();
    } catch (const ParameterError& error) {
      return error.parameter() == "angular_velocities";
    }
    return false;
  };
  CHECK(refused([&] {
    EventDrivenEngine<PeriodicBox<>> engine(
        {.geometry = box, .positions = r, .velocities = v, .angular_velocities = v});
  }));
  CHECK(refused([&] {
    EventDrivenEngine<PeriodicBox<>, Rough> engine(
        {.geometry = box, .positions = r, .velocities = v,
         .angular_velocities = Matrix3X<double>::Zero(3, 3)});
  }));
  Matrix3X<double> bad = Matrix3X<double>::Zero(3, 2);
  bad(1, 1) = std::nan("");
  CHECK(refused([&] {
    EventDrivenEngine<PeriodicBox<>, Rough> engine(
        {.geometry = box, .positions = r, .velocities = v, .angular_velocities = bad});
  }));
}

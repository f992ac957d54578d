// The frictional spring-dashpot law (collision/frictional_spring_dashpot.hpp) in the
// time-stepped engine, against closed forms: a sphere sliding on a plate under Coulomb
// friction (deceleration μ_w g, rolling at v0/(1 + q) from t = q v0/((1 + q) μ_w g), q = 2/5
// for a solid sphere: Newton's laws for the centre and the spin about it), a pushed sphere
// that sticks below μ F_n and slides above (statics, and Newton at the constant kinetic
// friction μ F_n), and an oblique binary collision (momentum and angular momentum conserved:
// the forces between the spheres are equal and opposite and meet at one contact point).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/engine/time_stepped.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter (m)
constexpr double g = 9.80;             // m/s²
constexpr double q = 0.4;              // I / (m R²) of a solid sphere

// Rough spheres with friction on a still plate under gravity.
struct SlidingScene : SoftSpherePolicies<> {
  using collision = FrictionalSpringDashpot<>;
  using plates = StillPlates<>;
};
// The same without gravity: binary collisions.
struct FreeScene : SlidingScene {
  using body_force = NoGravity;
};

Slab<> small_slab(double side = 8.0) {
  return {.lx = side * sigma, .ly = side * sigma, .height = 1.75 * sigma, .diameter = sigma};
}

}  // namespace

TEST_CASE("A sphere sliding on the plate decelerates at mu_w g and rolls at 5/7 v0 from "
          "t = 2 v0/(7 mu_w g)") {
  const double mu_wall = 0.3;
  const auto law = FrictionalSpringDashpot<>::with_friction(SpringDashpot<>::paper(), 0.5, mu_wall);
  const double v0 = 0.5;  // m/s: sliding lasts 49 ms, 25 periods of the tangential spring
  RoughSphereStore<> store(1);
  // At rest on the plate vertically: the normal force is g, so the cap is μ_w g throughout.
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma - g / law.plate.young;
  store.velocities().col(0) << v0, 0, 0;
  TimeSteppedEngine<SlidingScene> engine(
      {.geometry = small_slab(), .particles = store, .collision = law});
  const double t_roll = 2 * v0 / (7 * mu_wall * g);
  const auto slip = [&] {
    return engine.velocities()(0, 0) - sigma / 2 * engine.particles().angular_velocities()(1, 0);
  };

  // Sliding: every step's tangential force is the cap, so the closed form holds to rounding.
  const Index half_way = engine.steps_for(t_roll / 2);
  engine.run(half_way);
  const double t = engine.time();
  CHECK_THAT(engine.velocities()(0, 0), WithinRel(v0 - mu_wall * g * t, 1e-9));
  CHECK_THAT(engine.particles().angular_velocities()(1, 0),
             WithinRel(mu_wall * g * t / (q * sigma / 2), 1e-9));

  // The slip stops when the decelerating centre meets the spinning-up surface. The spring
  // takes over from the cap within its own time, 1/ω_t with ω_t² = (1 + 1/q) k_tw.
  double previous = slip();
  double stopped = -1;
  while (engine.time() < 2 * t_roll) {
    engine.step();
    const double now = slip();
    if (now <= 0) {
      stopped = engine.time() - engine.dt() * now / (now - previous);
      break;
    }
    previous = now;
  }
  const double resolution = 1 / std::sqrt((1 + 1 / q) * law.plate_tangential_stiffness);
  CHECK_THAT(stopped, WithinAbs(t_roll, resolution + engine.dt()));

  // Rolling: the tangential spring's wiggle decays at 3.5 γ_sw / 2 = 350/s; after 0.1 s the
  // contact point is at rest, and m v R + I ω, which friction at the contact point leaves
  // unchanged, gives v = v0 / (1 + q).
  engine.run_for(0.1);
  CHECK_THAT(slip(), WithinAbs(0.0, 1e-9 * v0));
  CHECK_THAT(engine.velocities()(0, 0), WithinRel(v0 / (1 + q), 1e-9));
}

namespace {

// A sphere without spin (a block) on the bottom plate, pressed by its weight, pushed along x
// by `push` per unit mass from t = 0, for `duration`: velocity Verlet with the law's plate
// kernel, as the engine steps it. Returns the block's travel, speed and contact displacement ξ
// at the end, and the largest travel on the way.
struct Pushed {
  double travel, speed, displacement, farthest;
};
Pushed push_block(const FrictionalSpringDashpot<>& law, double push, double duration,
                  double dt) {
  const auto kernel = law.plate_kernel(sigma, dt);
  const double overlap = g / law.plate.young;  // the normal force is g: vertical rest
  double x = 0, farthest = 0;
  double v[3] = {0, 0, 0};
  double xi[2] = {0, 0};
  const auto acceleration = [&] {
    ContactResult<double> contact{};
    kernel.apply</*Rotates=*/false, false>(1.0, overlap, v, nullptr, 0.0, xi, contact);
    return contact.force[0] + push;
  };
  double a = push;  // the first pass sees ξ = 0 and v = 0: no tangential force yet
  const auto steps = Index(std::ceil(duration / dt));
  for (Index k = 0; k < steps; ++k) {
    v[0] += a * dt / 2;
    x += v[0] * dt;
    a = acceleration();
    v[0] += a * dt / 2;
    farthest = std::max(farthest, x);
  }
  return {x, v[0], xi[0], farthest};
}

}  // namespace

TEST_CASE("A pushed sphere sticks below mu F_n, its spring balancing the push, and slides above") {
  auto law = FrictionalSpringDashpot<>::with_friction(SpringDashpot<>::paper(), 0.5, 0.4);
  const double k = law.plate_tangential_stiffness;
  const double cap = law.plate_friction * g;  // μ_w |F_n| per unit mass
  const double dt = law.contact_time() / 50;
  SECTION("below the cap: stuck, the spring holding the push") {
    // The spring (ω² = k_tw without spin) is damped at γ_sw/2 = 100/s: 0.3 s leaves e^-30.
    // A suddenly applied force overshoots a spring by at most its static stretch: at 0.4 of
    // the cap even the overshoot holds, and the block never slips (travel = ξ).
    const double push = 0.4 * cap;
    const Pushed end = push_block(law, push, 0.3, dt);
    CHECK_THAT(k * end.displacement, WithinRel(push, 1e-9));
    CHECK_THAT(end.travel, WithinRel(push / k, 1e-9));
    CHECK_THAT(end.speed, WithinAbs(0.0, 1e-12));
    CHECK(end.farthest <= 2 * push / k);
    // At 0.8 the overshoot slips, and the block sticks further on, still held. Its travel is
    // bounded by the work of the push: at the turning point f x = k ξ²/2 + cap s + losses,
    // with x = ξ + s and ξ <= cap/k, so s <= cap (f − cap/2) / (k (cap − f)).
    const double harder_push = 0.8 * cap;
    const Pushed harder = push_block(law, harder_push, 0.3, dt);
    CHECK_THAT(k * harder.displacement, WithinRel(harder_push, 1e-9));
    CHECK_THAT(harder.speed, WithinAbs(0.0, 1e-12));
    CHECK(harder.travel > harder.displacement);  // it did slip
    CHECK(harder.farthest <=
          cap / k + cap * (harder_push - cap / 2) / (k * (cap - harder_push)));
  }
  SECTION("above the cap: sliding, accelerated by the push less the kinetic friction") {
    const double push = 1.5 * cap;
    const Pushed early = push_block(law, push, 0.05, dt);
    const Pushed late = push_block(law, push, 0.1, dt);
    const double elapsed = std::ceil(0.1 / dt) * dt - std::ceil(0.05 / dt) * dt;
    CHECK_THAT((late.speed - early.speed) / elapsed, WithinRel(push - cap, 1e-9));
    CHECK(late.travel > 1000 * push / k);
  }
}

namespace {

// Total momentum, and angular momentum about the point `about`, per unit sphere mass.
struct Momenta {
  Vec3<double> linear;
  Vec3<double> angular;
};
template <class Engine>
Momenta momenta_of(const Engine& engine, const Vec3<double>& about) {
  Momenta m{Vec3<double>::Zero(), Vec3<double>::Zero()};
  const auto& r = engine.positions();
  const auto& v = engine.velocities();
  const auto& w = engine.particles().angular_velocities();
  for (Index i = 0; i < r.cols(); ++i) {
    m.linear += v.col(i);
    const Vec3<double> arm = r.col(i) - about;
    const Vec3<double> velocity = v.col(i);
    m.angular += arm.cross(velocity) + sigma * sigma / 10 * w.col(i);
  }
  return m;
}

// Kinetic energy, the normal springs' and the tangential springs' energy, per unit mass.
template <class Engine>
double mechanical_energy(const Engine& engine) {
  double tangential = 0;
  const auto& history = engine.contact_history();
  const Index pairs = engine.neighbor_list().pair_count();
  for (Index k = 0; k < pairs; ++k) {
    tangential += history.pair_displacement(std::size_t(k)).squaredNorm();
  }
  return engine.kinetic_energy() + engine.pair_elastic_energy() +
         engine.collision().tangential_stiffness * tangential / 2;
}

}  // namespace

TEST_CASE("An oblique frictional collision conserves momentum and angular momentum, and never "
          "gains energy") {
  const auto law = FrictionalSpringDashpot<>::with_friction(SpringDashpot<>::paper(), 0.3, 0.3);
  RoughSphereStore<> store(2);
  const double z = 0.875 * sigma;
  // Impact parameter σ/2, with spins about all three axes (v/R is 170/s).
  store.positions().col(0) << 3.4 * sigma, 4.0 * sigma, z;
  store.positions().col(1) << 4.5 * sigma, 4.5 * sigma, z;
  store.velocities().col(0) << 0.1, 0, 0;
  store.velocities().col(1) << -0.1, 0, 0;
  store.angular_velocities().col(0) << 30, -60, 120;
  store.angular_velocities().col(1) << -50, 20, -80;
  // Without a near list the contact search scans the Verlet list: the history's entries are
  // that list's (neighbor_list()).
  TimeSteppedEngine<FreeScene> engine({.geometry = small_slab(),
                                       .particles = store,
                                       .collision = law,
                                       .options = {.near_margin = 0}});
  const Vec3<double> about(4.0 * sigma, 4.25 * sigma, z);
  const Momenta before = momenta_of(engine, about);
  const double energy_before = mechanical_energy(engine);
  // Velocity Verlet keeps an oscillator's energy within (ω dt)²/4 of its own; two modes of
  // about the same ω (7 k_t = 2Y) at most twice that.
  const double omega = std::sqrt(std::max(2 * law.sphere.young, 7 * law.tangential_stiffness));
  const double wobble = std::pow(omega * engine.dt(), 2) / 2;
  double highest = energy_before;
  bool touched = false;
  // The spheres touch after about 100 steps, for about 50.
  for (int step = 0; step < 1000; ++step) {
    engine.step();
    touched = touched || engine.contact_history().pair_contacts() > 0;
    highest = std::max(highest, mechanical_energy(engine));
  }
  REQUIRE(touched);
  REQUIRE(engine.contact_history().pair_contacts() == 0);  // parted again
  const Momenta after = momenta_of(engine, about);
  const double p_scale = 0.1;
  const double l_scale = 0.1 * sigma;
  for (int c = 0; c < 3; ++c) {
    CHECK_THAT(after.linear[c] - before.linear[c], WithinAbs(0.0, 1e-13 * p_scale));
    CHECK_THAT(after.angular[c] - before.angular[c], WithinAbs(0.0, 1e-12 * l_scale));
  }
  CHECK(highest <= energy_before * (1 + wobble));
  CHECK(mechanical_energy(engine) < energy_before);
  // The friction did act: the spins changed.
  CHECK((engine.particles().angular_velocities().col(0) - store.angular_velocities().col(0))
            .norm() > 1);
}

// The rough hard-sphere rule against the kinematics of a binary collision of equal rough
// spheres (I = q m σ²/4), worked out apart from the rule's code: linear momentum and each
// sphere's angular momentum about the contact point are conserved, the contact point's normal
// velocity becomes −e times itself and its tangential one −β times itself, and the kinetic
// energy (translation and rotation) falls by (m/4)[(1 − e²) g_n² + (1 − β²) q/(1 + q) g_t²]
// (Huthmann & Zippelius 1997). Walton's cap: sliding moves exactly μ times the normal impulse.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

struct Body {
  Vec3<double> v;
  Vec3<double> u;  // rim velocity (σ/2) ω
};

Vec3<double> random_vector(Random& random) {
  return {random.normal(), random.normal(), random.normal()};
}

Vec3<double> random_normal(Random& random) { return random_vector(random).normalized(); }

// Velocity of i's surface relative to j's at the contact point, n from j to i.
Vec3<double> contact_velocity(const Body& i, const Body& j, const Vec3<double>& n) {
  return i.v - j.v - (i.u + j.u).cross(n);
}

double energy(const Body& b, double q) { return 0.5 * (b.v.squaredNorm() + q * b.u.squaredNorm()); }

// Angular momentum about the contact point over m σ/2: (r − c) × v + q u with r − c = ±(σ/2) n.
Vec3<double> angular_about_contact(const Body& b, const Vec3<double>& arm, double q) {
  return arm.cross(b.v) + q * b.u;
}

PairChange<double> collide(const RoughHardSphereCollision<>& rule, Body& i, Body& j,
                           const Vec3<double>& n, bool elastic = false) {
  RoughSphereState si{i.u}, sj{j.u};
  const Vec3<double> v = i.v - j.v;
  const PairChange<double> change = rule.pair(PairImpact<double, RoughSphereState>{
      .normal = n, .velocity = v, .normal_speed = n.dot(v), .velocity_scale = 1, .first = 0,
      .second = 1, .elastic = elastic, .first_state = si, .second_state = sj});
  i.v += change.first;
  j.v += change.second;
  i.u = si.rim_velocity;
  j.u = sj.rim_velocity;
  return change;
}

PlateChange<double> bounce(const RoughHardSphereCollision<>& rule, Body& b, const Vec3<double>& n,
                           double least_rebound = 0, bool elastic = false) {
  RoughSphereState s{b.u};
  const PlateChange<double> change = rule.plate(PlateImpact<double, RoughSphereState>{
      .normal = n, .velocity = b.v, .normal_speed = n.dot(b.v), .velocity_scale = 1,
      .sphere = 0, .plate = 0, .elastic = elastic, .least_rebound = least_rebound, .state = s});
  b.v += change.velocity;
  b.u = s.rim_velocity;
  return change;
}

// Two spheres about to collide: random velocities and spins, approaching along n.
void approaching(Random& random, Body& i, Body& j, Vec3<double>& n) {
  do {
    n = random_normal(random);
    i = {random_vector(random), random_vector(random)};
    j = {random_vector(random), random_vector(random)};
  } while (n.dot(i.v - j.v) >= -1e-3);
}

}  // namespace

TEST_CASE("rough pair collisions conserve momentum and angular momentum about the contact",
          "[collision][rough]") {
  Random random(11);
  for (int trial = 0; trial < 500; ++trial) {
    const double e = random.uniform(0.05, 1.0);
    const double beta = random.uniform(-1.0, 1.0);
    const double q = random.uniform(0.05, 2.0 / 3.0);
    const RoughHardSphereCollision<> rule{.restitution = e, .tangential_restitution = beta,
                                          .inertia = q};
    Body i, j;
    Vec3<double> n;
    approaching(random, i, j, n);
    const Vec3<double> g = contact_velocity(i, j, n);
    const double gn = g.dot(n);
    const Vec3<double> gt = g - gn * n;
    const Vec3<double> momentum = i.v + j.v;
    const Vec3<double> li = angular_about_contact(i, n, q), lj = angular_about_contact(j, -n, q);
    const double before = energy(i, q) + energy(j, q);
    const PairChange<double> change = collide(rule, i, j, n);

    CHECK((i.v + j.v - momentum).norm() < 1e-14 * (1 + momentum.norm()));
    CHECK((angular_about_contact(i, n, q) - li).norm() < 1e-13 * (1 + li.norm()));
    CHECK((angular_about_contact(j, -n, q) - lj).norm() < 1e-13 * (1 + lj.norm()));
    const Vec3<double> after = contact_velocity(i, j, n);
    CHECK_THAT(after.dot(n), WithinAbs(-e * gn, 1e-13 * g.norm()));
    CHECK((after - after.dot(n) * n + beta * gt).norm() < 1e-13 * g.norm());
    const double closed = 0.25 * ((1 - e * e) * gn * gn + (1 - beta * beta) * q / (1 + q) * gt.squaredNorm());
    CHECK_THAT(before - energy(i, q) - energy(j, q), WithinAbs(closed, 1e-13 * before));
    CHECK_THAT(change.lost, WithinAbs(closed, 1e-13 * before));
  }
}

TEST_CASE("beta = -1 is the smooth rule: spins untouched, the same velocity changes",
          "[collision][rough]") {
  Random random(12);
  for (int trial = 0; trial < 200; ++trial) {
    const double e = random.uniform(0.05, 1.0);
    const RoughHardSphereCollision<> rough{.restitution = e, .tangential_restitution = -1};
    const HardSphereCollision<> smooth{.restitution = e};
    Body i, j;
    Vec3<double> n;
    approaching(random, i, j, n);
    const Body i0 = i, j0 = j;
    const PairChange<double> change = collide(rough, i, j, n);
    NoSphereState none;
    const Vec3<double> v = i0.v - j0.v;
    const PairChange<double> expected = smooth.pair(PairImpact<double>{
        .normal = n, .velocity = v, .normal_speed = n.dot(v), .velocity_scale = 1, .first = 0,
        .second = 1, .elastic = false, .first_state = none, .second_state = none});
    CHECK((change.first - expected.first).norm() < 1e-14 * v.norm());
    CHECK_THAT(change.lost, WithinAbs(expected.lost, 1e-14 * v.squaredNorm()));
    CHECK(i.u == i0.u);
    CHECK(j.u == j0.u);
  }
}

TEST_CASE("impacts the engine marks elastic are elastic and smooth", "[collision][rough]") {
  Random random(13);
  const RoughHardSphereCollision<> rule{.restitution = 0.5, .wall_restitution = 0.5,
                                        .tangential_restitution = 0.3,
                                        .wall_tangential_restitution = 0.3, .friction = 0.2};
  Body i, j;
  Vec3<double> n;
  approaching(random, i, j, n);
  const Body i0 = i, j0 = j;
  const PairChange<double> change = collide(rule, i, j, n, /*elastic=*/true);
  CHECK(change.lost == 0);
  CHECK(i.u == i0.u);
  CHECK(j.u == j0.u);
  CHECK_THAT(energy(i, 0.4) + energy(j, 0.4), WithinRel(energy(i0, 0.4) + energy(j0, 0.4), 1e-14));
  Body b{Vec3<double>(0.3, -0.2, -1.0), Vec3<double>(0.5, 0.1, 0)};
  const PlateChange<double> at_plate = bounce(rule, b, Vec3<double>(0, 0, 1), 0, /*elastic=*/true);
  CHECK(at_plate.lost == 0);
  CHECK(b.v == Vec3<double>(0.3, -0.2, 1.0));
  CHECK(b.u == Vec3<double>(0.5, 0.1, 0));
}

TEST_CASE("Walton's model sticks below the Coulomb cap and slides above it",
          "[collision][rough]") {
  Random random(14);
  int sticking = 0, sliding = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double e = random.uniform(0.1, 1.0);
    const double beta0 = random.uniform(-0.9, 1.0);
    const double mu = random.uniform(0.0, 0.8);
    const double q = 0.4;
    const RoughHardSphereCollision<> walton{.restitution = e, .tangential_restitution = beta0,
                                            .friction = mu, .inertia = q};
    const RoughHardSphereCollision<> sticky{.restitution = e, .tangential_restitution = beta0,
                                            .inertia = q};
    Body i, j;
    Vec3<double> n;
    approaching(random, i, j, n);
    const Body i0 = i, j0 = j;
    const Vec3<double> g = contact_velocity(i, j, n);
    const double gn = g.dot(n);
    const Vec3<double> gt = g - gn * n;
    const PairChange<double> change = collide(walton, i, j, n);
    const Vec3<double> impulse = change.first;  // unit mass
    const double jn = impulse.dot(n);
    const Vec3<double> jt = impulse - jn * n;
    CHECK_THAT(jn, WithinRel(-(1 + e) / 2 * gn, 1e-13));
    // Sticking asks for J_t = −(1 + β₀) q/(2(1 + q)) g_t (the constant-β rule).
    const double asked = (1 + beta0) * q / (2 * (1 + q)) * gt.norm();
    if (asked <= mu * jn) {
      ++sticking;
      Body si = i0, sj = j0;
      collide(sticky, si, sj, n);
      CHECK((i.v - si.v).norm() < 1e-14 * g.norm());
      CHECK((i.u - si.u).norm() < 1e-14 * g.norm());
    } else {
      ++sliding;
      CHECK_THAT(jt.norm(), WithinRel(mu * jn, 1e-12));
      if (mu > 0) CHECK(jt.normalized().dot(-gt.normalized()) > 1 - 1e-12);
      // The effective β' = −1 + μ J_n k_t/|g_t| lies between −1 and β₀.
      const double beta_eff = -1 + mu * jn * 2 * (1 + q) / q / gt.norm();
      CHECK(beta_eff >= -1);
      CHECK(beta_eff <= beta0 + 1e-12);
      const Vec3<double> after = contact_velocity(i, j, n);
      CHECK((after - after.dot(n) * n + beta_eff * gt).norm() < 1e-12 * g.norm());
      const double closed = 0.25 * ((1 - e * e) * gn * gn +
                                    (1 - beta_eff * beta_eff) * q / (1 + q) * gt.squaredNorm());
      CHECK_THAT(change.lost, WithinAbs(closed, 1e-12 * g.squaredNorm()));
    }
    CHECK(change.lost >= -1e-15 * g.squaredNorm());
  }
  CHECK(sticking > 100);
  CHECK(sliding > 100);
}

TEST_CASE("a rough sphere at a plate: restitutions, angular momentum and loss",
          "[collision][rough]") {
  Random random(15);
  for (int trial = 0; trial < 300; ++trial) {
    const double e = random.uniform(0.05, 1.0);
    const double beta = random.uniform(-1.0, 1.0);
    const double q = random.uniform(0.05, 2.0 / 3.0);
    const RoughHardSphereCollision<> rule{.wall_restitution = e,
                                          .wall_tangential_restitution = beta, .inertia = q};
    const Vec3<double> n = random.uniform(0, 1) < 0.5 ? Vec3<double>(0, 0, 1) : Vec3<double>(0, 0, -1);
    Body b{random_vector(random), random_vector(random)};
    if (n.dot(b.v) > -1e-3) b.v -= (n.dot(b.v) + 0.5) * n;
    const Vec3<double> g = b.v - b.u.cross(n);
    const double gn = g.dot(n);
    const Vec3<double> gt = g - gn * n;
    const Vec3<double> l = angular_about_contact(b, n, q);
    const double before = energy(b, q);
    const PlateChange<double> change = bounce(rule, b, n);
    const Vec3<double> after = b.v - b.u.cross(n);
    CHECK_THAT(after.dot(n), WithinAbs(-e * gn, 1e-13 * g.norm()));
    CHECK((after - after.dot(n) * n + beta * gt).norm() < 1e-13 * g.norm());
    CHECK((angular_about_contact(b, n, q) - l).norm() < 1e-13 * (1 + l.norm()));
    const double closed = 0.5 * ((1 - e * e) * gn * gn + (1 - beta * beta) * q / (1 + q) * gt.squaredNorm());
    CHECK_THAT(before - energy(b, q), WithinAbs(closed, 1e-13 * before));
    CHECK_THAT(change.lost, WithinAbs(closed, 1e-13 * before));
  }
}

TEST_CASE("the Coulomb cap at a plate follows the resting rule's push", "[collision][rough]") {
  // A sphere sliding on the plate, landing slowly: the resting rule will send it off at
  // `hop`, so the plate's normal impulse is |g_n| + hop, and friction may take μ times that.
  const double mu = 0.3, e = 0.5;
  const RoughHardSphereCollision<> rule{.wall_restitution = e, .wall_tangential_restitution = 0,
                                        .wall_friction = mu};
  const Vec3<double> n(0, 0, 1);
  for (const double hop : {0.0, 0.01, 0.05}) {
    Body b{Vec3<double>(1, 0, -0.01), Vec3<double>::Zero()};
    bounce(rule, b, n, hop);
    const double pressed = std::max((1 + e) * 0.01, 0.01 + hop);
    CHECK_THAT(1 - b.v.x(), WithinRel(mu * pressed, 1e-12));
  }
}

TEST_CASE("rough rule parameters are refused by name", "[collision][rough]") {
  auto refuses = [](RoughHardSphereCollision<> rule, const char* name) {
    try {
      rule.validate();
    } catch (const ParameterError& error) {
      return error.parameter() == name;
    }
    return false;
  };
  CHECK(refuses({.tangential_restitution = 1.5}, "tangential_restitution"));
  CHECK(refuses({.wall_tangential_restitution = -1.01}, "wall_tangential_restitution"));
  CHECK(refuses({.friction = -0.1}, "friction"));
  CHECK(refuses({.wall_friction = std::nan("")}, "wall_friction"));
  CHECK(refuses({.inertia = 0.7}, "inertia"));
  CHECK(refuses({.inertia = 0}, "inertia"));
  CHECK(refuses({.restitution = 0}, "restitution"));
  CHECK_NOTHROW(RoughHardSphereCollision<>{.tangential_restitution = 1, .friction = 0,
                                           .inertia = 2.0 / 3.0}.validate());
}

// The hard-sphere collision rule against the kinematics of a binary collision of equal masses:
// the normal relative velocity becomes −e times itself, the tangential part is kept, momentum
// is conserved, and the kinetic energy falls by (m/4)(1 − e²) v_n² (from the centre-of-mass
// frame, where each sphere carries v_n/2).
#include <catch2/catch.hpp>

#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
double kinetic(const Vec3<double>& a, const Vec3<double>& b) {
  return 0.5 * (a.squaredNorm() + b.squaredNorm());
}

NoSphereState none;

PairChange<double> collide(const HardSphereCollision<>& rule, const Vec3<double>& n,
                           const Vec3<double>& v_ij, bool elastic = false) {
  return rule.pair(PairImpact<double>{.normal = n, .velocity = v_ij, .normal_speed = n.dot(v_ij),
                                      .velocity_scale = 1,
                                      .first = 0, .second = 1, .elastic = elastic,
                                      .first_state = none, .second_state = none});
}

PlateChange<double> bounce(const HardSphereCollision<>& rule, const Vec3<double>& n,
                           const Vec3<double>& v, bool elastic = false) {
  return rule.plate(PlateImpact<double>{.normal = n, .velocity = v, .normal_speed = n.dot(v),
                                        .velocity_scale = 1,
                                        .sphere = 0, .plate = 0, .elastic = elastic, .least_rebound = 0,
                                        .state = none});
}
}  // namespace

TEST_CASE("head-on collision reverses the normal velocity times e", "[collision]") {
  for (const double e : {1.0, 0.9, 0.5, 0.1}) {
    const HardSphereCollision<> rule{.restitution = e};
    const Vec3<double> n(1, 0, 0);  // from j to i
    Vec3<double> vi(-1, 0, 0);
    Vec3<double> vj(1, 0, 0);
    const PairChange<double> change = collide(rule, n, vi - vj);
    vi += change.first;
    vj += change.second;
    CHECK_THAT((vi - vj).dot(n), WithinRel(e * 2.0, 1e-15));
    CHECK_THAT((vi + vj).norm(), WithinAbs(0.0, 1e-15));
  }
}

TEST_CASE("oblique collisions keep the tangential part and conserve momentum", "[collision]") {
  Random random(3);
  for (int trial = 0; trial < 200; ++trial) {
    const double e = random.uniform(0.05, 1.0);
    const HardSphereCollision<> rule{.restitution = e};
    Vec3<double> n(random.normal(), random.normal(), random.normal());
    n.normalize();
    Vec3<double> vi(random.normal(), random.normal(), random.normal());
    Vec3<double> vj(random.normal(), random.normal(), random.normal());
    if ((vi - vj).dot(n) > 0) std::swap(vi, vj);  // approaching pairs only
    const Vec3<double> before = vi - vj;
    const double vn = before.dot(n);
    const double energy_before = kinetic(vi, vj);
    const Vec3<double> momentum_before = vi + vj;

    const PairChange<double> change = collide(rule, n, before);
    vi += change.first;
    vj += change.second;
    const Vec3<double> after = vi - vj;
    CHECK_THAT(after.dot(n), WithinAbs(-e * vn, 1e-13));
    CHECK_THAT((after - after.dot(n) * n - (before - vn * n)).norm(), WithinAbs(0.0, 1e-13));
    CHECK_THAT((vi + vj - momentum_before).norm(), WithinAbs(0.0, 1e-13));
    CHECK_THAT(energy_before - kinetic(vi, vj), WithinAbs(0.25 * (1 - e * e) * vn * vn, 1e-12));
    CHECK_THAT(change.lost, WithinAbs(0.25 * (1 - e * e) * vn * vn, 1e-12));
    // Marked elastic, the same impact loses nothing and reverses the normal part whole.
    const PairChange<double> elastic = collide(rule, n, before, true);
    CHECK_THAT((before + elastic.first - elastic.second).dot(n), WithinAbs(-vn, 1e-13));
    CHECK_THAT(elastic.lost, WithinAbs(0.0, 1e-13));
  }
}

TEST_CASE("a sphere hitting a plate reverses its normal velocity times e_wall", "[collision]") {
  const HardSphereCollision<> rule{.restitution = 1.0, .wall_restitution = 0.7};
  const Vec3<double> up(0, 0, 1);  // bottom plate's normal, into the box
  const Vec3<double> v(0.3, -0.2, -2.0);
  const PlateChange<double> change = bounce(rule, up, v);
  const Vec3<double> after = v + change.velocity;
  CHECK_THAT(after.z(), WithinRel(1.4, 1e-15));
  CHECK(after.x() == 0.3);
  CHECK(after.y() == -0.2);
  CHECK_THAT(change.lost, WithinRel(0.5 * (2.0 * 2.0 - 1.4 * 1.4), 1e-14));
  const Vec3<double> elastic = v + bounce(rule, up, v, true).velocity;
  CHECK(elastic.z() == 2.0);
}

TEST_CASE("restitution outside 0 < e <= 1 is refused", "[collision][errors]") {
  CHECK_NOTHROW(HardSphereCollision<>{.restitution = 1.0, .wall_restitution = 0.5}.validate());
  for (const double bad : {0.0, -0.1, 1.0000001, std::nan("")}) {
    try {
      HardSphereCollision<>{.restitution = bad}.validate();
      FAIL("expected ParameterError");
    } catch (const ParameterError& error) {
      CHECK(error.parameter() == "restitution");
    }
    CHECK_THROWS_AS(HardSphereCollision<>{.wall_restitution = bad}.validate(), ParameterError);
  }
}

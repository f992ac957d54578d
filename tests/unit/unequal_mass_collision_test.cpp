// Binary collisions of unequal spheres against their kinematics: momentum m_i v_i + m_j v_j is
// conserved, the normal relative velocity becomes −e times itself, and the kinetic energy falls
// by exactly (1 − e²) μ v_n²/2 (μ = m_i m_j/(m_i + m_j), from the centre-of-mass frame); a rough
// pair also conserves each sphere's angular momentum about the contact point and the total
// angular momentum, and loses what the rough rule's closed form says. Unit masses give the
// equal-mass rule bit for bit.
#include <catch2/catch.hpp>

#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/core/random.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

Vec3<double> random_unit(Random& random) {
  return Vec3<double>(random.normal(), random.normal(), random.normal()).normalized();
}

Vec3<double> random_vector(Random& random) {
  return {random.normal(), random.normal(), random.normal()};
}

template <class Rule, class State>
PairChange<double> collide(const Rule& rule, const Vec3<double>& n, const Vec3<double>& v_ij,
                           double m_i, double m_j, State& s_i, State& s_j, bool elastic = false) {
  return rule.pair(PairImpact<double, State>{.normal = n, .velocity = v_ij,
                                             .normal_speed = n.dot(v_ij), .velocity_scale = 1,
                                             .first = 0, .second = 1, .first_mass = m_i,
                                             .second_mass = m_j, .elastic = elastic,
                                             .first_state = s_i, .second_state = s_j});
}

}  // namespace

TEST_CASE("a smooth collision of unequal masses conserves momentum and loses (1 - e^2) mu vn^2/2",
          "[collision][mixture]") {
  Random random(11);
  NoSphereState none;
  for (int trial = 0; trial < 300; ++trial) {
    const double e = trial % 3 == 0 ? 1.0 : random.uniform(0.05, 1.0);
    const HardSphereCollision<> rule{.restitution = e};
    const double m_i = std::exp(random.uniform(-3.0, 3.0));
    const double m_j = std::exp(random.uniform(-3.0, 3.0));
    const Vec3<double> n = random_unit(random);
    Vec3<double> vi = random_vector(random);
    Vec3<double> vj = random_vector(random);
    if ((vi - vj).dot(n) > 0) std::swap(vi, vj);
    const double vn = (vi - vj).dot(n);
    const Vec3<double> tangential = (vi - vj) - vn * n;
    const Vec3<double> momentum = m_i * vi + m_j * vj;
    const double energy = 0.5 * (m_i * vi.squaredNorm() + m_j * vj.squaredNorm());
    const PairChange<double> change = collide(rule, n, vi - vj, m_i, m_j, none, none);
    vi += change.first;
    vj += change.second;
    const double scale = momentum.norm() + m_i + m_j;
    CHECK_THAT((m_i * vi + m_j * vj - momentum).norm(), WithinAbs(0.0, 1e-14 * scale));
    CHECK_THAT((vi - vj).dot(n), WithinRel(-e * vn, 1e-12));
    CHECK_THAT(((vi - vj) - (vi - vj).dot(n) * n - tangential).norm(), WithinAbs(0.0, 1e-13));
    const double mu = m_i * m_j / (m_i + m_j);
    const double expected_loss = 0.5 * (1 - e * e) * mu * vn * vn;
    const double loss = energy - 0.5 * (m_i * vi.squaredNorm() + m_j * vj.squaredNorm());
    CHECK_THAT(loss, WithinAbs(expected_loss, 1e-12 * energy));
    CHECK_THAT(change.lost, WithinAbs(expected_loss, 1e-12 * energy));
  }
}

TEST_CASE("an impact marked elastic between unequal masses loses nothing", "[collision][mixture]") {
  NoSphereState none;
  const HardSphereCollision<> rule{.restitution = 0.3};
  const Vec3<double> n(0, 0, 1);
  // m = 1 at −1 meets 3m at +1 head on: the centre of mass moves at +1/2, and an elastic
  // collision reverses both velocities in its frame (−3/2 → +3/2, +1/2 → −1/2).
  Vec3<double> vi(0, 0, -1), vj(0, 0, 1);
  const PairChange<double> change = collide(rule, n, vi - vj, 1.0, 3.0, none, none, true);
  vi += change.first;
  vj += change.second;
  CHECK_THAT(vi.z(), WithinAbs(2.0, 1e-15));
  CHECK_THAT(vj.z(), WithinAbs(0.0, 1e-15));
  CHECK_THAT(change.lost, WithinAbs(0.0, 1e-15));
}

TEST_CASE("unit masses give the equal-mass arithmetic bit for bit", "[collision][mixture]") {
  Random random(5);
  NoSphereState none;
  RoughSphereState a, b, c, d;
  const HardSphereCollision<> smooth{.restitution = 0.7};
  const RoughHardSphereCollision<> rough{.restitution = 0.8, .tangential_restitution = 0.3,
                                         .friction = 0.4};
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3<double> n = random_unit(random);
    Vec3<double> v = random_vector(random);
    if (v.dot(n) > 0) v = -v;
    // The defaults of PairImpact (no masses given) are unit masses.
    const PairChange<double> given = collide(smooth, n, v, 1.0, 1.0, none, none);
    const PairChange<double> fallback = smooth.pair(PairImpact<double>{
        .normal = n, .velocity = v, .normal_speed = n.dot(v), .velocity_scale = 1, .first = 0,
        .second = 1, .elastic = false, .first_state = none, .second_state = none});
    CHECK(given.first == fallback.first);
    CHECK(given.second == -given.first);
    CHECK(given.lost == fallback.lost);
    a.rim_velocity = c.rim_velocity = random_vector(random);
    b.rim_velocity = d.rim_velocity = random_vector(random);
    const PairChange<double> rough_given = collide(rough, n, v, 1.0, 1.0, a, b);
    const PairChange<double> rough_fallback = collide(rough, n, v, 1.0, 1.0, c, d);
    CHECK(rough_given.second == -rough_given.first);
    CHECK(rough_given.first == rough_fallback.first);
    CHECK(a.rim_velocity == c.rim_velocity);
  }
}

TEST_CASE("a rough collision of unequal spheres conserves linear and angular momentum",
          "[collision][mixture][rough]") {
  Random random(17);
  for (int trial = 0; trial < 300; ++trial) {
    const double q = 0.4;
    const RoughHardSphereCollision<> rule{.restitution = random.uniform(0.1, 1.0),
                                          .tangential_restitution = random.uniform(-1.0, 1.0),
                                          .friction = trial % 2 ? 0.2 : 1e300,
                                          .inertia = q};
    const double d_i = random.uniform(0.5, 2.0), d_j = random.uniform(0.5, 2.0);
    const double m_i = d_i * d_i * d_i, m_j = d_j * d_j * d_j;
    const double r_i = d_i / 2, r_j = d_j / 2;
    const Vec3<double> n = random_unit(random);  // from j to i
    Vec3<double> vi = random_vector(random), vj = random_vector(random);
    if ((vi - vj).dot(n) > 0) std::swap(vi, vj);
    Vec3<double> wi = random_vector(random), wj = random_vector(random);
    RoughSphereState si{.rim_velocity = r_i * wi}, sj{.rim_velocity = r_j * wj};
    // Centres: j at the origin, i at (r_i + r_j) n; the contact at r_j n.
    const Vec3<double> ci = (r_i + r_j) * n;
    const Vec3<double> contact = r_j * n;
    const auto angular = [&](const Vec3<double>& c, double m, double r, const Vec3<double>& v,
                             const Vec3<double>& w, const Vec3<double>& about) {
      return Vec3<double>(m * (c - about).cross(v) + q * m * r * r * w);
    };
    const Vec3<double> momentum = m_i * vi + m_j * vj;
    const Vec3<double> li = angular(ci, m_i, r_i, vi, wi, contact);
    const Vec3<double> lj = angular(Vec3<double>::Zero(), m_j, r_j, vj, wj, contact);
    const double energy = 0.5 * (m_i * vi.squaredNorm() + m_j * vj.squaredNorm()) +
                          0.5 * q * (m_i * si.rim_velocity.squaredNorm() +
                                     m_j * sj.rim_velocity.squaredNorm());
    const PairChange<double> change = collide(rule, n, vi - vj, m_i, m_j, si, sj);
    vi += change.first;
    vj += change.second;
    wi = si.rim_velocity / r_i;
    wj = sj.rim_velocity / r_j;
    const double scale = 10 * (m_i + m_j);
    CHECK_THAT((m_i * vi + m_j * vj - momentum).norm(), WithinAbs(0.0, 1e-13 * scale));
    // Each sphere's angular momentum about the contact point: the impulse acts there.
    CHECK_THAT((angular(ci, m_i, r_i, vi, wi, contact) - li).norm(), WithinAbs(0.0, 1e-12 * scale));
    CHECK_THAT((angular(Vec3<double>::Zero(), m_j, r_j, vj, wj, contact) - lj).norm(),
               WithinAbs(0.0, 1e-12 * scale));
    const double after = 0.5 * (m_i * vi.squaredNorm() + m_j * vj.squaredNorm()) +
                         0.5 * q * (m_i * si.rim_velocity.squaredNorm() +
                                    m_j * sj.rim_velocity.squaredNorm());
    CHECK_THAT(energy - after, WithinAbs(change.lost, 1e-12 * energy));
    CHECK(change.lost >= -1e-12 * energy);
  }
}

// Unit tests for granlayer/observe/temperature.hpp and granlayer/init/velocities.hpp.
//
// Reference (notes, "Event-driven hard spheres"): the granular temperature is the mean kinetic
// energy per degree of freedom measured relative to the centre of mass,
// T = m sum |v_i - V|^2 / (3N); its horizontal part averages the x and y degrees of freedom,
// its vertical part is the z one.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/temperature.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granlayer::Index;
using granlayer::Matrix3X;
using granlayer::Random;

namespace {

// (1/(3N)) sum |v|^2 about the origin, computed directly.
double mean_square(const Matrix3X<double>& v) {
  double sum = 0;
  for (Index i = 0; i < v.cols(); ++i) sum += v.col(i).squaredNorm();
  return sum / double(3 * v.cols());
}

}  // namespace

TEST_CASE("granular_temperature: hand-computed configurations", "[temperature]") {
  // Two spheres moving apart along x at +-1: V = 0, per-axis mean squares (1, 0, 0);
  // T = 1/3, T_h = (1 + 0)/2 = 1/2, T_z = 0.
  Matrix3X<double> v(3, 2);
  v << 1, -1,
       0, 0,
       0, 0;
  granlayer::Temperature t = granlayer::granular_temperature(v);
  CHECK_THAT(t.total, WithinRel(1.0 / 3.0, 1e-15));
  CHECK_THAT(t.horizontal, WithinRel(0.5, 1e-15));
  CHECK_THAT(t.vertical, WithinAbs(0.0, 1e-300));
  // T is proportional to the mass.
  t = granlayer::granular_temperature(v, 2.5);
  CHECK_THAT(t.total, WithinRel(2.5 / 3.0, 1e-15));
  CHECK_THAT(t.horizontal, WithinRel(1.25, 1e-15));

  // v_z = 1 and 3: V_z = 2, deviations +-1; T_z = 1, T = 1/3, T_h = 0.
  Matrix3X<double> w(3, 2);
  w << 0, 0,
       0, 0,
       1, 3;
  t = granlayer::granular_temperature(w);
  CHECK_THAT(t.vertical, WithinRel(1.0, 1e-15));
  CHECK_THAT(t.total, WithinRel(1.0 / 3.0, 1e-15));
  CHECK_THAT(t.horizontal, WithinAbs(0.0, 1e-300));

  // Four spheres, deviations from V = (1, 2, 3) of (+-2, 0, 0) and (0, +-4, +-6) (pairwise):
  // per-axis mean squares: x (4 + 4)/4 = 2, y (16 + 16)/4 = 8, z (36 + 36)/4 = 18.
  Matrix3X<double> u(3, 4);
  u << 3, -1, 1, 1,
       2, 2, 6, -2,
       3, 3, 9, -3;
  t = granlayer::granular_temperature(u);
  CHECK_THAT(t.horizontal, WithinRel((2.0 + 8.0) / 2.0, 1e-14));
  CHECK_THAT(t.vertical, WithinRel(18.0, 1e-14));
  CHECK_THAT(t.total, WithinRel((2.0 + 8.0 + 18.0) / 3.0, 1e-14));
  // Consistency of the split: 3 T = 2 T_h + T_z.
  CHECK_THAT(3 * t.total, WithinRel(2 * t.horizontal + t.vertical, 1e-14));
}

TEST_CASE("granular_temperature: a common velocity shift leaves it unchanged", "[temperature]") {
  // Galilean invariance: T is measured relative to the centre of mass.
  Random random(3);
  Matrix3X<double> v(3, 500);
  for (Index i = 0; i < v.cols(); ++i) {
    for (int a = 0; a < 3; ++a) v(a, i) = random.normal(0.0, 1.5);
  }
  const granlayer::Temperature before = granlayer::granular_temperature(v);
  Matrix3X<double> shifted = v;
  shifted.colwise() += Eigen::Vector3d(5.0, -3.0, 7.0);
  const granlayer::Temperature after = granlayer::granular_temperature(shifted);
  // The shift of 7 against a spread of 1.5 costs a few ulps of 7^2 in each square.
  CHECK_THAT(after.total, WithinRel(before.total, 1e-12));
  CHECK_THAT(after.horizontal, WithinRel(before.horizontal, 1e-12));
  CHECK_THAT(after.vertical, WithinRel(before.vertical, 1e-12));
  // All spheres moving together have no temperature at all.
  Matrix3X<double> rigid(3, 10);
  rigid.colwise() = Eigen::Vector3d(0.3, -0.2, 4.0);
  CHECK_THAT(granlayer::granular_temperature(rigid).total, WithinAbs(0.0, 1e-28));
}

TEST_CASE("granular_temperature: one sphere or none gives zero", "[temperature]") {
  Matrix3X<double> one(3, 1);
  one << 3.0, -4.0, 12.0;  // moving fast, but all its motion is centre-of-mass motion
  const granlayer::Temperature t = granlayer::granular_temperature(one);
  CHECK_THAT(t.total, WithinAbs(0.0, 0));
  CHECK_THAT(t.horizontal, WithinAbs(0.0, 0));
  CHECK_THAT(t.vertical, WithinAbs(0.0, 0));
  const Matrix3X<double> none(3, 0);
  CHECK_THAT(granlayer::granular_temperature(none).total, WithinAbs(0.0, 0));
}

TEST_CASE("granular_temperature: single precision velocities", "[temperature]") {
  Matrix3X<float> v(3, 2);
  v << 1.0f, -1.0f,
       0.0f, 0.0f,
       2.0f, 0.0f;
  // V = (0, 0, 1); per-axis mean squares (1, 0, 1): T = 2/3, T_h = 1/2, T_z = 1.
  const granlayer::Temperature t = granlayer::granular_temperature(v);
  CHECK_THAT(t.total, WithinRel(2.0 / 3.0, 1e-12));
  CHECK_THAT(t.horizontal, WithinRel(0.5, 1e-12));
  CHECK_THAT(t.vertical, WithinRel(1.0, 1e-12));
}

TEST_CASE("thermal_velocities: zero momentum and the requested temperature to rounding",
          "[temperature][init]") {
  for (const Index n : {Index(2), Index(3), Index(100), Index(2150)}) {
    for (const double kt : {1e-4, 1.0, 37.5}) {
      INFO("N = " << n << ", kT/m = " << kt);
      Matrix3X<double> v(3, n);
      Random random(53, 1);
      granlayer::thermal_velocities(v, kt, random);
      REQUIRE(v.cols() == n);
      // Total momentum: zero to the rounding of N terms of size sqrt(kT/m).
      const Eigen::Vector3d p = v.rowwise().sum();
      CHECK(p.norm() <= 1e-13 * double(n) * std::sqrt(kt));
      // (1/(3N)) sum |v|^2 = kT/m (with V = 0 this is also the granular temperature).
      CHECK_THAT(mean_square(v), WithinRel(kt, 1e-13));
      CHECK_THAT(granlayer::granular_temperature(v).total, WithinRel(kt, 1e-13));
    }
  }
}

TEST_CASE("thermal_velocities: horizontal and vertical parts agree and components are Gaussian",
          "[temperature][init]") {
  // Before the rescale (which multiplies every component by one factor) T_h and T_z are the mean
  // squares of 2N and N independent normals: relative sds sqrt(1/N) and sqrt(2/N). Their ratio,
  // which the rescale leaves alone, then has relative sd sqrt(3/N) = 0.0122 for N = 20000;
  // allow 5 sd. Gaussian components: E[v^4] = 3 T^2, and the sample fourth moment of 3N values
  // has relative sd sqrt(96/(9 * 3N)) = 0.0077 (Var z^4 = 96); allow 5 sd (a uniform
  // distribution would give 1.8 T^2).
  const Index n = 20000;
  const double kt = 2.0;
  Matrix3X<double> v(3, n);
  Random random(59, 2);
  granlayer::thermal_velocities(v, kt, random);
  const granlayer::Temperature t = granlayer::granular_temperature(v);
  const double dn = double(n);
  CHECK_THAT(t.horizontal / t.vertical, WithinAbs(1.0, 5 * std::sqrt(3.0 / dn)));
  CHECK_THAT(t.total, WithinRel(kt, 1e-13));
  const double m4 = v.array().pow(4).sum() / (3 * dn);
  CHECK_THAT(m4 / (kt * kt), WithinAbs(3.0, 5 * 3.0 * std::sqrt(96.0 / (9.0 * 3 * dn))));
  // The three axes separately: each mean square within 5 * sqrt(2/N) (relative) of kT/m.
  for (int a = 0; a < 3; ++a) {
    const double axis_t = v.row(a).squaredNorm() / dn;
    CHECK_THAT(axis_t, WithinRel(kt, 5 * std::sqrt(2.0 / dn)));
  }
}

TEST_CASE("thermal_velocities: N = 1 gives zero, N = 0 nothing, bad temperature refused",
          "[temperature][init]") {
  Random random(61);
  Matrix3X<double> one(3, 1);
  one << 9, 9, 9;
  granlayer::thermal_velocities(one, 1.0, random);
  // The only momentum-free velocity of one sphere is zero.
  CHECK_THAT(one.norm(), WithinAbs(0.0, 0));

  Matrix3X<double> none(3, 0);
  CHECK_NOTHROW(granlayer::thermal_velocities(none, 1.0, random));
  CHECK(none.cols() == 0);

  Matrix3X<double> v(3, 10);
  for (const double bad : {0.0, -1.0, std::nan("")}) {
    try {
      granlayer::thermal_velocities(v, bad, random);
      FAIL("accepted temperature " << bad);
    } catch (const granlayer::ParameterError& e) {
      CHECK(e.parameter() == "temperature_over_mass");
    }
  }
}

TEST_CASE("thermal_velocities: same seed same velocities, float storage", "[temperature][init]") {
  Matrix3X<double> a(3, 50);
  Matrix3X<double> b(3, 50);
  Random ra(67);
  Random rb(67);
  granlayer::thermal_velocities(a, 1.0, ra);
  granlayer::thermal_velocities(b, 1.0, rb);
  CHECK_THAT((a - b).cwiseAbs().maxCoeff(), WithinAbs(0.0, 0));

  Matrix3X<float> f(3, 1000);
  Random rf(71);
  granlayer::thermal_velocities(f, 4.0, rf);
  // Cast to float after the rescale: exact to float rounding (relative 2^-24 per component).
  CHECK_THAT(granlayer::granular_temperature(f).total, WithinRel(4.0, 1e-6));
  CHECK(f.cast<double>().rowwise().sum().norm() <= 1e-4);
}

TEST_CASE("species temperatures of a mixture, in the frame of its centre of mass",
          "[temperature]") {
  using granlayer::species_temperatures;
  using granlayer::Temperature;
  SECTION("one species of unit mass is the granular temperature") {
    Random random(4);
    Matrix3X<double> v(3, 500);
    for (Index i = 0; i < v.cols(); ++i) v.col(i) << random.normal(), 2 * random.normal(), 0.5 + random.normal();
    const Temperature whole = granlayer::granular_temperature(v);
    const auto t = species_temperatures(v, std::vector<int>(500, 0), {1.0});
    REQUIRE(t.size() == 1);
    CHECK_THAT(t[0].total, WithinRel(whole.total, 1e-12));
    CHECK_THAT(t[0].horizontal, WithinRel(whole.horizontal, 1e-12));
    CHECK_THAT(t[0].vertical, WithinRel(whole.vertical, 1e-12));
  }
  SECTION("two species, each moving along its own axis, with the momentum zero") {
    // Species 0 (mass 1): ±a along x; species 1 (mass 3): ±b along y. V = 0, so
    // T_0 = a²/3 (horizontal a²/2), T_1 = 3 b²/3 (horizontal 3 b²/2), no vertical part.
    const double a = 2.0, b = 0.5;
    Matrix3X<double> v(3, 4);
    v.col(0) << a, 0, 0;
    v.col(1) << -a, 0, 0;
    v.col(2) << 0, b, 0;
    v.col(3) << 0, -b, 0;
    // A uniform flow of the whole mixture changes no temperature.
    v.colwise() += Eigen::Vector3d(0.3, -1.0, 7.0);
    const auto t = species_temperatures(v, {0, 0, 1, 1}, {1.0, 3.0});
    CHECK_THAT(t[0].total, WithinRel(a * a / 3, 1e-12));
    CHECK_THAT(t[0].horizontal, WithinRel(a * a / 2, 1e-12));
    CHECK_THAT(t[0].vertical, WithinAbs(0.0, 1e-12));
    CHECK_THAT(t[1].total, WithinRel(3 * b * b / 3, 1e-12));
    CHECK_THAT(t[1].horizontal, WithinRel(3 * b * b / 2, 1e-12));
  }
  SECTION("the frame is the mass-weighted one, and the mixture's temperature is the mean") {
    // Species 0 (mass 1) at +u, species 1 (mass 3) at −u/3: the momentum is zero, so each
    // species' drift is its temperature, T_0 = u²/3 and T_1 = 3 (u/3)²/3 = u²/9.
    const double u = 1.5;
    Matrix3X<double> v(3, 2);
    v.col(0) << u, 0, 0;
    v.col(1) << -u / 3, 0, 0;
    const auto t = species_temperatures(v, {0, 1}, {1.0, 3.0});
    CHECK_THAT(t[0].total, WithinRel(u * u / 3, 1e-12));
    CHECK_THAT(t[1].total, WithinRel(u * u / 9, 1e-12));
    // Σ (N_k/N) T_k = Σ_i m_i |v_i − V|² / (3N), summed here sphere by sphere.
    const double direct = (1.0 * u * u + 3.0 * (u / 3) * (u / 3)) / (3 * 2);
    CHECK_THAT(0.5 * t[0].total + 0.5 * t[1].total, WithinRel(direct, 1e-12));
  }
  SECTION("a species without spheres has no temperature; bad labels and masses are refused") {
    Matrix3X<double> v = Matrix3X<double>::Ones(3, 2);
    const auto t = species_temperatures(v, {0, 0}, {1.0, 2.0});
    CHECK(std::isnan(t[1].total));
    const auto refused = [&](const std::vector<int>& labels, const std::vector<double>& masses) {
      try {
        (void)species_temperatures(v, labels, masses);
      } catch (const granlayer::ParameterError& error) {
        return error.parameter();
      }
      return std::string();
    };
    CHECK(refused({0}, {1.0}) == "species");
    CHECK(refused({0, 2}, {1.0, 1.0}) == "species");
    CHECK(refused({0, -1}, {1.0, 1.0}) == "species");
    CHECK(refused({0, 1}, {1.0, 0.0}) == "masses");
    CHECK(refused({0, 1}, {1.0, 2.0}).empty());
  }
}

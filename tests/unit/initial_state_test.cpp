// Unit tests for granlayer/init/random_placement.hpp and lattice_placement.hpp.
//
// Every placement is checked against an O(N^2) brute force over all pairs and all periodic
// images (shifts of -1, 0, +1 box lengths along each periodic axis), written here without the
// library's minimum_image.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/random_placement.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granlayer::Index;
using granlayer::Matrix3X;
using granlayer::PeriodicBox;
using granlayer::Random;
using granlayer::Slab;

namespace {

// Smallest centre-to-centre distance over all pairs, each at its nearest periodic image.
template <class G>
double smallest_pair_distance(const G& g, const Matrix3X<double>& p) {
  const granlayer::Vec3<double> l = g.lengths();
  const int rz = G::periodic[2] ? 1 : 0;
  double best2 = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < p.cols(); ++i) {
    for (Index j = i + 1; j < p.cols(); ++j) {
      const granlayer::Vec3<double> d = p.col(j) - p.col(i);
      for (int sx = -1; sx <= 1; ++sx) {
        for (int sy = -1; sy <= 1; ++sy) {
          for (int sz = -rz; sz <= rz; ++sz) {
            const double dx = d.x() + sx * l.x();
            const double dy = d.y() + sy * l.y();
            const double dz = d.z() + sz * l.z();
            best2 = std::min(best2, dx * dx + dy * dy + dz * dz);
          }
        }
      }
    }
  }
  return std::sqrt(best2);
}

// Every centre in [0, L) along the periodic axes and between the plates' contact heights
// [sigma/2, H - sigma/2] along a bounded one.
template <class G>
bool all_inside(const G& g, const Matrix3X<double>& p) {
  const granlayer::Vec3<double> l = g.lengths();
  for (Index i = 0; i < p.cols(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double x = p(a, i);
      if (!std::isfinite(x)) return false;
      if (G::periodic[a]) {
        if (x < 0 || x >= l[a]) return false;
      } else if (x < g.diameter / 2 || x > l[a] - g.diameter / 2) {
        return false;
      }
    }
  }
  return true;
}

double largest_difference(const Matrix3X<double>& a, const Matrix3X<double>& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("random_placement: slab at rho = 0.3 has N spheres, no overlap, all inside",
          "[init][random_placement]") {
  // L = 20, H = 1.75: N = 0.3 * 400 * 1.75 = 210.
  const Slab<> slab{.lx = 20, .ly = 20, .height = 1.75, .diameter = 1};
  const Index n = granlayer::number_for_density(slab, 0.3);
  REQUIRE(n == 210);
  Random random(17, 0);
  const Matrix3X<double> p = granlayer::random_placement(slab, n, random);
  REQUIRE(p.cols() == n);
  CHECK(all_inside(slab, p));
  CHECK(smallest_pair_distance(slab, p) >= 1.0);
  CHECK_THAT(granlayer::density_of(slab, p.cols()), WithinRel(210.0 / 700.0, 1e-14));

  // A uniform placement spreads over the whole slab: the mean height is the mid-plane 0.875,
  // and a uniform on [0.5, 1.25] has sd 0.75/sqrt 12, so the mean of 210 heights has sd
  // 0.0149; allow 5 sd (exclusion correlations only shrink the spread).
  CHECK_THAT(p.row(2).mean(), WithinAbs(0.875, 5 * 0.75 / std::sqrt(12.0 * 210.0)));
}

TEST_CASE("random_placement: monolayer gap H = sigma puts every centre at z = sigma/2",
          "[init][random_placement]") {
  const Slab<> slab{.lx = 15, .ly = 15, .height = 1.0, .diameter = 1};
  Random random(20, 0);
  const Matrix3X<double> p = granlayer::random_placement(slab, 60, random);
  REQUIRE(p.cols() == 60);
  CHECK(all_inside(slab, p));
  CHECK_THAT((p.row(2).array() - 0.5).abs().maxCoeff(), WithinAbs(0.0, 0));
  CHECK(smallest_pair_distance(slab, p) >= 1.0);
}

TEST_CASE("random_placement: thicker slab and non-unit diameter", "[init][random_placement]") {
  // sigma = 2, H = 5 (2.5 sigma), L = 24: V / sigma^3 = 360, rho = 0.3 gives N = 108.
  const Slab<> slab{.lx = 24, .ly = 24, .height = 5, .diameter = 2};
  const Index n = granlayer::number_for_density(slab, 0.3);
  REQUIRE(n == 108);
  Random random(18, 0);
  const Matrix3X<double> p = granlayer::random_placement(slab, n, random);
  REQUIRE(p.cols() == n);
  CHECK(all_inside(slab, p));  // z in [1, 4]
  CHECK(smallest_pair_distance(slab, p) >= 2.0);
}

TEST_CASE("random_placement: periodic box at rho = 0.3 has N spheres, no overlap, all inside",
          "[init][random_placement]") {
  // N = 300, L = (300 / 0.3)^(1/3) = 10.
  const PeriodicBox<> box = granlayer::cubic_box_for_density(Index(300), 0.3);
  Random random(19, 0);
  const Matrix3X<double> p = granlayer::random_placement(box, 300, random);
  REQUIRE(p.cols() == 300);
  CHECK(all_inside(box, p));
  CHECK(smallest_pair_distance(box, p) >= 1.0);
}

TEST_CASE("random_placement: same seed gives the same placement, another seed another",
          "[init][random_placement]") {
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75, .diameter = 1};
  Random a(5, 1);
  Random b(5, 1);
  Random c(6, 1);
  const Matrix3X<double> pa = granlayer::random_placement(slab, 60, a);
  const Matrix3X<double> pb = granlayer::random_placement(slab, 60, b);
  const Matrix3X<double> pc = granlayer::random_placement(slab, 60, c);
  CHECK_THAT(largest_difference(pa, pb), WithinAbs(0.0, 0));
  CHECK(a == b);  // both generators consumed the same draws
  CHECK(largest_difference(pa, pc) > 0.1);
}

TEST_CASE("random_placement: N = 0 gives an empty placement, bad options are refused",
          "[init][random_placement]") {
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75, .diameter = 1};
  Random random(1);
  CHECK(granlayer::random_placement(slab, 0, random).cols() == 0);
  CHECK_THROWS_AS(granlayer::random_placement(slab, -1, random), granlayer::ParameterError);
  CHECK_THROWS_AS(granlayer::random_placement(slab, 10, random, {.attempts_per_sphere = 0}),
                  granlayer::ParameterError);
  // Above close packing (1.1519 at H = 1.75): 12*12*1.75*1.2 = 302 spheres.
  CHECK_THROWS_AS(granlayer::random_placement(slab, 302, random), granlayer::ParameterError);
}

TEST_CASE("random_placement: insertion far above its jamming limit throws RuntimeError",
          "[init][random_placement]") {
  // rho = 1.0 in the slab (packing fraction 0.52) is below close packing (1.15) but far above
  // where random sequential insertion jams (packing fraction ~0.38 in bulk, lower in the slab), so
  // insertion must fail. L = 8: N = 1.0 * 64 * 1.75 = 112. A small number of attempts keeps it
  // fast.
  const Slab<> slab{.lx = 8, .ly = 8, .height = 1.75, .diameter = 1};
  const Index n = granlayer::number_for_density(slab, 1.0);
  REQUIRE(n == 112);
  Random random(23);
  CHECK_THROWS_AS(granlayer::random_placement(slab, n, random, {.attempts_per_sphere = 2000}),
                  granlayer::RuntimeError);
  // Periodic box at rho = 1.1 (packing fraction 0.58, below fcc's sqrt 2 = 1.414).
  const PeriodicBox<> box = granlayer::cubic_box_for_density(Index(110), 1.1);
  CHECK_THROWS_AS(granlayer::random_placement(box, 110, random, {.attempts_per_sphere = 2000}),
                  granlayer::RuntimeError);
}

TEST_CASE("lattice_placement: paper's slab at rho = 0.75, 0.80, 0.85: exact N, no overlap",
          "[init][lattice_placement]") {
  // L = 20, H = 1.75: N = rho * 700 = 525, 560, 595 (rho is exact: N / 700).
  const Slab<> slab{.lx = 20, .ly = 20, .height = 1.75, .diameter = 1};
  for (const double rho : {0.75, 0.80, 0.85}) {
    INFO("rho = " << rho);
    const Index n = granlayer::number_for_density(slab, rho);
    CHECK(n == std::llround(700 * rho));
    Random random(29, 0);
    const Matrix3X<double> p = granlayer::lattice_placement(slab, n, random);
    REQUIRE(p.cols() == n);
    CHECK_THAT(granlayer::density_of(slab, p.cols()), WithinRel(rho, 1e-14));
    CHECK(all_inside(slab, p));
    CHECK(smallest_pair_distance(slab, p) >= 1.0 - 1e-12);
  }
}

TEST_CASE("lattice_placement: the paper's L = 40 slab at rho = 0.768", "[init][lattice_placement]") {
  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75, .diameter = 1};
  Random random(30, 0);
  const Matrix3X<double> p = granlayer::lattice_placement(slab, 2150, random);
  REQUIRE(p.cols() == 2150);
  CHECK(all_inside(slab, p));
  CHECK(smallest_pair_distance(slab, p) >= 1.0 - 1e-12);
}

TEST_CASE("lattice_placement: gaps 1.5 and 2.5 and non-square boxes", "[init][lattice_placement]") {
  struct Case {
    Slab<> slab;
    double rho;
  };
  // Close packing (close_packing.hpp): 1.1547 at gap 1 (triangular monolayer), 0.943 at gap
  // 1.5 (buckled rows), above 1.2 at gap 2.5; every density here is below it.
  const Case cases[] = {
      {{.lx = 16, .ly = 16, .height = 1.0, .diameter = 1}, 0.8},   // monolayer: all z = 1/2
      {{.lx = 16, .ly = 16, .height = 1.5, .diameter = 1}, 0.8},
      {{.lx = 16, .ly = 16, .height = 1.5, .diameter = 1}, 0.85},
      {{.lx = 16, .ly = 16, .height = 2.5, .diameter = 1}, 0.8},
      {{.lx = 16, .ly = 16, .height = 2.5, .diameter = 1}, 1.0},
      {{.lx = 21, .ly = 13.5, .height = 1.75, .diameter = 1}, 0.8},
      {{.lx = 30, .ly = 30, .height = 3.5, .diameter = 2}, 0.8},
  };
  for (const Case& c : cases) {
    INFO("L = " << c.slab.lx << " x " << c.slab.ly << ", H = " << c.slab.height
                << ", sigma = " << c.slab.diameter << ", rho = " << c.rho);
    const Index n = granlayer::number_for_density(c.slab, c.rho);
    Random random(31, 0);
    const Matrix3X<double> p = granlayer::lattice_placement(c.slab, n, random);
    REQUIRE(p.cols() == n);
    // Rounding N changes rho by at most half a sphere: 0.5 sigma^3 / V.
    CHECK_THAT(granlayer::density_of(c.slab, n),
               WithinAbs(c.rho, 0.5 * std::pow(c.slab.diameter, 3) / c.slab.volume()));
    CHECK(all_inside(c.slab, p));
    CHECK(smallest_pair_distance(c.slab, p) >= c.slab.diameter * (1.0 - 1e-12));
  }
}

TEST_CASE("lattice_placement: periodic box at rho = 0.8 (packing fraction 0.42)",
          "[init][lattice_placement]") {
  for (const Index n : {Index(500), Index(864)}) {
    INFO("N = " << n);
    const PeriodicBox<> box = granlayer::cubic_box_for_density(n, 0.8);
    Random random(37, 0);
    const Matrix3X<double> p = granlayer::lattice_placement(box, n, random);
    REQUIRE(p.cols() == n);
    CHECK_THAT(granlayer::density_of(box, n), WithinRel(0.8, 1e-13));
    CHECK_THAT(granlayer::packing_fraction(0.8), WithinAbs(0.42, 0.005));
    CHECK(all_inside(box, p));
    CHECK(smallest_pair_distance(box, p) >= 1.0 - 1e-12);
  }
}

TEST_CASE("lattice_placement: same seed gives the same placement", "[init][lattice_placement]") {
  const Slab<> slab{.lx = 15, .ly = 15, .height = 1.75, .diameter = 1};
  Random a(41);
  Random b(41);
  const Matrix3X<double> pa = granlayer::lattice_placement(slab, 300, a);
  const Matrix3X<double> pb = granlayer::lattice_placement(slab, 300, b);
  CHECK_THAT(largest_difference(pa, pb), WithinAbs(0.0, 0));
  Random empty(1);
  CHECK(granlayer::lattice_placement(slab, 0, empty).cols() == 0);
}

TEST_CASE("lattice_placement: near close packing with an incommensurate box throws RuntimeError",
          "[init][lattice_placement]") {
  // rho = 1.14 at H = 1.75 is below close packing (1.1519) and even below the 2-square's 8/7,
  // but at L = 10.3 a square grid of side >= 1 holds at most 10 x 10 sites per layer, and two
  // layers (the most that fit in a 0.75-thick slab) need 212 / 2 = 106: no layered lattice fits.
  const Slab<> slab{.lx = 10.3, .ly = 10.3, .height = 1.75, .diameter = 1};
  const Index n = granlayer::number_for_density(slab, 1.14);
  REQUIRE(n == 212);
  REQUIRE(granlayer::density_of(slab, n) < granlayer::max_density(slab));
  Random random(43);
  CHECK_THROWS_AS(granlayer::lattice_placement(slab, n, random), granlayer::RuntimeError);
  // Above close packing (1.2 * 10.3^2 * 1.75 = 223 spheres) it is a parameter error instead.
  CHECK_THROWS_AS(granlayer::lattice_placement(slab, 223, random), granlayer::ParameterError);
}

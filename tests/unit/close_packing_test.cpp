// Unit tests for granlayer/geometry/close_packing.hpp.
//
// References are derived by hand (lengths in units of sigma, gap h) and, for the key structures,
// checked by building the crystal as explicit sphere centres in a periodic cell and measuring
// its density and smallest distance by brute force.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/close_packing.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using Vec3d = granlayer::Vec3<double>;
using Vec2d = granlayer::Vec2<double>;

namespace {

// A two-dimensionally periodic crystal: sphere centres in one cell spanned by a and b (in x-y),
// repeated periodically; z is bounded by the plates.
struct PeriodicCrystal {
  Vec2d a;
  Vec2d b;
  std::vector<Vec3d> centres;
};

// Smallest centre-to-centre distance over all pairs and their periodic images (brute force:
// every pair of centres in the cell, every image shift up to `reach` cells along a and b; a
// sphere and its own images count too).
double smallest_distance(const PeriodicCrystal& c, int reach = 3) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.centres.size(); ++i) {
    for (std::size_t j = 0; j < c.centres.size(); ++j) {
      for (int p = -reach; p <= reach; ++p) {
        for (int q = -reach; q <= reach; ++q) {
          if (i == j && p == 0 && q == 0) continue;
          const Vec2d shift = double(p) * c.a + double(q) * c.b;
          const Vec3d d = c.centres[j] + Vec3d(shift.x(), shift.y(), 0) - c.centres[i];
          best = std::min(best, d.norm());
        }
      }
    }
  }
  return best;
}

// rho = N sigma^3 / (A H): spheres per cell over the cell's area |a x b| times the gap.
double crystal_density(const PeriodicCrystal& c, double gap) {
  const double area = std::abs(c.a.x() * c.b.y() - c.a.y() * c.b.x());
  return double(c.centres.size()) / (area * gap);
}

// All centres lie between the plates: z in [1/2, h - 1/2].
bool inside_plates(const PeriodicCrystal& c, double gap) {
  for (const Vec3d& p : c.centres) {
    if (p.z() < 0.5 - 1e-12 || p.z() > gap - 0.5 + 1e-12) return false;
  }
  return true;
}

// The cell (a, b) repeated m x m times: a supercell, to make the brute force less trivial.
PeriodicCrystal supercell(const PeriodicCrystal& c, int m) {
  PeriodicCrystal big{double(m) * c.a, double(m) * c.b, {}};
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      const Vec2d shift = double(i) * c.a + double(j) * c.b;
      for (const Vec3d& p : c.centres) big.centres.push_back(p + Vec3d(shift.x(), shift.y(), 0));
    }
  }
  return big;
}

// Triangular monolayer (gap h >= 1): one sphere per rhombic cell of side 1 and angle 60°.
PeriodicCrystal triangular_monolayer(double gap) {
  return {Vec2d(1, 0), Vec2d(0.5, std::sqrt(3.0) / 2), {Vec3d(0, 0, gap / 2)}};
}

// Triangular bilayer: two triangular layers of side 1 on the plates, the upper one over the
// centres of the lower one's triangles (projected distance 1/sqrt 3).
PeriodicCrystal triangular_bilayer(double gap) {
  return {Vec2d(1, 0),
          Vec2d(0.5, std::sqrt(3.0) / 2),
          {Vec3d(0, 0, 0.5), Vec3d(0.5, 0.5 / std::sqrt(3.0), gap - 0.5)}};
}

// Two-layer square crystal (2-square) with side a: the upper layer over the square centres.
PeriodicCrystal square_bilayer(double side, double gap) {
  return {Vec2d(side, 0), Vec2d(0, side),
          {Vec3d(0, 0, 0.5), Vec3d(side / 2, side / 2, gap - 0.5)}};
}

// Rhombic bilayer: layers of side 1 and angle theta = 2 asin s, s = sqrt(1 - d^2), d = h - 1;
// the upper layer over the rhombus centres, whose distance to the nearer pair of vertices is
// sin(theta/2) = s, so those contacts are exactly at distance sqrt(s^2 + d^2) = 1.
PeriodicCrystal rhombic_bilayer(double gap) {
  const double d = gap - 1.0;
  const double s = std::sqrt(1.0 - d * d);
  const double theta = 2.0 * std::asin(s);
  const Vec2d a(1, 0);
  const Vec2d b(std::cos(theta), std::sin(theta));
  const Vec2d centre = (a + b) / 2;
  return {a, b, {Vec3d(0, 0, 0.5), Vec3d(centre.x(), centre.y(), gap - 0.5)}};
}

}  // namespace

TEST_CASE("Close packing: the monolayer gap h = 1 gives the triangular lattice, 2/sqrt 3",
          "[close_packing]") {
  // One layer: the densest disc packing, areal density 2/sqrt 3 (Thue), divided by h = 1.
  const granlayer::ClosePacking cp = granlayer::slab_close_packing(1.0);
  CHECK_THAT(cp.density, WithinRel(2.0 / std::sqrt(3.0), 1e-14));
  CHECK_THAT(cp.structure, StartsWith("1T"));

  // Explicit construction: 4 x 4 supercell of the triangular lattice.
  const PeriodicCrystal crystal = supercell(triangular_monolayer(1.0), 4);
  CHECK(inside_plates(crystal, 1.0));
  CHECK(smallest_distance(crystal) >= 1.0 - 1e-12);
  CHECK_THAT(smallest_distance(crystal), WithinAbs(1.0, 1e-12));  // in contact: no slack
  CHECK_THAT(crystal_density(crystal, 1.0), WithinRel(cp.density, 1e-12));
}

TEST_CASE("Close packing: at the paper's gap 1.75 the rhombic bilayer wins, rho = 1.1519",
          "[close_packing][paper]") {
  // d = 0.75, s = sqrt(1 - 0.75^2) = 0.66144, theta = 2 asin s = 82.82°, two spheres per
  // rhombus of area sin theta = 2 s d: rho = 2 / (sin theta * 1.75) = 1 / (s d * 1.75) = 1.15190.
  const double s = std::sqrt(1.0 - 0.75 * 0.75);
  const double expected = 1.0 / (s * 0.75) / 1.75;
  CHECK_THAT(expected, WithinAbs(1.1519, 0.00005));

  const granlayer::ClosePacking cp = granlayer::slab_close_packing(1.75);
  CHECK_THAT(cp.density, WithinRel(expected, 1e-13));
  CHECK_THAT(cp.structure, StartsWith("2R"));
  // It beats the two-layer square crystal, 2 spheres per unit square: 2 / 1.75 = 8/7.
  CHECK(cp.density > 8.0 / 7.0 + 0.005);

  // Explicit construction, as sphere centres in a 4 x 4 supercell of the rhombic cell.
  const PeriodicCrystal crystal = supercell(rhombic_bilayer(1.75), 4);
  REQUIRE(crystal.centres.size() == 32);
  CHECK(inside_plates(crystal, 1.75));
  CHECK(smallest_distance(crystal) >= 1.0 - 1e-12);
  CHECK_THAT(smallest_distance(crystal), WithinAbs(1.0, 1e-12));
  CHECK_THAT(crystal_density(crystal, 1.75), WithinRel(cp.density, 1e-12));
}

TEST_CASE("Close packing: the two-layer square crystal at gap 1.75 has rho = 8/7 and fits",
          "[close_packing][paper]") {
  // Square side 1 (in-layer contact), upper layer over the square centres: projected distance
  // 1/sqrt 2, 3-d distance sqrt(1/2 + 0.75^2) = 1.031 > 1. Two spheres per unit area.
  const PeriodicCrystal crystal = supercell(square_bilayer(1.0, 1.75), 4);
  CHECK(inside_plates(crystal, 1.75));
  CHECK_THAT(smallest_distance(crystal), WithinAbs(1.0, 1e-12));
  CHECK_THAT(crystal_density(crystal, 1.75), WithinRel(8.0 / 7.0, 1e-12));
  CHECK(granlayer::slab_close_packing(1.75).density >= crystal_density(crystal, 1.75));
  // Squeezing the square below side 1 makes in-layer overlaps: the crystal is tight.
  CHECK(smallest_distance(supercell(square_bilayer(0.999, 1.75), 4)) < 1.0);
}

TEST_CASE("Close packing: for gaps >= 1 + sqrt(2/3) up to about 2.18 the triangular bilayer "
          "wins, 4 / (sqrt 3 h)",
          "[close_packing]") {
  // At d = h - 1 >= sqrt(2/3) an upper triangular layer over the triangle centres (projected
  // distance 1/sqrt 3) touches nothing: sqrt(1/3 + d^2) >= 1. Areal density 2 * 2/sqrt 3. Three
  // layers of squares overtake it once 3 / (2 s^2) > 4/sqrt 3 with s^2 = 1 - ((h - 1)/2)^2, i.e.
  // for h > 2.184; the grid stops at 2.15.
  const double h0 = 1.0 + std::sqrt(2.0 / 3.0);
  for (double h = h0; h <= 2.15; h += 0.01) {
    INFO("gap = " << h);
    const granlayer::ClosePacking cp = granlayer::slab_close_packing(h);
    CHECK_THAT(cp.density, WithinRel(4.0 / (std::sqrt(3.0) * h), 1e-13));
    // For d > sqrt 3 / 2 the rhombic candidate's angle is clamped at 60°: a triangular layer
    // with the upper one over a bridge site, of exactly the same density, so the name of the
    // winner depends on rounding there. Below, the triangular bilayer wins strictly.
    if (h < 1.0 + std::sqrt(3.0) / 2 - 1e-9) {
      CHECK_THAT(cp.structure, StartsWith("2T"));
    } else {
      CHECK_THAT(cp.structure, StartsWith("2T") || StartsWith("2R"));
    }
  }
  // Explicit construction at the contact gap h0 and at h = 2.
  for (const double h : {h0, 2.0}) {
    const PeriodicCrystal crystal = supercell(triangular_bilayer(h), 4);
    INFO("gap = " << h);
    CHECK(inside_plates(crystal, h));
    CHECK(smallest_distance(crystal) >= 1.0 - 1e-12);
    CHECK_THAT(crystal_density(crystal, h), WithinRel(granlayer::slab_close_packing(h).density,
                                                      1e-12));
  }
  // At h0 the layers touch too: this is a pair of fcc (111) planes.
  CHECK_THAT(smallest_distance(supercell(triangular_bilayer(h0), 4)), WithinAbs(1.0, 1e-12));
}

TEST_CASE("Close packing: bounded above by fcc (sqrt 2) and below by the monolayer for all gaps",
          "[close_packing]") {
  // Upper bound: stacking copies of a slab packing with period H (centres of neighbouring copies
  // are >= 1 apart in z) gives a bulk packing of the same rho = N / (A H); no bulk packing beats
  // fcc (Hales), rho = sqrt 2. Lower bound: the triangular monolayer fits in any gap >= 1, so
  // rho h >= 2/sqrt 3. Monotonicity: a packing that fits gap h fits any larger gap, so the areal
  // density rho h cannot decrease with h.
  double previous_areal = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double h = 1.0 + 0.001 * i;
    const double rho = granlayer::slab_close_packing(h).density;
    INFO("gap = " << h << ", rho = " << rho);
    CHECK(rho > 0);
    CHECK(rho <= std::numbers::sqrt2);
    CHECK(rho * h >= 2.0 / std::sqrt(3.0) * (1 - 1e-14));
    CHECK(rho * h >= previous_areal * (1 - 1e-12));
    previous_areal = rho * h;
  }
  CHECK_THAT(granlayer::bulk_close_packing_density, WithinRel(std::sqrt(2.0), 1e-15));
}

TEST_CASE("Close packing: never below the explicit square and rhombic crystals that fit",
          "[close_packing]") {
  // Over gaps 1.70..1.87 the rhombic bilayer exists (theta between 60° and 90°) and is a valid
  // packing (checked by brute force here); the function's value must be at least its density.
  for (double h = 1.71; h <= 1.86; h += 0.01) {
    INFO("gap = " << h);
    const PeriodicCrystal rhombic = supercell(rhombic_bilayer(h), 3);
    CHECK(smallest_distance(rhombic) >= 1.0 - 1e-12);
    CHECK(granlayer::slab_close_packing(h).density >= crystal_density(rhombic, h) * (1 - 1e-12));
    const PeriodicCrystal square = supercell(square_bilayer(1.0, h), 3);
    CHECK(granlayer::slab_close_packing(h).density >= crystal_density(square, h) * (1 - 1e-12));
  }
}

TEST_CASE("Close packing: gaps outside (1, 10) are refused naming gap", "[close_packing]") {
  for (const double gap : {0.999, 0.0, -1.75, 10.001, 100.0,
                           std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    INFO("gap = " << gap);
    try {
      (void)granlayer::slab_close_packing(gap);
      FAIL("accepted gap " << gap);
    } catch (const granlayer::ParameterError& e) {
      CHECK(e.parameter() == "gap");
      CHECK_THAT(std::string(e.what()), Contains("'gap'"));
    }
  }
  CHECK_NOTHROW(granlayer::slab_close_packing(1.0));
  CHECK_NOTHROW(granlayer::slab_close_packing(10.0));
}

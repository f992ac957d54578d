// Unit tests for granlayer/geometry/density.hpp.
//
// Reference (docs/reference NOTES, "Geometry and density"): the density is rho = N sigma^3 / V
// with V = L^2 H in the slab (the paper prints it inverted); at H = 1.75 sigma the areal density
// N sigma^2 / L^2 is 1.75 rho and the packing fraction is eta = pi rho / 6.

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/geometry/close_packing.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granlayer::Index;
using granlayer::PeriodicBox;
using granlayer::Slab;

namespace {

void check_parameter_error(const std::function<void()>& f, const std::string& name) {
  try {
    f();
    FAIL("no ParameterError for " << name);
  } catch (const granlayer::ParameterError& e) {
    CHECK(e.parameter() == name);
    CHECK_THAT(std::string(e.what()), Contains("'" + name + "'"));
  }
}

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_value = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("Density: the paper's random-driving scene, L = 40, H = 1.75, rho = 0.768",
          "[density][paper]") {
  // N = rho L^2 H = 0.768 * 1600 * 1.75 = 2150.4, rounded to 2150 (notes: N ~ 2800 rho).
  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75, .diameter = 1};
  CHECK(granlayer::number_for_density(slab, 0.768) == 2150);
  // The density the rounded number gives: 2150 / 2800.
  CHECK_THAT(granlayer::density_of(slab, 2150), WithinRel(2150.0 / 2800.0, 1e-14));
  // N = 2800 rho to the nearest integer over the paper's range of densities.
  for (const double rho : {0.5, 0.69, 0.7, 0.75, 0.76, 0.77, 0.8, 0.85}) {
    const auto expected = static_cast<Index>(std::llround(2800.0 * rho));
    CHECK(granlayer::number_for_density(slab, rho) == expected);
  }
}

TEST_CASE("Density: the paper's vibrated scene, N = 2000, L = 44, H = 1.75 gives rho = 0.590",
          "[density][paper]") {
  // rho = 2000 / (44^2 * 1.75) = 2000 / 3388 = 0.59032...
  const Slab<> slab{.lx = 44, .ly = 44, .height = 1.75, .diameter = 1};
  const double rho = granlayer::density_of(slab, 2000);
  CHECK_THAT(rho, WithinRel(2000.0 / 3388.0, 1e-14));
  CHECK_THAT(rho, WithinAbs(0.590, 0.0005));
  CHECK(granlayer::number_for_density(slab, rho) == 2000);
}

TEST_CASE("Density: areal density is 1.75 rho and packing fraction pi rho / 6 at H = 1.75",
          "[density]") {
  const Slab<> slab{.lx = 20, .ly = 25, .height = 1.75, .diameter = 1};
  const Index n = 700;
  const double rho = granlayer::density_of(slab, n);
  const double areal = double(n) / (20.0 * 25.0);  // N sigma^2 / (Lx Ly)
  CHECK_THAT(areal, WithinRel(1.75 * rho, 1e-14));
  // eta = N (pi/6) sigma^3 / V, the volume the spheres fill over the box volume.
  const double eta = double(n) * std::numbers::pi / 6.0 / slab.volume();
  CHECK_THAT(granlayer::packing_fraction(rho), WithinRel(eta, 1e-14));
  CHECK_THAT(granlayer::packing_fraction(1.0), WithinRel(0.5235987755982988, 1e-15));
  // Kepler: fcc, rho = sqrt 2, fills pi / (3 sqrt 2) = 0.7404804897 of space.
  CHECK_THAT(granlayer::packing_fraction(granlayer::bulk_close_packing_density),
             WithinRel(0.7404804896930610, 1e-14));
}

TEST_CASE("Density: square_slab_for_density round-trips", "[density]") {
  for (const Index n : {Index(1), Index(100), Index(2000), Index(2150)}) {
    for (const double rho : {0.1, 0.59, 0.768, 1.0, 1.15}) {
      const Slab<> slab = granlayer::square_slab_for_density(n, rho);
      INFO("n = " << n << ", rho = " << rho);
      CHECK_NOTHROW(slab.validate());
      CHECK_THAT(slab.lx, WithinRel(slab.ly, 0));
      CHECK_THAT(slab.height, WithinAbs(1.75, 0));
      CHECK_THAT(slab.diameter, WithinAbs(1.0, 0));
      // L = sqrt(N / (rho H)), by hand.
      CHECK_THAT(slab.lx, WithinRel(std::sqrt(double(n) / (rho * 1.75)), 1e-14));
      CHECK_THAT(granlayer::density_of(slab, n), WithinRel(rho, 1e-14));
    }
  }
  // The paper's scene: 2150 spheres at 0.768 need L = sqrt(2150 / 1.344) = 39.996.
  const Slab<> paper = granlayer::square_slab_for_density(2150, 0.768);
  CHECK_THAT(paper.lx, WithinAbs(39.996, 0.001));
  // Another gap.
  const Slab<> thick = granlayer::square_slab_for_density(Index(400), 0.8, 2.5);
  CHECK_THAT(thick.height, WithinAbs(2.5, 0));
  CHECK_THAT(thick.lx, WithinRel(std::sqrt(400.0 / (0.8 * 2.5)), 1e-14));
}

TEST_CASE("Density: cubic_box_for_density round-trips", "[density]") {
  for (const Index n : {Index(1), Index(500), Index(4000)}) {
    for (const double rho : {0.1, 0.3, 0.8, 1.4}) {
      const PeriodicBox<> box = granlayer::cubic_box_for_density(n, rho);
      INFO("n = " << n << ", rho = " << rho);
      CHECK_NOTHROW(box.validate());
      // L = (N / rho)^(1/3) sigma, by hand.
      CHECK_THAT(box.lx, WithinRel(std::cbrt(double(n) / rho), 1e-14));
      CHECK_THAT(box.ly, WithinRel(box.lx, 0));
      CHECK_THAT(box.lz, WithinRel(box.lx, 0));
      CHECK_THAT(granlayer::density_of(box, n), WithinRel(rho, 1e-13));
    }
  }
  // 500 spheres at 0.8: L^3 = 625.
  CHECK_THAT(granlayer::cubic_box_for_density(500, 0.8).volume(), WithinRel(625.0, 1e-13));
}

TEST_CASE("Density: non-unit diameter scales as N sigma^3 / V", "[density]") {
  // sigma = 2, H = 3.5 (the paper's gap of 1.75 sigma), L = 20: V = 1400, sigma^3 = 8.
  const Slab<> slab{.lx = 20, .ly = 20, .height = 3.5, .diameter = 2};
  CHECK_THAT(granlayer::density_of(slab, 100), WithinRel(800.0 / 1400.0, 1e-14));
  // N = rho V / sigma^3 = 0.6 * 1400 / 8 = 105.
  CHECK(granlayer::number_for_density(slab, 0.6) == 105);
  // L = sqrt(N sigma^3 / (rho H)) = sqrt(105 * 8 / (0.6 * 3.5)) = 20.
  const Slab<> built = granlayer::square_slab_for_density(Index(105), 0.6, 3.5, 2.0);
  CHECK_THAT(built.lx, WithinRel(20.0, 1e-14));
  CHECK_THAT(built.diameter, WithinAbs(2.0, 0));
  // The close packing depends on H / sigma only: 1.75 here, as for sigma = 1.
  CHECK_THAT(granlayer::max_density(slab),
             WithinRel(granlayer::slab_close_packing(1.75).density, 1e-15));
  // Box: L = (N / rho)^(1/3) sigma = 5 * 2 = 10 for N = 125, rho = 1.
  const PeriodicBox<> box = granlayer::cubic_box_for_density(Index(125), 1.0, 2.0);
  CHECK_THAT(box.lx, WithinRel(10.0, 1e-14));
  CHECK_THAT(granlayer::density_of(box, 125), WithinRel(1.0, 1e-13));
  // Doubling sigma at fixed N and box multiplies rho by 8.
  const Slab<> unit{.lx = 20, .ly = 20, .height = 3.5, .diameter = 1};
  CHECK_THAT(granlayer::density_of(slab, 50), WithinRel(8 * granlayer::density_of(unit, 50), 1e-14));
}

TEST_CASE("Density: number_for_density gives at least one sphere", "[density]") {
  const Slab<> slab{.lx = 4, .ly = 4, .height = 1.75, .diameter = 1};
  CHECK(granlayer::number_for_density(slab, 1e-6) == 1);  // 2.8e-5 spheres rounds up to 1
  const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10, .diameter = 1};
  CHECK(granlayer::number_for_density(box, 0.3) == 300);
}

TEST_CASE("Density: densities above close packing or not positive are refused naming density",
          "[density]") {
  // Slab at H = 1.75: close packing is the rhombic bilayer, 1.1519 (see close_packing_test);
  // the 2-square crystal's 8/7 = 1.1429 is below it and must be allowed.
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75, .diameter = 1};
  const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10, .diameter = 1};
  CHECK_NOTHROW(granlayer::number_for_density(slab, 1.145));
  CHECK_NOTHROW(granlayer::number_for_density(slab, 1.151));
  CHECK_NOTHROW(granlayer::square_slab_for_density(Index(100), 1.15));
  CHECK_NOTHROW(granlayer::number_for_density(box, 1.414));  // fcc: sqrt 2 = 1.41421

  for (const double rho : {1.153, 1.2, 2.0, 0.0, -0.5, nan_value, inf_value}) {
    INFO("slab rho = " << rho);
    check_parameter_error([&] { (void)granlayer::number_for_density(slab, rho); }, "density");
    check_parameter_error([&] { (void)granlayer::square_slab_for_density(Index(100), rho); },
                          "density");
  }
  for (const double rho : {1.4143, 1.5, 0.0, -1.0, nan_value}) {
    INFO("box rho = " << rho);
    check_parameter_error([&] { (void)granlayer::number_for_density(box, rho); }, "density");
    check_parameter_error([&] { (void)granlayer::cubic_box_for_density(Index(100), rho); },
                          "density");
  }
  // Monolayer gap: close packing 2/sqrt 3 = 1.1547 (triangular monolayer).
  const Slab<> mono{.lx = 10, .ly = 10, .height = 1.0, .diameter = 1};
  CHECK_NOTHROW(granlayer::number_for_density(mono, 1.154));
  check_parameter_error([&] { (void)granlayer::number_for_density(mono, 1.155); }, "density");
}

TEST_CASE("Density: bad geometry and bad N are refused by name", "[density]") {
  check_parameter_error([] { (void)granlayer::square_slab_for_density(Index(0), 0.5); }, "n");
  check_parameter_error([] { (void)granlayer::square_slab_for_density(Index(-3), 0.5); }, "n");
  check_parameter_error([] { (void)granlayer::cubic_box_for_density(Index(0), 0.5); }, "n");
  check_parameter_error([] { (void)granlayer::square_slab_for_density(Index(10), 0.5, 0.9); },
                        "height");
  check_parameter_error(
      [] { (void)granlayer::square_slab_for_density(Index(10), 0.5, 1.75, -1.0); }, "diameter");
  check_parameter_error([] { (void)granlayer::cubic_box_for_density(Index(10), 0.5, 0.0); },
                        "diameter");
  const Slab<> no_box{};  // lx = ly = 0
  check_parameter_error([&] { (void)granlayer::number_for_density(no_box, 0.5); }, "lx");
}

// The compression start of mixtures: every pair apart at its own contact distance, every centre
// between the plates at its own radius, at the packing fraction asked for; a packing beyond
// jamming refused by name, with how far it came.
#include <catch2/catch.hpp>

#include <numbers>

#include "granlayer/core/error.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/init/compressed_placement.hpp"
#include "granlayer/init/sphere_sizes.hpp"

using namespace granlayer;

namespace {

// The smallest gap |r_ij| − (d_i + d_j)/2 over all pairs, by brute force (minimum image).
template <class G>
double smallest_gap(const G& geometry, const Matrix3X<double>& r, const ArrayX<double>& d) {
  double gap = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < r.cols(); ++i) {
    for (Index j = i + 1; j < r.cols(); ++j) {
      const double distance = geometry.minimum_image((r.col(i) - r.col(j)).eval()).norm();
      gap = std::min(gap, distance - 0.5 * (d[i] + d[j]));
    }
  }
  return gap;
}

double packing(const ArrayX<double>& d, double volume) {
  return std::numbers::pi / 6 * d.cube().sum() / volume;
}

}  // namespace

TEST_CASE("a binary mixture is compressed to packing fraction 0.55 without overlap",
          "[init][mixture]") {
  Random random(3);
  const SpeciesMix mix{.diameters = {0.7, 1.0}, .fractions = {0.5, 0.5}};
  const ArrayX<double> d = diameters_of(mix, species_of_spheres(mix, 400, random));
  const double side = std::cbrt(std::numbers::pi / 6 * d.cube().sum() / 0.55);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side};
  const CompressedPlacement out = compressed_placement(box, d, random);
  CHECK_THAT(packing(d, box.volume()), Catch::Matchers::WithinRel(0.55, 1e-12));
  CHECK(smallest_gap(box, out.positions, d) >= 0);
  CHECK(((out.positions.array() >= 0) && (out.positions.array() < side)).all());
}

TEST_CASE("a polydisperse layer is compressed between the plates at each sphere's own radius",
          "[init][mixture]") {
  Random random(5);
  const ArrayX<double> drawn = polydisperse_diameters(
      {.polydispersity = 0.1, .shape = SizeDistribution::normal}, 500, random);
  const ArrayX<double> d = drawn / drawn.maxCoeff();  // the largest is 1
  // The paper's slab at ρ = 0.8 in spheres of the mean diameter.
  const double height = 1.75 * d.mean();
  const double area = 500 * std::pow(d.mean(), 3) / (0.8 * height);
  const Slab<> slab{.lx = std::sqrt(area), .ly = std::sqrt(area), .height = height};
  const CompressedPlacement out = compressed_placement(slab, d, random);
  CHECK(smallest_gap(slab, out.positions, d) >= 0);
  for (Index i = 0; i < d.size(); ++i) {
    REQUIRE(out.positions(2, i) >= 0.5 * d[i]);
    REQUIRE(out.positions(2, i) <= height - 0.5 * d[i]);
  }
}

TEST_CASE("the same seed gives the same packing", "[init][mixture]") {
  const ArrayX<double> d = (ArrayX<double>(6) << 1, 0.8, 1, 0.8, 1, 0.8).finished().replicate(1, 20);
  const PeriodicBox<> box{.lx = 6, .ly = 6, .lz = 6};
  Random a(9), b(9);
  CHECK((compressed_placement(box, d, a).positions == compressed_placement(box, d, b).positions));
}

TEST_CASE("a packing beyond jamming, or a sphere wider than the gap, is refused by name",
          "[init][mixture][errors]") {
  Random random(7);
  const ArrayX<double> d = (ArrayX<double>(2) << 1.0, 0.8).finished().replicate(1, 150);
  const double side = std::cbrt(std::numbers::pi / 6 * d.cube().sum() / 0.70);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side};
  try {
    (void)compressed_placement(box, d, random, {.sweeps_per_stage = 1000});
    FAIL("a packing fraction of 0.70 was reached");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "packing_fraction");
    CHECK_THAT(error.what(), Catch::Matchers::Contains("stalled at packing fraction"));
  }
  const Slab<> thin{.lx = 10, .ly = 10, .height = 1.0};
  CHECK_THROWS_MATCHES(compressed_placement(thin, ArrayX<double>::Ones(10), random), ParameterError,
                       Catch::Matchers::Predicate<ParameterError>(
                           [](const ParameterError& e) { return e.parameter() == "diameters"; }));
}

// The number density across a slab's gap, per species: against spheres placed uniformly in
// the heights their size allows, where the profile is flat inside that range and empty
// outside, and integrates to the spheres per unit area exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/gap_profile.hpp"

using namespace granlayer;

TEST_CASE("a mixture's gap profile is flat where each size can be and empty elsewhere",
          "[gap_profile]") {
  const Slab<> slab{.lx = 10, .ly = 8, .height = 1.75};
  // Diameters 1 and 1.4: centres in [0.5, 1.25] and [0.7, 1.05].
  const double low[2] = {0.5, 0.7}, high[2] = {1.25, 1.05};
  constexpr int bins = 35;  // 0.05 wide: both ranges end on bin edges
  GapProfile profile(slab, bins, 2);
  Random random(21);
  constexpr Index n = 4000;
  constexpr int snapshots = 25;
  std::vector<int> species(n);
  for (Index i = 0; i < n; ++i) species[std::size_t(i)] = i % 4 == 0 ? 1 : 0;  // a quarter large
  Matrix3X<double> p(3, n);
  for (int s = 0; s < snapshots; ++s) {
    for (Index i = 0; i < n; ++i) {
      const int k = species[std::size_t(i)];
      p.col(i) << random.uniform(0, 10), random.uniform(0, 8), random.uniform(low[k], high[k]);
    }
    profile.add(p, species);
  }
  CHECK(profile.snapshots() == snapshots);
  const double dz = slab.height / bins;
  for (int k = 0; k < 2; ++k) {
    const double count = k == 1 ? n / 4.0 : 3.0 * n / 4.0;
    double integral = 0;
    // Inside its range: count / (area × range) per unit volume, each bin a binomial draw of
    // count × snapshots × dz/range spheres; five standard errors.
    const double flat = count / (slab.lx * slab.ly * (high[k] - low[k]));
    const double expected_per_bin = count * snapshots * dz / (high[k] - low[k]);
    for (Index b = 0; b < bins; ++b) {
      CAPTURE(k, b, profile.height_of(b));
      const double d = profile.density(k, b);
      integral += d * dz;
      const double z = profile.height_of(b);
      if (z < low[k] || z > high[k]) {
        CHECK(d == 0);
      } else {
        CHECK(std::abs(d - flat) < 5 * flat / std::sqrt(expected_per_bin));
      }
    }
    CHECK(integral == Approx(count / (slab.lx * slab.ly)).epsilon(1e-12));
  }
  profile.reset();
  CHECK(profile.density(0, 10) == 0);
}

TEST_CASE("a gap profile refuses what it cannot bin", "[gap_profile]") {
  const Slab<> slab{.lx = 10, .ly = 8, .height = 1.75};
  const auto refused = [](auto&& f) {
    try {
      f();
    } catch (const ParameterError& error) {
      return error.parameter();
    }
    return std::string();
  };
  CHECK(refused([&] { GapProfile(slab, 0); }) == "bins");
  CHECK(refused([&] { GapProfile(slab, 10, 0); }) == "species");
  GapProfile profile(slab, 10, 2);
  Matrix3X<double> p = Matrix3X<double>::Constant(3, 2, 0.8);
  CHECK(refused([&] { profile.add(p, {0}); }) == "species");
  CHECK(refused([&] { profile.add(p, {0, 2}); }) == "species");
  CHECK(refused([&] { profile.add(p, {0, 1}); }).empty());
  // Without labels every sphere is species 0; a height a rounding outside the plates counts in
  // the nearest bin.
  p(2, 1) = 1.75 + 1e-15;
  profile.add(p);
  CHECK(profile.density(0, 9) > 0);
}

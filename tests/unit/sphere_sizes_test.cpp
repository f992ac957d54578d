// Mixture sizes: species counts by largest remainders, seeded shuffles, and continuous size
// distributions whose mean, standard deviation and shape are checked against their definitions,
// with tolerances from the sampling error of the number of draws.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/init/sphere_sizes.hpp"

using namespace granlayer;

namespace {

// The parameter a ParameterError names, or "" when `f` throws none.
template <class F>
std::string refused_parameter(F&& f) {
  try {
    f();
  } catch (const ParameterError& error) {
    return error.parameter();
  }
  return "";
}

struct Moments {
  double mean, deviation, low, high;
};

Moments moments_of(const ArrayX<double>& d) {
  const double mean = d.mean();
  const double variance = (d - mean).square().sum() / double(d.size() - 1);
  return {mean, std::sqrt(variance), d.minCoeff(), d.maxCoeff()};
}

}  // namespace

TEST_CASE("species counts add up to n and follow the fractions by largest remainders",
          "[sphere_sizes]") {
  const SpeciesMix binary{.diameters = {1.0, 1.4}, .fractions = {0.5, 0.5}};
  CHECK(species_counts(binary, 2048) == std::vector<Index>{1024, 1024});
  // 7 × (0.5, 0.5) = 3.5 each: the tie goes to the first species.
  CHECK(species_counts(binary, 7) == std::vector<Index>{4, 3});
  // 10 × (0.25, 0.35, 0.4) = 2.5, 3.5, 4: the floors leave one sphere, and of the two halves
  // the first gets it (0.35 is a little under 7/20 in binary, so 3.5 is not even a tie).
  const SpeciesMix three{.diameters = {1.0, 1.2, 1.4}, .fractions = {0.25, 0.35, 0.4}};
  CHECK(species_counts(three, 10) == std::vector<Index>{3, 3, 4});
  // 0.1 + 0.2 + 0.7 is 1 + 2e-16 in doubles: still a mix, and the counts are exact.
  const SpeciesMix rounded{.diameters = {1.0, 1.1, 1.2}, .fractions = {0.1, 0.2, 0.7}};
  CHECK(species_counts(rounded, 1000) == std::vector<Index>{100, 200, 700});
  for (const Index n : {Index(0), Index(1), Index(2), Index(3), Index(999), Index(1000001)}) {
    const std::vector<Index> counts = species_counts(three, n);
    CHECK(std::accumulate(counts.begin(), counts.end(), Index(0)) == n);
    for (std::size_t k = 0; k < counts.size(); ++k) {
      // Largest remainders never miss n x_k by a whole sphere.
      CHECK(std::abs(double(counts[k]) - double(n) * three.fractions[k]) < 1.0);
    }
  }
}

TEST_CASE("species are shuffled by the seed and give their diameters", "[sphere_sizes]") {
  const SpeciesMix binary{.diameters = {1.0, 1.4}, .fractions = {0.3, 0.7}};
  Random a(5), b(5), c(6);
  const std::vector<int> first = species_of_spheres(binary, 1000, a);
  CHECK(first == species_of_spheres(binary, 1000, b));
  CHECK(first != species_of_spheres(binary, 1000, c));
  CHECK(std::count(first.begin(), first.end(), 0) == 300);
  // Mixed, not sorted: of the first 100 spheres about 30 are small (binomial: 30 ± 4.6, and a
  // sorted list would give 100).
  const auto small_in_first_100 = std::count(first.begin(), first.begin() + 100, 0);
  CHECK(std::abs(double(small_in_first_100) - 30.0) < 5 * std::sqrt(100 * 0.3 * 0.7));
  const ArrayX<double> d = diameters_of(binary, first);
  for (std::size_t i = 0; i < first.size(); ++i) CHECK(d[Index(i)] == binary.diameters[std::size_t(first[i])]);
  CHECK(refused_parameter([&] { (void)diameters_of(binary, {0, 2}); }) == "species");
}

TEST_CASE("impossible species mixes are refused by name", "[sphere_sizes]") {
  using Mix = SpeciesMix;
  CHECK(refused_parameter([] { Mix{}.validate(); }) == "diameters");
  CHECK(refused_parameter([] { Mix{{1.0, 2.0}, {1.0}}.validate(); }) == "fractions");
  CHECK(refused_parameter([] { Mix{{1.0, 0.0}, {0.5, 0.5}}.validate(); }) == "diameters");
  CHECK(refused_parameter([] { Mix{{1.0, NAN}, {0.5, 0.5}}.validate(); }) == "diameters");
  CHECK(refused_parameter([] { Mix{{1.0, 2.0}, {0.5, 0.6}}.validate(); }) == "fractions");
  CHECK(refused_parameter([] { Mix{{1.0, 2.0}, {1.0, 0.0}}.validate(); }) == "fractions");
  CHECK(refused_parameter([] { Mix{{1.0, 2.0}, {-0.5, 1.5}}.validate(); }) == "fractions");
  CHECK(refused_parameter([] { (void)species_counts(Mix{{1.0}, {1.0}}, -1); }) == "n");
  CHECK(refused_parameter([] { Mix{{1.0, 2.0}, {0.25, 0.75}}.validate(); }).empty());
}

TEST_CASE("continuous size distributions have the mean, deviation and shape they promise",
          "[sphere_sizes]") {
  constexpr Index n = 200000;
  const double root_n = std::sqrt(double(n));
  for (const double delta : {0.05, 0.2}) {
    SECTION("uniform, delta " + std::to_string(delta)) {
      Random random(11);
      const ArrayX<double> d =
          polydisperse_diameters({.polydispersity = delta, .shape = SizeDistribution::uniform}, n, random);
      const Moments m = moments_of(d);
      // Standard errors: of the mean δ/√n; of the standard deviation δ √((κ − 1)/4) / √n with
      // the flat distribution's kurtosis κ = 9/5. Five of them: a false alarm once in 10^6.
      CHECK(std::abs(m.mean - 1) < 5 * delta / root_n);
      CHECK(std::abs(m.deviation - delta) < 5 * delta * std::sqrt(0.8 / 4) / root_n);
      CHECK(m.low >= 1 - std::sqrt(3.0) * delta);
      CHECK(m.high < 1 + std::sqrt(3.0) * delta);
      // Shape: the middle half of the range holds half the spheres (binomial error).
      const double half_width = std::sqrt(3.0) * delta;
      const double inside = double((abs(d - 1) < half_width / 2).count()) / double(n);
      CHECK(std::abs(inside - 0.5) < 5 * std::sqrt(0.25 / double(n)));
    }
    SECTION("normal cut at two widths, delta " + std::to_string(delta)) {
      Random random(12);
      const ArrayX<double> d =
          polydisperse_diameters({.polydispersity = delta, .shape = SizeDistribution::normal}, n, random);
      const Moments m = moments_of(d);
      // The unit normal cut at ±2: variance m2 = 1 − 4φ(2)/Z and fourth moment m4 = 3 m2 −
      // 16φ(2)/Z with Z = erf(√2), so the kurtosis κ = m4/m2² = 2.37, written out independently
      // of the header's constant.
      const double phi2 = std::exp(-2.0) / std::sqrt(2 * std::numbers::pi);
      const double z = std::erf(std::sqrt(2.0));
      const double m2 = 1 - 4 * phi2 / z;
      const double m4 = 3 * m2 - 16 * phi2 / z;
      const double kurtosis = m4 / (m2 * m2);
      CHECK(std::abs(m.mean - 1) < 5 * delta / root_n);
      CHECK(std::abs(m.deviation - delta) < 5 * delta * std::sqrt((kurtosis - 1) / 4) / root_n);
      const double width = delta / std::sqrt(m2);
      CHECK(m.low >= 1 - 2 * width);
      CHECK(m.high <= 1 + 2 * width);
      // Shape: within one width of the mean lie P(|Z| < 1) / P(|Z| < 2) = 0.7152 of the spheres
      // (a flat distribution of the same δ would put 0.577 there).
      const double p = std::erf(1 / std::sqrt(2.0)) / z;
      const double inside = double((abs(d - 1) < width).count()) / double(n);
      CHECK(std::abs(inside - p) < 5 * std::sqrt(p * (1 - p) / double(n)));
    }
  }
  SECTION("no spread: every diameter is the mean") {
    Random random(13);
    const ArrayX<double> d = polydisperse_diameters({.polydispersity = 0}, 100, random);
    CHECK((d == 1.0).all());
  }
  SECTION("the same seed draws the same sizes") {
    Random a(3), b(3);
    const Polydispersity spread{.polydispersity = 0.1, .shape = SizeDistribution::normal};
    CHECK((polydisperse_diameters(spread, 1000, a) == polydisperse_diameters(spread, 1000, b)).all());
  }
}

TEST_CASE("a spread that would reach zero diameter is refused by name", "[sphere_sizes]") {
  Random random(1);
  const auto refused = [&](double delta, SizeDistribution shape) {
    return refused_parameter(
        [&] { (void)polydisperse_diameters({.polydispersity = delta, .shape = shape}, 10, random); });
  };
  CHECK(refused(-0.01, SizeDistribution::uniform) == "polydispersity");
  CHECK(refused(0.5, SizeDistribution::uniform) == "polydispersity");
  CHECK(refused(0.43, SizeDistribution::normal) == "polydispersity");
  CHECK(refused(NAN, SizeDistribution::normal) == "polydispersity");
  CHECK(refused(0.49, SizeDistribution::uniform).empty());
  CHECK(refused(0.42, SizeDistribution::normal).empty());
  // At the largest spreads allowed the smallest diameters stay positive.
  Random wide(2);
  CHECK(polydisperse_diameters({.polydispersity = 0.4299, .shape = SizeDistribution::normal}, 100000, wide)
            .minCoeff() > 0);
}

TEST_CASE("the packing fraction sums the spheres' volumes", "[sphere_sizes]") {
  // Monodisperse: η = π ρ / 6 for the number density ρ.
  const ArrayX<double> same = ArrayX<double>::Ones(300);
  CHECK(packing_fraction(same, 400.0) == Approx(std::numbers::pi / 6 * 300.0 / 400.0).epsilon(1e-14));
  // Two spheres of diameters 1 and 2 in a unit volume: π (1 + 8) / 6.
  ArrayX<double> two(2);
  two << 1.0, 2.0;
  CHECK(packing_fraction(two, 1.0) == Approx(1.5 * std::numbers::pi).epsilon(1e-14));
  CHECK(refused_parameter([&] { (void)packing_fraction(two, 0.0); }) == "volume");
}

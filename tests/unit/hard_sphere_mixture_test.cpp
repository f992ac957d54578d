// The BMCSL equation of state and its contact values against independent references: the
// Carnahan–Starling forms for one size, the virial theorem linking the two for any mixture,
// and the exact second virial coefficient at low density.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include "granlayer/analysis/hard_sphere_mixture.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

using namespace granlayer;

namespace {

// The number density of spheres of `mix` at packing fraction `eta`.
double density_at(const SpeciesMix& mix, double eta) {
  double volume = 0;
  for (std::size_t k = 0; k < mix.diameters.size(); ++k) {
    volume += mix.fractions[k] * std::numbers::pi / 6 * std::pow(mix.diameters[k], 3);
  }
  return eta / volume;
}

// 1 + (2π/3) ρ Σ x_i x_j d_ij³ g_ij: the pressure from the contact values (virial theorem).
double virial_compressibility(const HardSphereMixture& m) {
  double sum = 0;
  const auto& s = m.species;
  for (std::size_t i = 0; i < s.diameters.size(); ++i) {
    for (std::size_t j = 0; j < s.diameters.size(); ++j) {
      const double dij = 0.5 * (s.diameters[i] + s.diameters[j]);
      sum += s.fractions[i] * s.fractions[j] * dij * dij * dij *
             bmcsl_contact_value(m, int(i), int(j));
    }
  }
  return 1 + 2 * std::numbers::pi / 3 * m.density * sum;
}

}  // namespace

TEST_CASE("one size gives the Carnahan-Starling equation of state and contact value",
          "[hard_sphere_mixture]") {
  for (const double eta : {0.05, 0.3, 0.49}) {
    for (const double d : {1.0, 1.7}) {
      CAPTURE(eta, d);
      const SpeciesMix one{.diameters = {d}, .fractions = {1.0}};
      const HardSphereMixture m{.species = one, .density = density_at(one, eta)};
      CHECK(m.packing_fraction() == Approx(eta).epsilon(1e-14));
      const double cs = (1 + eta + eta * eta - eta * eta * eta) / std::pow(1 - eta, 3);
      CHECK(bmcsl_compressibility(m) == Approx(cs).epsilon(1e-13));
      CHECK(bmcsl_contact_value(m, 0, 0) == Approx((1 - eta / 2) / std::pow(1 - eta, 3)).epsilon(1e-13));
    }
  }
  // Two species of the same diameter are one species.
  const SpeciesMix twins{.diameters = {1.0, 1.0}, .fractions = {0.3, 0.7}};
  const SpeciesMix one{.diameters = {1.0}, .fractions = {1.0}};
  const HardSphereMixture a{.species = twins, .density = 0.6}, b{.species = one, .density = 0.6};
  CHECK(bmcsl_compressibility(a) == Approx(bmcsl_compressibility(b)).epsilon(1e-14));
}

TEST_CASE("BMCSL pressure and contact values satisfy the virial theorem for any mixture",
          "[hard_sphere_mixture]") {
  Random random(17);
  for (int trial = 0; trial < 50; ++trial) {
    const int species = 2 + int(random.below(3));
    SpeciesMix mix;
    double total = 0;
    for (int k = 0; k < species; ++k) {
      mix.diameters.push_back(random.uniform(0.3, 3.0));
      mix.fractions.push_back(random.uniform(0.05, 1.0));
      total += mix.fractions.back();
    }
    for (double& x : mix.fractions) x /= total;
    const double eta = random.uniform(0.01, 0.55);
    const HardSphereMixture m{.species = mix, .density = density_at(mix, eta)};
    CAPTURE(trial, species, eta);
    CHECK(bmcsl_compressibility(m) == Approx(virial_compressibility(m)).epsilon(1e-12));
    for (int i = 0; i < species; ++i) {
      for (int j = 0; j < species; ++j) CHECK(bmcsl_contact_value(m, i, j) == bmcsl_contact_value(m, j, i));
    }
  }
}

TEST_CASE("at low density the pressure rises by the exact second virial coefficient",
          "[hard_sphere_mixture]") {
  // βP/ρ = 1 + B2 ρ + O(ρ²), B2 = (2π/3) Σ x_i x_j d_ij³ exactly for hard spheres.
  const SpeciesMix mix{.diameters = {1.0, 1.4, 2.0}, .fractions = {0.5, 0.3, 0.2}};
  double b2 = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      const double dij = 0.5 * (mix.diameters[i] + mix.diameters[j]);
      b2 += 2 * std::numbers::pi / 3 * mix.fractions[i] * mix.fractions[j] * dij * dij * dij;
    }
  }
  const double rho = 1e-6;
  const HardSphereMixture m{.species = mix, .density = rho};
  // The next term is B3 ρ², a relative change of order ρ B3 / B2 ~ 1e-5 here.
  CHECK((bmcsl_compressibility(m) - 1) / rho == Approx(b2).epsilon(1e-4));
}

TEST_CASE("a mixture the equations cannot describe is refused by name", "[hard_sphere_mixture]") {
  const auto refused = [](const HardSphereMixture& m) {
    try {
      (void)bmcsl_compressibility(m);
    } catch (const ParameterError& error) {
      return error.parameter();
    }
    return std::string();
  };
  const SpeciesMix mix{.diameters = {1.0, 1.4}, .fractions = {0.5, 0.5}};
  CHECK(refused({.species = mix, .density = 0}) == "density");
  CHECK(refused({.species = mix, .density = density_at(mix, 1.0)}) == "packing_fraction");
  CHECK(refused({.species = {.diameters = {1.0, 1.4}, .fractions = {0.5, 0.6}}, .density = 0.5}) ==
        "fractions");
  CHECK(refused({.species = mix, .density = 0.5}).empty());
  const HardSphereMixture m{.species = mix, .density = 0.5};
  CHECK_THROWS_AS(bmcsl_contact_value(m, 0, 2), ParameterError);
}

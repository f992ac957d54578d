// The kinetic theory of granular mixtures against its own limits: one species (Haff's cooling
// rate, ζ = (1 − e²) ν/3 with ν = 4 √π n χ σ² √(T/m), and the Enskog collision rate), no energy
// exchange between elastic species at equal temperatures, two identical species at one
// temperature, and the balance the kicked steady state solves.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "granlayer/analysis/granular_mixture.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
// Built member by member: GCC 12 takes the nested designated initialisers of vectors for
// uninitialised reads (-Wmaybe-uninitialized).
GranularMixture mixture_of(std::vector<double> diameters, std::vector<double> fractions,
                           double density, std::vector<double> masses, double restitution) {
  GranularMixture g;
  g.mixture.species.diameters = std::move(diameters);
  g.mixture.species.fractions = std::move(fractions);
  g.mixture.density = density;
  g.masses = std::move(masses);
  g.restitution = restitution;
  return g;
}
}  // namespace

TEST_CASE("one species: Haff's cooling rate and the Enskog collision rate", "[analysis][mixture]") {
  for (const double e : {0.5, 0.9, 1.0}) {
    // Two labels for one species: same diameter and mass.
    const GranularMixture g = mixture_of({1.3, 1.3}, {0.4, 0.6}, 0.2, {2.0, 2.0}, e);
    const double t = 0.7;
    const double chi = bmcsl_contact_value(g.mixture, 0, 0);
    const double nu = 4 * std::sqrt(std::numbers::pi) * 0.2 * chi * 1.3 * 1.3 * std::sqrt(t / 2.0);
    CHECK_THAT(cooling_rate(g, 0, {t, t}), WithinAbs((1 - e * e) * nu / 3, 1e-14));
    CHECK_THAT(cooling_rate(g, 1, {t, t}), WithinAbs((1 - e * e) * nu / 3, 1e-14));
    CHECK_THAT(collision_rate(g, {t, t}), WithinRel(0.2 * nu / 2, 1e-13));
    if (e < 1) CHECK_THAT(kicked_temperature_ratio(g), WithinRel(1.0, 1e-9));
  }
}

TEST_CASE("elastic unequal species exchange no energy at equal temperatures, and do otherwise",
          "[analysis][mixture]") {
  const GranularMixture g = mixture_of({1.0, 1.4}, {0.5, 0.5}, 0.1, {1.0, 2.744}, 1.0);
  CHECK_THAT(cooling_rate(g, 0, {1.0, 1.0}), WithinAbs(0.0, 1e-14));
  CHECK_THAT(cooling_rate(g, 1, {1.0, 1.0}), WithinAbs(0.0, 1e-14));
  // The hotter species loses what the colder gains (per unit volume: n_i T_i ζ_i cancel).
  const double hot = 0.5 * 2.0 * cooling_rate(g, 0, {2.0, 1.0});
  const double cold = 0.5 * 1.0 * cooling_rate(g, 1, {2.0, 1.0});
  CHECK(hot > 0);
  CHECK_THAT(hot + cold, WithinAbs(0.0, 1e-13));
}

TEST_CASE("the kicked steady state balances each species' input and loss", "[analysis][mixture]") {
  const GranularMixture g = mixture_of({1.0, 1.4}, {0.3, 0.7}, 0.05, {1.0, 3.0}, 0.8);
  const double kick = 0.2;
  const std::vector<double> t = kicked_temperatures(g, kick);
  const double collisions = collision_rate(g, t);
  for (int i = 0; i < 2; ++i) {
    double share = 0;  // 6 k² Σ_b x_b μ_ab²/m_a, twice (either sphere of the kicked pair)
    for (int b = 0; b < 2; ++b) {
      const double mu = g.masses[i] * g.masses[b] / (g.masses[i] + g.masses[b]);
      share += g.mixture.species.fractions[b] * mu * mu;
    }
    const double input = collisions * 12 * kick * kick * g.mixture.species.fractions[i] * share /
                         g.masses[i];
    const double loss = 1.5 * g.mixture.density * g.mixture.species.fractions[i] * t[i] *
                        cooling_rate(g, i, t);
    CHECK_THAT(input, WithinRel(loss, 1e-9));
  }
  GranularMixture one_mass = g;
  one_mass.masses = {1.0};
  CHECK_THROWS_AS(kicked_temperature_ratio(one_mass), ParameterError);
}

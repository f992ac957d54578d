#pragma once
/// \file
/// Kinetic theory of a homogeneous granular mixture of smooth inelastic hard spheres, the
/// reference for non-equipartition: each species' cooling rate, the collision rate, and the
/// ratio of the temperatures a binary mixture driven by the event-driven engine's pair kicks
/// settles at.
///
/// Cooling rates (Garzó & Dufty, Phys. Rev. E 60, 5706 (1999), in the Maxwellian approximation:
/// each species' velocities Gaussian at its own temperature T_i; the Enskog pair correlation at
/// contact χ_ij from BMCSL, analysis/hard_sphere_mixture.hpp):
///
///     ζ_i = Σ_j (8/3) √(2π) n_j χ_ij σ_ij² μ_ji (1 + e) (T_i/m_i + T_j/m_j)^½
///                 × [1 − (μ_ji/2) (1 + e) (1 + m_i T_j / (m_j T_i))],   μ_ji = m_j/(m_i + m_j),
///
/// so that collisions change T_i at −ζ_i T_i. Collisions between species i ≠ j happen at
/// 2√(2π) n_i n_j χ_ij σ_ij² (T_i/m_i + T_j/m_j)^½ per unit volume and time (half that for
/// i = j). Unequal species cool at unequal rates, so even a mixture of equal restitutions keeps
/// unequal temperatures (Barrat & Trizac, Granular Matter 4, 57 (2002), for driven mixtures).
///
/// Pair kicks (forcing/random_kicks.hpp's GlobalKick, one kick per collision): two spheres drawn
/// at random share an impulse, each taking 2μ_ab/m of a velocity kick of variance k² per
/// component, which puts 6 μ_ab² k²/m_a into sphere a on average. In the steady state each
/// species' input balances its collisional loss, (3/2) n_i T_i ζ_i; the ratio of the two
/// balances does not depend on k, and fixes T_0/T_1.

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/analysis/hard_sphere_mixture.hpp"
#include "granlayer/core/error.hpp"

namespace granlayer {

/// A homogeneous granular mixture: the hard-sphere mixture, each species' mass and the
/// restitution of every pair.
struct GranularMixture {
  HardSphereMixture mixture;   ///< diameters, number fractions, number density
  std::vector<double> masses;  ///< one per species, > 0
  double restitution = 1;      ///< e of every pair, (0, 1]

  /// Throws ParameterError naming the first part out of range (as HardSphereMixture::validate,
  /// and "masses", "restitution").
  void validate() const {
    mixture.validate();
    if (masses.size() != mixture.species.diameters.size()) {
      throw ParameterError("masses", "granlayer: 'masses' has " + std::to_string(masses.size()) +
                                         " entries; it needs one per species (" +
                                         std::to_string(mixture.species.diameters.size()) + ")");
    }
    for (const double m : masses) require_positive("masses", m);
    require_in_range("restitution", restitution, 0.0, 1.0, "(0, 1]");
    require_positive("restitution", restitution);
  }
};

namespace detail {
inline void require_temperatures(const GranularMixture& g, const std::vector<double>& t) {
  g.validate();
  if (t.size() != g.masses.size()) {
    throw ParameterError("temperatures", "granlayer: 'temperatures' needs one per species");
  }
  for (const double x : t) require_positive("temperatures", x);
}
}  // namespace detail

/// ζ_i of species `i` at species temperatures `temperatures` (file comment). Throws
/// ParameterError for an invalid mixture or temperatures that are not one positive value per
/// species.
[[nodiscard]] inline double cooling_rate(const GranularMixture& g, int i,
                                         const std::vector<double>& temperatures) {
  detail::require_temperatures(g, temperatures);
  const auto& d = g.mixture.species.diameters;
  const auto& x = g.mixture.species.fractions;
  require_in_range("species", i, 0, int(d.size()) - 1, "[0, species − 1]");
  const auto a = std::size_t(i);
  const double e = g.restitution;
  double rate = 0;
  for (std::size_t b = 0; b < d.size(); ++b) {
    const double contact = 0.5 * (d[a] + d[b]);
    const double share = g.masses[b] / (g.masses[a] + g.masses[b]);  // μ_ji
    const double speed = std::sqrt(temperatures[a] / g.masses[a] + temperatures[b] / g.masses[b]);
    const double ratio = g.masses[a] * temperatures[b] / (g.masses[b] * temperatures[a]);
    rate += 8.0 / 3.0 * std::sqrt(2 * std::numbers::pi) * g.mixture.density * x[b] *
            bmcsl_contact_value(g.mixture, i, int(b)) * contact * contact * share * (1 + e) *
            speed * (1 - 0.5 * share * (1 + e) * (1 + ratio));
  }
  return rate;
}

/// Collisions per unit volume and time of all pairs (file comment).
[[nodiscard]] inline double collision_rate(const GranularMixture& g,
                                           const std::vector<double>& temperatures) {
  detail::require_temperatures(g, temperatures);
  const auto& d = g.mixture.species.diameters;
  const auto& x = g.mixture.species.fractions;
  const double n = g.mixture.density;
  double rate = 0;
  for (std::size_t a = 0; a < d.size(); ++a) {
    for (std::size_t b = a; b < d.size(); ++b) {
      const double contact = 0.5 * (d[a] + d[b]);
      const double speed = std::sqrt(temperatures[a] / g.masses[a] + temperatures[b] / g.masses[b]);
      rate += (a == b ? 0.5 : 1.0) * 2 * std::sqrt(2 * std::numbers::pi) * n * x[a] * n * x[b] *
              bmcsl_contact_value(g.mixture, int(a), int(b)) * contact * contact * speed;
    }
  }
  return rate;
}

namespace detail {
// The energy pair kicks put into species a per kick, over 12 k² (file comment).
inline double kick_input(const GranularMixture& g, std::size_t a) {
  const auto& x = g.mixture.species.fractions;
  double sum = 0;
  for (std::size_t b = 0; b < g.masses.size(); ++b) {
    const double mu = g.masses[a] * g.masses[b] / (g.masses[a] + g.masses[b]);
    sum += x[b] * mu * mu;
  }
  return x[a] * sum / g.masses[a];
}
inline void require_binary(const GranularMixture& g) {
  g.validate();
  if (g.masses.size() != 2) {
    throw ParameterError("species", "granlayer: the kicked steady state is solved for two species");
  }
}
}  // namespace detail

/// T_0/T_1 of a binary mixture driven by pair kicks (file comment), found by bisection on the
/// branch where both species lose energy in collisions. Throws ParameterError naming "species"
/// for a mixture of other than two species, and as GranularMixture::validate.
[[nodiscard]] inline double kicked_temperature_ratio(const GranularMixture& g) {
  detail::require_binary(g);
  const auto& x = g.mixture.species.fractions;
  const auto input = [&](std::size_t a) { return detail::kick_input(g, a); };
  const double wanted = input(0) / input(1);
  // Loss of species 0 over loss of species 1 at T_0/T_1 = r, less the inputs' ratio: it rises
  // from below zero to above it between the temperatures where either species' loss vanishes.
  const auto balance = [&](double r) {
    const std::vector<double> t{r, 1.0};
    return x[0] * r * cooling_rate(g, 0, t) / (x[1] * cooling_rate(g, 1, t)) - wanted;
  };
  const auto losing = [&](double r) {
    const std::vector<double> t{r, 1.0};
    return cooling_rate(g, 0, t) > 0 && cooling_rate(g, 1, t) > 0;
  };
  // At equal temperatures both lose; widen from there while both still do.
  double low = 1, high = 1;
  while (balance(low) > 0 && losing(low / 1.05) && low > 1e-6) low /= 1.05;
  while (balance(high) < 0 && losing(high * 1.05) && high < 1e6) high *= 1.05;
  if (!(balance(low) <= 0 && balance(high) >= 0)) {
    throw RuntimeError("granlayer: kicked_temperature_ratio found no steady state");
  }
  for (int step = 0; step < 200; ++step) {
    const double middle = 0.5 * (low + high);
    (balance(middle) < 0 ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

/// The temperatures {T_0, T_1} of a binary mixture driven by one pair kick per collision of
/// standard deviation `kick` per component: species 1's balance,
/// 12 k² input_1 R = (3/2) n_1 T_1 ζ_1, with the ratio above (R, ζ ∝ √T fix the scale).
[[nodiscard]] inline std::vector<double> kicked_temperatures(const GranularMixture& g, double kick) {
  detail::require_binary(g);
  require_positive("kick", kick);
  const double r = kicked_temperature_ratio(g);
  const std::vector<double> unit{r, 1.0};
  const double n1 = g.mixture.density * g.mixture.species.fractions[1];
  const double t1 = 8 * kick * kick * detail::kick_input(g, 1) * collision_rate(g, unit) /
                    (n1 * cooling_rate(g, 1, unit));
  return {r * t1, t1};
}

}  // namespace granlayer

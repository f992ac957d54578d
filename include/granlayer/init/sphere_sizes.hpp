#pragma once
/// \file
/// The sizes of a mixture's spheres: discrete species (diameters and number fractions) or a
/// continuous size distribution (a relative standard deviation and a shape), drawn from the
/// seeded generator, and the packing fraction they fill.
///
/// Diameters come in the caller's unit: species in whatever unit their diameters are given,
/// continuous distributions in units of the mean diameter. Every draw goes through `Random`,
/// so a seed gives the same sizes on every platform.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/species_labels.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// Discrete species: one diameter and one number fraction per species.
struct SpeciesMix {
  std::vector<double> diameters;  ///< > 0 and finite, one per species
  std::vector<double> fractions;  ///< in (0, 1], summing to 1 (to 1e-9)

  /// Throws ParameterError naming "diameters" or "fractions" for an empty mix, lists of
  /// different lengths, a diameter that is not positive and finite, a fraction outside (0, 1]
  /// or fractions that do not sum to 1.
  void validate() const {
    if (diameters.empty()) {
      throw ParameterError("diameters", "granlayer: parameter 'diameters' is empty; allowed: one "
                                        "diameter per species, at least one");
    }
    if (fractions.size() != diameters.size()) {
      throw ParameterError("fractions", "granlayer: parameter 'fractions' has " +
                                            std::to_string(fractions.size()) +
                                            " values; allowed: one per diameter (" +
                                            std::to_string(diameters.size()) + ")");
    }
    double sum = 0;
    for (std::size_t k = 0; k < diameters.size(); ++k) {
      require_positive("diameters", diameters[k]);
      require_in_range("fractions", fractions[k], std::nextafter(0.0, 1.0), 1.0, "(0, 1]");
      sum += fractions[k];
    }
    if (!(std::abs(sum - 1) <= 1e-9)) {
      throw ParameterError("fractions", "granlayer: parameter 'fractions' sums to " +
                                            detail::format_value(sum) +
                                            "; allowed: fractions summing to 1");
    }
  }
};

/// How many of `n` spheres each species of `mix` gets: n x_k (the fractions scaled to sum to
/// exactly 1) rounded so that the counts sum to n, by largest remainders (a tie goes to the
/// earlier species). Throws as SpeciesMix::validate, and ParameterError naming "n" for n < 0.
[[nodiscard]] inline std::vector<Index> species_counts(const SpeciesMix& mix, Index n) {
  mix.validate();
  require_in_range<Index>("n", n, 0, std::numeric_limits<Index>::max(), "[0, inf)");
  const std::size_t species = mix.diameters.size();
  double sum = 0;
  for (const double x : mix.fractions) sum += x;
  std::vector<Index> counts(species);
  std::vector<double> remainders(species);
  Index assigned = 0;
  for (std::size_t k = 0; k < species; ++k) {
    const double exact = double(n) * (mix.fractions[k] / sum);
    counts[k] = Index(std::floor(exact));
    remainders[k] = exact - double(counts[k]);
    assigned += counts[k];
  }
  std::vector<std::size_t> order(species);
  for (std::size_t k = 0; k < species; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return remainders[a] > remainders[b];
  });
  // The floors fall short by fewer than `species` spheres (rounding of the products aside):
  // the ones left go to the largest remainders, and any excess comes off the largest count.
  for (std::size_t k = 0; assigned < n; k = (k + 1) % species, ++assigned) ++counts[order[k]];
  while (assigned > n) {
    --*std::max_element(counts.begin(), counts.end());
    --assigned;
  }
  return counts;
}

/// The species of each of `n` spheres (0 … species − 1): species_counts of each, in an order
/// shuffled by `random`, so that spheres placed in order come out mixed.
[[nodiscard]] inline std::vector<int> species_of_spheres(const SpeciesMix& mix, Index n,
                                                         Random& random) {
  const std::vector<Index> counts = species_counts(mix, n);
  std::vector<int> species;
  species.reserve(std::size_t(n));
  for (std::size_t k = 0; k < counts.size(); ++k) species.insert(species.end(), std::size_t(counts[k]), int(k));
  // Fisher–Yates with the library's own bounded draws: std::shuffle's order is not fixed by the
  // standard, and the sizes must repeat on every platform.
  for (std::size_t i = species.size(); i > 1; --i) {
    std::swap(species[i - 1], species[std::size_t(random.below(i))]);
  }
  return species;
}

/// The diameter of every sphere from its species. Throws ParameterError naming "species" for a
/// label outside the mix.
[[nodiscard]] inline ArrayX<double> diameters_of(const SpeciesMix& mix,
                                                 const std::vector<int>& species) {
  mix.validate();
  require_species_labels(species, mix.diameters.size());
  ArrayX<double> d(Index(species.size()));
  for (std::size_t i = 0; i < species.size(); ++i) d[Index(i)] = mix.diameters[std::size_t(species[i])];
  return d;
}

/// The shape of a continuous size distribution.
enum class SizeDistribution {
  uniform,  ///< flat on [1 − √3 δ, 1 + √3 δ]
  normal,   ///< a normal cut at ±2 of its own standard deviations
};

/// A continuous size distribution: mean diameter 1, relative standard deviation δ.
struct Polydispersity {
  /// δ, the standard deviation of the diameters over their mean, of the distribution as drawn
  /// (for the cut normal, after the cut): [0, 0.5) uniform, [0, 0.43) normal, so that no
  /// diameter comes near zero.
  double polydispersity = 0;
  SizeDistribution shape = SizeDistribution::uniform;

  /// The cut normal's own standard deviation s per unit δ: cutting a normal at ±2s leaves a
  /// standard deviation of s √(1 − 4φ(2)/erf(√2)) = 0.8796 s (φ the unit normal density), so
  /// s = δ / 0.8796 gives the δ asked for.
  [[nodiscard]] static double normal_width_per_deviation() {
    const double density_at_2 = std::exp(-2.0) / std::sqrt(2 * std::numbers::pi);
    return 1 / std::sqrt(1 - 4 * density_at_2 / std::erf(std::numbers::sqrt2));
  }
  /// Largest δ allowed for `shape` (exclusive): the smallest diameter stays above 1 − √3 δ ≥
  /// 0.134 (uniform) or 1 − 2s ≥ 0.022 (normal).
  [[nodiscard]] static double largest(SizeDistribution shape) {
    return shape == SizeDistribution::uniform ? 0.5 : 0.43;
  }

  /// The largest diameter a draw can give, in units of the mean: 1 + √3 δ (uniform), 1 + 2s
  /// (normal, cut at ±2 s).
  [[nodiscard]] double largest_diameter() const {
    return 1 + polydispersity * (shape == SizeDistribution::uniform
                                     ? std::sqrt(3.0)
                                     : 2 * normal_width_per_deviation());
  }

  /// Throws ParameterError naming "polydispersity" for δ outside its range.
  void validate() const {
    const bool uniform = shape == SizeDistribution::uniform;
    require_in_range("polydispersity", polydispersity, 0.0,
                     std::nextafter(largest(shape), 0.0),
                     uniform ? "[0, 0.5) for a uniform size distribution"
                             : "[0, 0.43) for a normal size distribution");
  }
};

/// Diameters of `n` spheres drawn from `spread`, in units of the mean diameter. Throws as
/// Polydispersity::validate, and ParameterError naming "n" for n < 0.
[[nodiscard]] inline ArrayX<double> polydisperse_diameters(const Polydispersity& spread, Index n,
                                                           Random& random) {
  spread.validate();
  require_in_range<Index>("n", n, 0, std::numeric_limits<Index>::max(), "[0, inf)");
  ArrayX<double> d(n);
  const double delta = spread.polydispersity;
  if (spread.shape == SizeDistribution::uniform) {
    const double half_width = std::sqrt(3.0) * delta;
    for (Index i = 0; i < n; ++i) d[i] = random.uniform(1 - half_width, 1 + half_width);
  } else {
    const double s = delta * Polydispersity::normal_width_per_deviation();
    for (Index i = 0; i < n; ++i) {
      double z = 0;
      do {
        z = random.normal();
      } while (std::abs(z) > 2);  // the cut: 95.4 % of draws pass
      d[i] = 1 + s * z;
    }
  }
  return d;
}

/// The packing fraction η = Σ π d³/6 / `volume` of spheres of diameters `d`. Throws
/// ParameterError naming "volume" unless it is positive and finite.
[[nodiscard]] inline double packing_fraction(const ArrayX<double>& d, double volume) {
  require_positive("volume", volume);
  return std::numbers::pi / 6 * d.cube().sum() / volume;
}

}  // namespace granlayer

#pragma once
// Mixtures in the hard-sphere runners: the scene's sizes (species, or a continuous
// polydispersity), the spheres' diameters and masses drawn from them, the checks of the flags,
// and what a run reports per species.
//
// Units. Species diameters are given in units of the first species' (--diameters 1,1.4), a
// polydisperse layer's in units of its mean; lengths (--l, --height) and the number density
// (--density) are in that unit, and masses in the mass of a sphere of it: d³ by default, or
// --masses per species, in units of the first species' mass. --packing-fraction η =
// Σ π d_i³/6 / V replaces --density. The temperatures are the mass-weighted ones,
// m ⟨|v − V|²⟩/3 in the frame of the mixture's centre of mass, the mixture's the mean over its
// spheres, each species' over its own (granular mixtures break equipartition: they differ).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>
#include <granlayer/core/random.hpp>
#include <granlayer/core/types.hpp>
#include <granlayer/init/sphere_sizes.hpp>
#include <granlayer/observe/temperature.hpp>

namespace granlayer::programs {

/// The flags of a mixture; a scene without --diameters or --polydispersity is of one size.
struct MixtureScene {
  std::vector<double> diameters;  // per species, as given (normalised by the first)
  std::vector<double> fractions;  // number fractions, summing to 1
  std::vector<double> masses;     // per species, as given; empty: d³
  std::optional<double> polydispersity;  // δ, the relative standard deviation
  std::string size_distribution = "uniform";
  std::optional<double> packing_fraction;

  [[nodiscard]] bool active() const { return !diameters.empty() || polydispersity.has_value(); }
  [[nodiscard]] bool species() const { return !diameters.empty(); }
  /// The continuous spread (polydispersity given).
  [[nodiscard]] Polydispersity polydispersity_spread() const {
    return {.polydispersity = *polydispersity,
            .shape = size_distribution == "normal" ? SizeDistribution::normal
                                                   : SizeDistribution::uniform};
  }
  /// The species in units of the first.
  [[nodiscard]] SpeciesMix species_mix() const {
    SpeciesMix mix{.diameters = diameters, .fractions = fractions};
    for (double& d : mix.diameters) d /= diameters.front();
    return mix;
  }
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(diameters, fractions, masses, polydispersity, size_distribution, packing_fraction);
  }
};

/// The values --size-distribution takes.
inline const std::vector<std::string> size_distribution_names = {"uniform", "normal"};

/// Every sphere's diameter, mass and species, drawn from the scene's seed (its own stream, so
/// that the draw does not shift the positions' and velocities' draws).
struct MixtureSizes {
  ArrayX<double> diameters, masses;
  std::vector<int> species;                // per sphere (a polydisperse layer: all 0)
  std::vector<double> species_diameters;   // per species (polydisperse: the mean, 1)
  std::vector<Index> counts;               // spheres per species
  [[nodiscard]] double largest() const { return diameters.maxCoeff(); }
  [[nodiscard]] double mean_cube() const { return diameters.cube().mean(); }
};

inline MixtureSizes mixture_sizes(const MixtureScene& mix, Index n, std::uint64_t seed) {
  // A stream of its own: "sizes" in ASCII.
  Random random(seed ^ 0x73697a6573ULL);
  MixtureSizes out;
  if (mix.species()) {
    const SpeciesMix species = mix.species_mix();
    out.species = species_of_spheres(species, n, random);
    out.counts = species_counts(species, n);
    out.diameters = diameters_of(species, out.species);
    out.species_diameters = species.diameters;
    if (mix.masses.empty()) {
      out.masses = out.diameters.cube();
    } else {
      out.masses.resize(n);
      for (Index i = 0; i < n; ++i) {
        out.masses[i] = mix.masses[std::size_t(out.species[std::size_t(i)])] / mix.masses.front();
      }
    }
  } else {
    out.diameters = polydisperse_diameters(mix.polydispersity_spread(), n, random);
    out.masses = out.diameters.cube();
    out.species.assign(std::size_t(n), 0);
    out.species_diameters = {1.0};
    out.counts = {n};
  }
  return out;
}

/// ⟨d³⟩ of the mixture's spheres before they are drawn (for the density of --packing-fraction
/// with --l, where N follows from it): Σ x_k d_k³ for species, 1 + 3δ² for a polydisperse layer
/// (a distribution symmetric about the mean 1).
inline double expected_mean_cube(const MixtureScene& mix) {
  if (!mix.species()) return 1 + 3 * *mix.polydispersity * *mix.polydispersity;
  const SpeciesMix species = mix.species_mix();
  double sum = 0;
  for (std::size_t k = 0; k < species.diameters.size(); ++k) {
    sum += species.fractions[k] * std::pow(species.diameters[k], 3);
  }
  return sum;
}

/// The largest diameter the mixture's spheres can have: its largest species', or the bound of
/// a polydisperse layer's distribution (before it is drawn). 1 for one size.
inline double largest_possible_diameter(const MixtureScene& mix) {
  if (mix.species()) {
    const SpeciesMix species = mix.species_mix();
    return *std::max_element(species.diameters.begin(), species.diameters.end());
  }
  if (!mix.polydispersity) return 1;
  return mix.polydispersity_spread().largest_diameter();
}

/// Contradictory or impossible mixture flags, refused by name before anything runs.
inline void check_mixture(const MixtureScene& mix, bool slab, double height, bool vibrated,
                          const std::string& neighbors) {
  if (!mix.active()) {
    const char* flag = !mix.fractions.empty() ? "fractions"
                       : !mix.masses.empty()  ? "masses"
                       : mix.size_distribution != "uniform" ? "size-distribution"
                       : mix.packing_fraction ? "packing-fraction"
                                              : nullptr;
    if (flag != nullptr) {
      throw ParameterError(flag, std::string("--") + flag +
                                     " describes a mixture; allowed only with --diameters (and "
                                     "--fractions) or --polydispersity");
    }
    return;
  }
  if (mix.species() && mix.polydispersity) {
    throw ParameterError("polydispersity", "give --diameters with --fractions (species) or "
                                           "--polydispersity (a continuous spread), not both");
  }
  if (mix.species()) {
    if (mix.fractions.size() != mix.diameters.size()) {
      throw ParameterError("fractions", "--fractions has " + std::to_string(mix.fractions.size()) +
                                            " values; it needs one per --diameters value (" +
                                            std::to_string(mix.diameters.size()) + ")");
    }
    if (mix.size_distribution != "uniform") {
      throw ParameterError("size-distribution", "--size-distribution is the shape of "
                                                "--polydispersity; species have none");
    }
    if (!(mix.diameters.front() > 0)) {
      throw ParameterError("diameters", "--diameters: every value must be > 0");
    }
    mix.species_mix().validate();
    if (!mix.masses.empty()) {
      if (mix.masses.size() != mix.diameters.size()) {
        throw ParameterError("masses", "--masses has " + std::to_string(mix.masses.size()) +
                                           " values; it needs one per --diameters value (" +
                                           std::to_string(mix.diameters.size()) + ")");
      }
      for (const double m : mix.masses) {
        if (!(m > 0 && std::isfinite(m))) {
          throw ParameterError("masses", "--masses: every value must be positive and finite");
        }
      }
    }
  } else {
    if (!mix.masses.empty()) {
      throw ParameterError("masses", "--masses are per species; a polydisperse layer's masses "
                                     "are d³");
    }
    mix.polydispersity_spread().validate();
  }
  if (vibrated) {
    throw ParameterError("forcing", "--forcing vibrated takes spheres of one size; mixtures run "
                                    "with --forcing none, global-kick, local-kick or hot-wall");
  }
  if (neighbors != "list") {
    throw ParameterError("neighbors", "mixtures run with --neighbors list (the shell lists, "
                                      "ranged by the largest diameter)");
  }
  if (slab) {
    const double largest = largest_possible_diameter(mix);
    if (!(largest < height)) {
      throw ParameterError("diameters", "the largest diameter, " + detail::format_value(largest) +
                                            " (in units of the first species', or of the mean), "
                                            "does not fit the gap --height " +
                                            detail::format_value(height) +
                                            "; allowed: below it");
    }
  }
  if (mix.packing_fraction && !(*mix.packing_fraction > 0 && *mix.packing_fraction < 0.7405)) {
    throw ParameterError("packing-fraction", "--packing-fraction " +
                                                 detail::format_value(*mix.packing_fraction) +
                                                 ": allowed (0, 0.7405) (close packing)");
  }
}

/// The mixture's temperature: Σ_k (N_k/N) T_k of its species' (sphere_mass_temperatures).
inline Temperature mixture_temperature(const std::vector<Temperature>& species,
                                       const MixtureSizes& sizes) {
  Temperature t;
  const double n = double(sizes.diameters.size());
  for (std::size_t k = 0; k < species.size(); ++k) {
    if (sizes.counts[k] == 0) continue;  // its temperature is NaN
    const double share = double(sizes.counts[k]) / n;
    t.total += share * species[k].total;
    t.horizontal += share * species[k].horizontal;
    t.vertical += share * species[k].vertical;
  }
  return t;
}

/// What a run reports of one species.
struct SpeciesResult {
  double diameter = 0;  // in units of the first species' (a polydisperse layer: the mean)
  double mass = 0;      // a sphere's, in the first species' mass (polydisperse: the mean)
  Index count = 0;
  Temperature temperature;  // at the end, mass-weighted (see the file comment)
  // The species' part of the global Ψ8 at the end: the projection of Σ_{i in k} ψ8_i / N on
  // the global order's phase, so that the parts add up to the global |Ψ8| of that snapshot.
  double psi8_share = 0;
};

/// Every species' result from the end state: velocities, the spheres' own ψ8_i and the sizes.
inline std::vector<SpeciesResult> species_results(const Matrix3X<double>& velocities,
                                                  const std::vector<std::complex<double>>& psi8,
                                                  const MixtureSizes& sizes) {
  const std::size_t kinds = sizes.species_diameters.size();
  std::vector<SpeciesResult> out(kinds);
  std::vector<std::complex<double>> sums(kinds, 0.0);
  std::complex<double> total = 0.0;
  const Index n = velocities.cols();
  std::vector<double> mass_sums(kinds, 0.0);
  const std::vector<Temperature> temperatures =
      sphere_mass_temperatures(velocities, sizes.species, sizes.masses, kinds);
  for (Index i = 0; i < n; ++i) {
    const auto k = std::size_t(sizes.species[std::size_t(i)]);
    mass_sums[k] += sizes.masses[i];
    if (!psi8.empty()) {
      sums[k] += psi8[std::size_t(i)];
      total += psi8[std::size_t(i)];
    }
  }
  const std::complex<double> phase =
      std::abs(total) > 0 ? total / std::abs(total) : std::complex<double>(1.0);
  for (std::size_t k = 0; k < kinds; ++k) {
    out[k].diameter = sizes.species_diameters[k];
    out[k].count = sizes.counts[k];
    out[k].mass = out[k].count > 0 ? mass_sums[k] / double(out[k].count) : 0.0;
    // An empty species reports zeros rather than the NaN JSON cannot hold.
    if (out[k].count > 0) out[k].temperature = temperatures[k];
    out[k].psi8_share = n > 0 ? std::real(sums[k] * std::conj(phase)) / double(n) : 0.0;
  }
  return out;
}

}  // namespace granlayer::programs

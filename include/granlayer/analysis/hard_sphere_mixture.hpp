#pragma once
/// \file
/// The equation of state of a bulk mixture of hard spheres and its contact values, the
/// reference a simulated mixture is checked against: Boublík–Mansoori–Carnahan–Starling–Leland
/// (BMCSL) for the pressure, Boublík–Grundke–Henderson–Lee–Levesque for the pair distribution
/// at contact. For one size both become Carnahan–Starling.
///
/// With ρ the number density, x_k the number fractions and d_k the diameters,
/// ξ_n = (π/6) ρ Σ_k x_k d_k^n (ξ_3 = η, the packing fraction):
///
///     βP/ρ = 1/(1 − ξ3) + 3 ξ1 ξ2 / (ξ0 (1 − ξ3)²) + ξ2³ (3 − ξ3) / (ξ0 (1 − ξ3)³)
///     g_ij = 1/(1 − ξ3) + 3 ξ2 a_ij / (1 − ξ3)² + 2 ξ2² a_ij² / (1 − ξ3)³,  a_ij = d_i d_j / (d_i + d_j)
///
/// The two are consistent through the virial theorem, βP/ρ = 1 + (2π/3) ρ Σ x_i x_j d_ij³ g_ij
/// with d_ij = (d_i + d_j)/2, as tests/unit/hard_sphere_mixture_test.cpp checks.

#include <cmath>
#include <numbers>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/init/sphere_sizes.hpp"

namespace granlayer {

/// A bulk hard-sphere mixture: its species and its number density.
struct HardSphereMixture {
  SpeciesMix species;    ///< diameters d_k (length units) and number fractions x_k
  double density = 0;    ///< number density ρ, spheres per unit volume, > 0

  /// ξ_n = (π/6) ρ Σ x_k d_k^n.
  [[nodiscard]] double xi(int n) const {
    double sum = 0;
    for (std::size_t k = 0; k < species.diameters.size(); ++k) {
      sum += species.fractions[k] * std::pow(species.diameters[k], n);
    }
    return std::numbers::pi / 6 * density * sum;
  }
  /// The packing fraction η = ξ_3.
  [[nodiscard]] double packing_fraction() const { return xi(3); }

  /// Throws ParameterError naming the first part out of range: the species (as
  /// SpeciesMix::validate), "density" unless positive and finite, and "packing_fraction" for a
  /// mixture at η >= 1, where the equations have no meaning.
  void validate() const {
    species.validate();
    require_positive("density", density);
    require_in_range("packing_fraction", packing_fraction(), 0.0, std::nextafter(1.0, 0.0),
                     "[0, 1) (the BMCSL equation of state diverges at 1)");
  }
};

/// The compressibility factor βP/ρ of `mixture` by BMCSL. Throws as HardSphereMixture::validate.
[[nodiscard]] inline double bmcsl_compressibility(const HardSphereMixture& mixture) {
  mixture.validate();
  const double x0 = mixture.xi(0), x1 = mixture.xi(1), x2 = mixture.xi(2), x3 = mixture.xi(3);
  const double gap = 1 - x3;
  return 1 / gap + 3 * x1 * x2 / (x0 * gap * gap) + x2 * x2 * x2 * (3 - x3) / (x0 * gap * gap * gap);
}

/// The pair distribution of species i and j at contact, g_ij((d_i + d_j)/2), by
/// Boublík–Grundke–Henderson–Lee–Levesque. Throws as HardSphereMixture::validate, and
/// ParameterError naming "species" for i or j outside the mixture.
[[nodiscard]] inline double bmcsl_contact_value(const HardSphereMixture& mixture, int i, int j) {
  mixture.validate();
  const int count = int(mixture.species.diameters.size());
  for (const int k : {i, j}) {
    require_in_range("species", k, 0, count - 1, "[0, species − 1]");
  }
  const double di = mixture.species.diameters[std::size_t(i)];
  const double dj = mixture.species.diameters[std::size_t(j)];
  const double a = di * dj / (di + dj);
  const double x2 = mixture.xi(2), gap = 1 - mixture.xi(3);
  return 1 / gap + 3 * x2 * a / (gap * gap) + 2 * x2 * x2 * a * a / (gap * gap * gap);
}

}  // namespace granlayer

#pragma once
/// \file
/// Granular temperature: mean kinetic energy per degree of freedom, relative to the centre of
/// mass, split into the horizontal (x–y) and vertical (z) parts that differ in a driven layer;
/// the temperature of each species of a mixture, which a driven granular mixture does not
/// share out equally; and the rotational temperature of spinning (rough) spheres.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/species_labels.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// Temperatures of one configuration, in units of mass × velocity².
struct Temperature {
  double total = 0;       ///< m Σ |v_i − V|² / (3N)
  double horizontal = 0;  ///< m Σ [(v_x − V_x)² + (v_y − V_y)²] / (2N)
  double vertical = 0;    ///< m Σ (v_z − V_z)² / N
};

/// Temperature of `velocities` (3 × N) for spheres of mass `mass`; V is their mean velocity.
template <class S>
Temperature granular_temperature(const Matrix3X<S>& velocities, double mass = 1.0) {
  const Index n = velocities.cols();
  if (n == 0) return {};
  const Eigen::Matrix<double, 3, Eigen::Dynamic> v = velocities.template cast<double>();
  const Eigen::Vector3d mean = v.rowwise().mean();
  const Eigen::Vector3d per_axis = (v.colwise() - mean).rowwise().squaredNorm() / double(n);
  return {mass * per_axis.sum() / 3.0, mass * (per_axis.x() + per_axis.y()) / 2.0,
          mass * per_axis.z()};
}

namespace detail {
inline void require_sphere_labels(const std::vector<int>& species, Index n) {
  if (species.size() != std::size_t(n)) {
    throw ParameterError("species", "granlayer: 'species' has " + std::to_string(species.size()) +
                                        " labels; it must have one per sphere (" +
                                        std::to_string(n) + ")");
  }
}
}  // namespace detail

/// Temperatures of each species of a mixture whose spheres each have their own mass,
/// `masses[i]` (a polydisperse layer's d³, say), among `species_count` species (the per-species
/// form is species_temperatures below): species k's temperature is Σ_{i∈k} m_i |v_i − V|² / (3 N_k), V the
/// centre-of-mass velocity Σ m_i v_i / Σ m_i. Throws ParameterError naming "species" or
/// "masses" for lists of the wrong length, a label out of range or a mass that is not positive
/// and finite.
template <class S>
std::vector<Temperature> sphere_mass_temperatures(const Matrix3X<S>& velocities,
                                                  const std::vector<int>& species,
                                                  const ArrayX<double>& masses,
                                                  std::size_t species_count) {
  const Index n = velocities.cols();
  detail::require_sphere_labels(species, n);
  if (masses.size() != n) {
    throw ParameterError("masses", "granlayer: 'masses' has " + std::to_string(masses.size()) +
                                       " values; it must have one per sphere (" +
                                       std::to_string(n) + ")");
  }
  for (Index i = 0; i < n; ++i) require_positive("masses", masses[i]);
  require_species_labels(species, species_count);
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  double total_mass = 0;
  for (Index i = 0; i < n; ++i) {
    momentum += masses[i] * velocities.col(i).template cast<double>();
    total_mass += masses[i];
  }
  const Eigen::Vector3d mean = n > 0 ? Eigen::Vector3d(momentum / total_mass) : Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> squares(species_count, Eigen::Vector3d::Zero());
  std::vector<Index> counts(species_count, 0);
  for (Index i = 0; i < n; ++i) {
    const auto k = std::size_t(species[std::size_t(i)]);
    squares[k] += masses[i] * (velocities.col(i).template cast<double>() - mean).cwiseAbs2();
    ++counts[k];
  }
  std::vector<Temperature> t(species_count);
  for (std::size_t k = 0; k < species_count; ++k) {
    if (counts[k] == 0) {
      const double none = std::numeric_limits<double>::quiet_NaN();
      t[k] = {none, none, none};
      continue;
    }
    const Eigen::Vector3d per_axis = squares[k] / double(counts[k]);
    t[k] = {per_axis.sum() / 3.0, (per_axis.x() + per_axis.y()) / 2.0, per_axis.z()};
  }
  return t;
}

/// Temperatures of each species of a mixture: sphere i belongs to species `species[i]` (0 …
/// masses.size() − 1), whose spheres have mass `masses[k]`. Species k's temperature is
/// m_k Σ_{i∈k} |v_i − V|² / (3 N_k), split as granular_temperature's, with V the mixture's
/// centre-of-mass velocity Σ m_i v_i / Σ m_i: the frame of the mixture's flow, in which a
/// species drifting against the others carries its drift as temperature. Equipartition would
/// give every species the same temperature; the mixture's own temperature is Σ_k (N_k/N) T_k.
/// A species without spheres gets NaN. Throws ParameterError naming "species" or "masses" for
/// lists of the wrong length, a label out of range or a mass that is not positive and finite.
template <class S>
std::vector<Temperature> species_temperatures(const Matrix3X<S>& velocities,
                                              const std::vector<int>& species,
                                              const std::vector<double>& masses) {
  const Index n = velocities.cols();
  detail::require_sphere_labels(species, n);
  for (const double m : masses) require_positive("masses", m);
  require_species_labels(species, masses.size());  // one mass per species
  ArrayX<double> sphere_masses(n);
  for (Index i = 0; i < n; ++i) sphere_masses[i] = masses[std::size_t(species[std::size_t(i)])];
  return sphere_mass_temperatures(velocities, species, sphere_masses, masses.size());
}

/// Rotational temperature of spheres spinning at `angular_velocities` (3 × N, ω), of mass
/// `mass`, diameter `diameter` and moment of inertia I = q m σ²/4 (`inertia` = q):
/// I Σ |ω_i − Ω|² / (3N), Ω their mean spin. Spins are not conserved in collisions, so Ω
/// drifts; subtracting it makes the temperature that of the spins' spread alone.
template <class S>
double rotational_temperature(const Matrix3X<S>& angular_velocities, double inertia,
                              double diameter, double mass = 1.0) {
  const Index n = angular_velocities.cols();
  if (n == 0) return 0;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> w = angular_velocities.template cast<double>();
  const Eigen::Vector3d mean = w.rowwise().mean();
  const double moment = inertia * mass * diameter * diameter / 4;
  return moment * (w.colwise() - mean).squaredNorm() / (3.0 * double(n));
}

/// The same for spheres of their own `diameters` and `masses` (a mixture): Σ I_i |ω_i − Ω|² /
/// (3N) with I_i = q m_i d_i²/4.
template <class S>
double rotational_temperature(const Matrix3X<S>& angular_velocities, double inertia,
                              const ArrayX<double>& diameters, const ArrayX<double>& masses) {
  const Index n = angular_velocities.cols();
  if (n == 0) return 0;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> w = angular_velocities.template cast<double>();
  const Eigen::Vector3d mean = w.rowwise().mean();
  double sum = 0;
  for (Index i = 0; i < n; ++i) {
    sum += inertia * masses[i] * diameters[i] * diameters[i] / 4 * (w.col(i) - mean).squaredNorm();
  }
  return sum / (3.0 * double(n));
}

}  // namespace granlayer

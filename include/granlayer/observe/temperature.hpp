#pragma once
/// \file
/// Granular temperature: mean kinetic energy per degree of freedom, relative to the centre of
/// mass, split into the horizontal (x–y) and vertical (z) parts that differ in a driven layer;
/// and the rotational temperature of spinning (rough) spheres.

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

}  // namespace granlayer

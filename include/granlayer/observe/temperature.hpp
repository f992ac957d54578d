#pragma once
/// \file
/// Granular temperature: mean kinetic energy per degree of freedom, relative to the centre of
/// mass, split into the horizontal (x–y) and vertical (z) parts that differ in a driven layer.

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

}  // namespace granlayer

#pragma once
/// \file
/// Thermal velocities: Maxwell–Boltzmann draws, shifted to zero total momentum and scaled to the
/// requested temperature exactly.

#include <cmath>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// Fills `velocities` (3 × N) with Gaussian components, removes the centre-of-mass velocity and
/// rescales so that (1/(3N)) Σ |v_i|² = `temperature_over_mass` (kT/m, velocity² units, > 0).
/// With N = 1 the only momentum-free velocity is zero, which is what it returns.
template <class S>
void thermal_velocities(Matrix3X<S>& velocities, double temperature_over_mass, Random& random) {
  require_positive("temperature_over_mass", temperature_over_mass);
  const Index n = velocities.cols();
  if (n == 0) return;
  Eigen::Matrix<double, 3, Eigen::Dynamic> draws(3, n);
  for (Index i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis) draws(axis, i) = random.normal();
  }
  draws.colwise() -= draws.rowwise().mean();
  const double mean_square = draws.squaredNorm() / double(3 * n);
  if (mean_square > 0) draws *= std::sqrt(temperature_over_mass / mean_square);
  velocities = draws.cast<S>();
}

}  // namespace granlayer

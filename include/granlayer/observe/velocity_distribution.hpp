#pragma once
/// \file
/// How far the velocity distribution of a driven granular gas is from a Maxwellian: the
/// kurtosis ⟨c⁴⟩/⟨c²⟩² of the velocity components relative to the centre of mass, pooled over
/// x and y (horizontal) and for z (vertical), and their histogram. A Maxwellian has kurtosis 3;
/// driven inelastic gases have overpopulated tails (kurtosis above 3), and the horizontal and
/// vertical parts differ in a slab.

#include <cmath>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// Kurtosis of the velocity components, horizontal and vertical: 3 for a Maxwellian.
struct VelocityKurtosis {
  double horizontal = 0;  ///< ⟨c⁴⟩/⟨c²⟩² over the x and y components pooled
  double vertical = 0;    ///< the same for z
};

/// Kurtosis of the components of `velocities` (3 × N) relative to their mean.
template <class S>
VelocityKurtosis velocity_kurtosis(const Matrix3X<S>& velocities) {
  const Index n = velocities.cols();
  if (n == 0) return {};
  const Eigen::Matrix<double, 3, Eigen::Dynamic> v = velocities.template cast<double>();
  const Eigen::Matrix<double, 3, Eigen::Dynamic> c = v.colwise() - v.rowwise().mean();
  const Eigen::Array3d second = c.array().square().rowwise().mean();
  const Eigen::Array3d fourth = c.array().square().square().rowwise().mean();
  const double h2 = 0.5 * (second.x() + second.y()), h4 = 0.5 * (fourth.x() + fourth.y());
  return {h2 > 0 ? h4 / (h2 * h2) : 0.0, second.z() > 0 ? fourth.z() / (second.z() * second.z()) : 0.0};
}

/// Histogram of the component values `axis` (0, 1, 2) of `velocities` divided by their rms,
/// in `bins` equal bins over [−range, range]; values outside are not counted. Counts are
/// normalised to a probability density (integral 1 over the whole line if nothing falls out).
template <class S>
std::vector<double> velocity_histogram(const Matrix3X<S>& velocities, int axis, int bins = 40,
                                       double range = 5.0) {
  require_in_range("axis", axis, 0, 2, "0, 1 or 2");
  require_in_range("bins", bins, 1, 1 << 20, "[1, 2^20]");
  require_in_range("range", range, 1e-9, 1e9, "(0, 1e9]");
  std::vector<double> density(static_cast<std::size_t>(bins), 0.0);
  const Index n = velocities.cols();
  if (n == 0) return density;
  const Eigen::Matrix<double, 1, Eigen::Dynamic> x = velocities.row(axis).template cast<double>();
  const double mean = x.mean();
  const double rms = std::sqrt((x.array() - mean).square().mean());
  if (!(rms > 0)) return density;
  const double width = 2 * range / bins;
  for (Index k = 0; k < n; ++k) {
    const double u = (x[k] - mean) / rms;
    const auto bin = static_cast<long>(std::floor((u + range) / width));
    if (bin >= 0 && bin < bins) density[std::size_t(bin)] += 1.0;
  }
  for (double& d : density) d /= double(n) * width;
  return density;
}

}  // namespace granlayer

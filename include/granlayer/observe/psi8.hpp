#pragma once
/// \file
/// The square order parameter Ψ8 of a two-layer crystal, measured in the x–y projection.
///
/// ψ8_i = (1/n_i) Σ_j e^{8iθ_ij} over the n_i spheres whose centres lie within the cutoff
/// (1.35σ) of sphere i in the x–y projection, θ_ij the angle of the projected r_i − r_j with
/// the x axis; a sphere with no neighbour has ψ8_i = 0. The global value is
/// Ψ8 = |(1/N) Σ_i ψ8_i|. (The paper prints e^{8πiθ}; the factor is 8, see docs/paper.md.)
///
/// Projected, the two-layer square crystal is a square lattice rotated by 45° against its own
/// layers, every bond at a multiple of 45°, so Ψ8 = 1 for any lattice constant below the cutoff
/// and at any in-plane rotation. A random gas gives Ψ8 of order 1/√N, while the mean of |ψ8_i|
/// stays near 0.4: the two are reported apart.

#include <complex>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/periodic_axis.hpp"
#include "granlayer/neighbor/cell_grid.hpp"

namespace granlayer {

/// One measurement of square order.
struct Psi8 {
  double global = 0;          ///< Ψ8 = |(1/N) Σ ψ8_i|, in [0, 1].
  double mean_magnitude = 0;  ///< (1/N) Σ |ψ8_i|, in [0, 1]: local order, whatever its phase.
};

/// Measures Ψ8 of configurations in one geometry, keeping its cell grid and per-particle
/// results between calls.
template <Geometry G>
class Psi8Meter {
  // Pairs are folded to their nearest image along x and y by one period at most.
  static_assert(G::periodic[0] && G::periodic[1], "Psi8Meter needs a geometry periodic in x and y");

 public:
  using scalar_type = typename G::scalar_type;

  /// The paper's neighbour cutoff, in units of the diameter.
  static constexpr double default_cutoff = 1.35;

  /// A meter for `geometry` with neighbour cutoff `cutoff` (in units of the diameter, allowed
  /// (0, 10]). Throws ParameterError if the box is shorter than twice the cutoff in x or y.
  explicit Psi8Meter(const G& geometry, double cutoff = default_cutoff)
      : geometry_(geometry),
        cutoff_(static_cast<scalar_type>(checked_cutoff(cutoff) * geometry.diameter)),
        grid_(geometry, cutoff_, CellLayout::columns) {}

  /// Ψ8 of `positions` (one column per sphere).
  Psi8 measure(const Matrix3X<scalar_type>& positions) {
    const Index n = positions.cols();
    sums_.assign(static_cast<std::size_t>(n), {0.0, 0.0});
    counts_.assign(static_cast<std::size_t>(n), 0);
    // Folded into the box once, so that a pair's nearest image along x or y is at most one
    // period away: a compare per axis instead of a division and a floor per candidate pair.
    wrapped_.resize(3, n);
    for (Index i = 0; i < n; ++i) wrapped_.col(i) = geometry_.wrap(positions.col(i).eval());
    grid_.rebuild(wrapped_);
    const Vec3<scalar_type> period = geometry_.lengths();
    const scalar_type cutoff2 = cutoff_ * cutoff_;
    grid_.for_each_candidate_pair([&](Index i, Index j) {
      scalar_type dx = wrapped_(0, i) - wrapped_(0, j);
      scalar_type dy = wrapped_(1, i) - wrapped_(1, j);
      dx += scalar_type(detail::nearest_image_shift(dx, period.x())) * period.x();
      dy += scalar_type(detail::nearest_image_shift(dy, period.y())) * period.y();
      const scalar_type r2 = dx * dx + dy * dy;
      if (r2 >= cutoff2 || r2 == scalar_type(0)) return;  // coincident in projection: no angle
      // e^{8iθ} = (w/|w|)^8 with w = dx + i dy, by three squarings and no trigonometry.
      // The bond seen from j has θ + π, and e^{8iπ} = 1, so both ends get the same term.
      std::complex<double> w{double(dx), double(dy)};
      w *= w;
      w *= w;
      w *= w;
      const double r8 = double(r2) * double(r2) * double(r2) * double(r2);
      const std::complex<double> term = w / r8;
      sums_[static_cast<std::size_t>(i)] += term;
      sums_[static_cast<std::size_t>(j)] += term;
      ++counts_[static_cast<std::size_t>(i)];
      ++counts_[static_cast<std::size_t>(j)];
    });
    std::complex<double> total{0.0, 0.0};
    double magnitude = 0.0;
    for (std::size_t i = 0; i < sums_.size(); ++i) {
      if (counts_[i] > 0) sums_[i] /= double(counts_[i]);
      total += sums_[i];
      magnitude += std::sqrt(std::norm(sums_[i]));  // |ψ8_i| ≤ 1: no need for hypot's care
    }
    if (n == 0) return {};
    return {std::abs(total) / double(n), magnitude / double(n)};
  }

  /// ψ8_i of every sphere from the last `measure`.
  [[nodiscard]] const std::vector<std::complex<double>>& per_particle() const { return sums_; }

  /// n_i, the neighbour count of every sphere from the last `measure`.
  [[nodiscard]] const std::vector<int>& neighbor_counts() const { return counts_; }

 private:
  static double checked_cutoff(double cutoff) {
    require_in_range("cutoff", cutoff, 1e-6, 10.0, "(0, 10] diameters");
    return cutoff;
  }

  G geometry_;
  scalar_type cutoff_;
  CellGrid<scalar_type> grid_;
  Matrix3X<scalar_type> wrapped_;  // the positions of the last measure, folded into the box
  std::vector<std::complex<double>> sums_;
  std::vector<int> counts_;
};

/// Ψ8 of one configuration (builds a meter; use Psi8Meter to measure many).
template <Geometry G>
Psi8 measure_psi8(const G& geometry, const Matrix3X<typename G::scalar_type>& positions,
                  double cutoff = Psi8Meter<G>::default_cutoff) {
  return Psi8Meter<G>(geometry, cutoff).measure(positions);
}

}  // namespace granlayer

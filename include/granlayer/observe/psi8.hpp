#pragma once
/// \file
/// The square order parameter Ψ8 of a two-layer crystal, measured in the x–y projection.
///
/// ψ8_i = (1/n_i) Σ_j e^{8iθ_ij} over the n_i spheres whose centres lie within the cutoff
/// (1.35σ) of sphere i in the x–y projection, θ_ij the angle of the projected r_i − r_j with
/// the x axis; a sphere with no neighbour has ψ8_i = 0. The global value is
/// Ψ8 = |(1/N) Σ_i ψ8_i|. (The paper prints e^{8πiθ}; the factor is 8, see docs/paper.md.)
///
/// In a mixture the cutoff scales with each pair's contact distance: j is i's neighbour within
/// 1.35 (d_i + d_j)/2, so that a pair of large spheres in contact, or of small ones, is a bond
/// alike, and a small sphere beside a large one is not missed or overcounted for the size of
/// its partner.
///
/// Projected, the two-layer square crystal is a square lattice rotated by 45° against its own
/// layers, every bond at a multiple of 45°, so Ψ8 = 1 for any lattice constant below the cutoff
/// and at any in-plane rotation. A random gas gives Ψ8 of order 1/√N, while the mean of |ψ8_i|
/// stays near 0.4: the two are reported apart.

#include <complex>
#include <string>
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
  /// (0, 10]). For mixtures, `largest_diameter` (a length, > 0; the geometry's diameter when
  /// left out) bounds the diameters the mixture measure may be given. Throws ParameterError if
  /// the box is shorter than twice the largest cutoff in x or y.
  explicit Psi8Meter(const G& geometry, double cutoff = default_cutoff,
                     double largest_diameter = 0)
      : geometry_(geometry),
        ratio_(checked_cutoff(cutoff)),
        largest_diameter_(checked_largest(largest_diameter, geometry.diameter)),
        cutoff_(static_cast<scalar_type>(ratio_ * geometry.diameter)),
        grid_(geometry, static_cast<scalar_type>(ratio_ * largest_diameter_), CellLayout::columns) {}

  /// Ψ8 of `positions` (one column per sphere), all of the geometry's diameter.
  Psi8 measure(const Matrix3X<scalar_type>& positions) {
    const scalar_type cutoff2 = cutoff_ * cutoff_;
    return measure_with(positions, [cutoff2](Index, Index) { return cutoff2; });
  }

  /// Ψ8 of a mixture: sphere i has diameter `diameters[i]` (a length, in (0, largest_diameter]),
  /// and a pair's cutoff is the cutoff times its contact distance (d_i + d_j)/2. Throws
  /// ParameterError naming "diameters" for another count or a diameter outside that range.
  Psi8 measure(const Matrix3X<scalar_type>& positions, const ArrayX<double>& diameters) {
    check_diameters(diameters, positions.cols());
    const double half_ratio = 0.5 * ratio_;
    return measure_with(positions, [&diameters, half_ratio](Index i, Index j) {
      const double reach = half_ratio * (diameters[i] + diameters[j]);
      return static_cast<scalar_type>(reach * reach);
    });
  }

 private:
  // The measure with the squared cutoff of pair (i, j) from `cutoff2_of` (a constant for one
  // diameter: the compiler folds it, and the loop is the one-size loop).
  template <class Cutoff2>
  Psi8 measure_with(const Matrix3X<scalar_type>& positions, Cutoff2&& cutoff2_of) {
    const Index n = positions.cols();
    sums_.assign(static_cast<std::size_t>(n), {0.0, 0.0});
    counts_.assign(static_cast<std::size_t>(n), 0);
    // Folded into the box once, so that a pair's nearest image along x or y is at most one
    // period away: a compare per axis instead of a division and a floor per candidate pair.
    wrapped_.resize(3, n);
    for (Index i = 0; i < n; ++i) wrapped_.col(i) = geometry_.wrap(positions.col(i).eval());
    grid_.rebuild(wrapped_);
    const Vec3<scalar_type> period = geometry_.lengths();
    grid_.for_each_candidate_pair([&](Index i, Index j) {
      scalar_type dx = wrapped_(0, i) - wrapped_(0, j);
      scalar_type dy = wrapped_(1, i) - wrapped_(1, j);
      dx += scalar_type(detail::nearest_image_shift(dx, period.x())) * period.x();
      dy += scalar_type(detail::nearest_image_shift(dy, period.y())) * period.y();
      const scalar_type r2 = dx * dx + dy * dy;
      // Coincident in projection: no angle.
      if (r2 >= cutoff2_of(i, j) || r2 == scalar_type(0)) return;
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

 public:
  /// ψ8_i of every sphere from the last `measure`.
  [[nodiscard]] const std::vector<std::complex<double>>& per_particle() const { return sums_; }

  /// n_i, the neighbour count of every sphere from the last `measure`.
  [[nodiscard]] const std::vector<int>& neighbor_counts() const { return counts_; }

 private:
  static double checked_cutoff(double cutoff) {
    require_in_range("cutoff", cutoff, 1e-6, 10.0, "(0, 10] diameters");
    return cutoff;
  }
  static double checked_largest(double largest, double diameter) {
    if (largest == 0) return diameter;
    require_positive("largest_diameter", largest);
    return largest;
  }
  void check_diameters(const ArrayX<double>& diameters, Index n) const {
    if (diameters.size() != n) {
      throw ParameterError("diameters", "granlayer: 'diameters' has " +
                                            std::to_string(diameters.size()) +
                                            " values; it must have one per sphere (" +
                                            std::to_string(n) + ")");
    }
    for (Index i = 0; i < n; ++i) {
      if (!(diameters[i] > 0 && diameters[i] <= largest_diameter_)) {
        throw ParameterError("diameters", "granlayer: sphere " + std::to_string(i) +
                                              " has diameter " + detail::format_value(diameters[i]) +
                                              "; allowed: (0, " +
                                              detail::format_value(largest_diameter_) +
                                              "] (the meter's largest_diameter)");
      }
    }
  }

  G geometry_;
  double ratio_;              // the cutoff in units of a pair's contact distance
  double largest_diameter_;   // what the cell grid is sized for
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

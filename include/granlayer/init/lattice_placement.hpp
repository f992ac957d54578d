#pragma once
/// \file
/// A layered crystal start that reaches densities where random insertion fails.
///
/// The spheres go on k flat layers stacked along z; each layer is an nx × ny rectangular grid
/// spanning the periodic box, and every other layer is shifted by half a grid cell (in the slab
/// at the paper's gap this is the two-layer square crystal, 2□). Of all layer counts and grids
/// that hold at least N sites without overlap, the one whose grid cell is closest to a square is
/// taken (then the roomiest), and surplus sites are left empty at random. In the slab the outer layers touch the plates; in the
/// periodic box the layer count is even so the stacking closes across the boundary. Run the
/// dynamics to melt the crystal where a fluid is wanted.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/placement_region.hpp"

namespace granlayer {

namespace detail {

/// Relative slack on the contact distance for the rounding of L / nx and friends.
inline constexpr double lattice_rounding_slack = 1e-12;

/// One candidate layered lattice and its smallest centre-to-centre distance.
struct LayeredLattice {
  int layers = 0;
  Index nx = 0;
  Index ny = 0;
  double spacing_z = 0;    // height between adjacent layers
  double min_distance = 0;
};

template <Geometry G>
LayeredLattice best_layered_lattice(const G& geometry, Index n) {
  const auto [lo, hi] = centre_region(geometry);
  const double lx = double(geometry.lengths().x());
  const double ly = double(geometry.lengths().y());
  const bool bounded_z = !G::periodic[2];
  const double span_z = double(hi.z() - lo.z());

  LayeredLattice best;
  double best_aspect = 1.0;
  // Of the lattices without overlap, the one with the squarest grid cell wins (so the slab start
  // is a true 2□ crystal, every projected bond at a multiple of 45°), then the roomiest. While
  // none fits, the roomiest is kept for the error message.
  auto better_lattice = [&](const LayeredLattice& c, const LayeredLattice& b, double sigma,
                            double aspect) {
    const double tolerance = sigma * (1.0 - lattice_rounding_slack);
    const bool c_fits = c.min_distance >= tolerance;
    const bool b_fits = b.min_distance >= tolerance;
    if (c_fits != b_fits) return c_fits;
    if (!c_fits) return c.min_distance > b.min_distance;
    const double c_skew = std::abs(std::log(aspect));
    const double b_skew = std::abs(std::log(best_aspect));
    if (std::abs(c_skew - b_skew) > 1e-12) return c_skew < b_skew;
    return c.min_distance > b.min_distance;
  };
  const int most_layers = std::max(2, static_cast<int>(std::ceil(span_z / double(geometry.diameter))) * 2 + 2);
  for (int k = 1; k <= most_layers; ++k) {
    if (!bounded_z && k % 2 != 0) continue;   // periodic stacking needs an even count
    if (bounded_z && k > 1 && span_z <= 0) break;
    const double dz = bounded_z ? (k > 1 ? span_z / (k - 1) : 0.0) : span_z / k;
    const Index per_layer = (n + k - 1) / k;
    const auto nx0 = std::max<Index>(1, Index(std::llround(std::sqrt(double(per_layer) * lx / ly))));
    for (Index nx = std::max<Index>(1, nx0 - 2); nx <= nx0 + 2; ++nx) {
      const Index ny = (per_layer + nx - 1) / nx;
      const double ax = lx / double(nx);
      const double ay = ly / double(ny);
      double d = std::min(nx > 1 ? ax : lx, ny > 1 ? ay : ly);
      if (k > 1) {
        // Adjacent layers are offset by half a grid cell in x and y.
        const double hx = nx > 1 ? ax / 2 : 0.0;
        const double hy = ny > 1 ? ay / 2 : 0.0;
        d = std::min(d, std::sqrt(hx * hx + hy * hy + dz * dz));
      }
      // Layers two apart sit on the same sites; in the periodic box with two layers that is the
      // layer's own image one box length away.
      if (k > 2 || !bounded_z) d = std::min(d, 2 * dz);
      const LayeredLattice candidate{k, nx, ny, dz, d};
      if (better_lattice(candidate, best, double(geometry.diameter), ax / ay)) {
        best = candidate;
        best_aspect = ax / ay;
      }
    }
  }
  return best;
}

}  // namespace detail

/// `n` sphere centres on the layered lattice described in the file comment, with sites left
/// empty chosen by `random`. Throws ParameterError for invalid input and RuntimeError when no
/// layered lattice holds `n` spheres without overlap (then the density is too close to close
/// packing for this start).
template <Geometry G>
Matrix3X<typename G::scalar_type> lattice_placement(const G& geometry, Index n, Random& random) {
  using S = typename G::scalar_type;
  geometry.validate();
  require_in_range<Index>("n", n, 0, Index(1) << 40, "[0, 2^40]");
  if (n == 0) return Matrix3X<S>(3, 0);
  require_valid_density(geometry, density_of(geometry, n));

  const detail::LayeredLattice lattice = detail::best_layered_lattice(geometry, n);
  if (lattice.min_distance < double(geometry.diameter) * (1.0 - detail::lattice_rounding_slack)) {
    throw RuntimeError("granlayer: lattice_placement cannot fit " + std::to_string(n) +
                       " spheres at density " + detail::format_value(density_of(geometry, n)) +
                       " (closest layered lattice spacing " +
                       detail::format_value(lattice.min_distance) + " < diameter)");
  }

  const auto [lo, hi] = detail::centre_region(geometry);
  const bool bounded_z = !G::periodic[2];
  const double ax = double(geometry.lengths().x()) / double(lattice.nx);
  const double ay = double(geometry.lengths().y()) / double(lattice.ny);
  const Index sites = Index(lattice.layers) * lattice.nx * lattice.ny;

  // Choose which sites stay empty: a partial Fisher–Yates shuffle with the library's generator,
  // so the choice is the same on every platform.
  std::vector<Index> order(static_cast<std::size_t>(sites));
  std::iota(order.begin(), order.end(), Index(0));
  for (Index i = 0; i < n; ++i) {
    const auto j = i + Index(random.below(std::uint64_t(sites - i)));
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
  }
  std::sort(order.begin(), order.begin() + n);

  Matrix3X<S> positions(3, n);
  for (Index i = 0; i < n; ++i) {
    const Index site = order[static_cast<std::size_t>(i)];
    const Index layer = site / (lattice.nx * lattice.ny);
    const Index ix = site % lattice.nx;
    const Index iy = (site / lattice.nx) % lattice.ny;
    const double shift = (layer % 2 == 1) ? 0.5 : 0.0;
    double z = 0;
    if (bounded_z) {
      // The top layer is placed at the top of the region itself, not at lo + (k-1)·dz, which
      // rounding could push above it.
      z = lattice.layers == 1 ? 0.5 * double(lo.z() + hi.z())
          : layer == lattice.layers - 1 ? double(hi.z())
                                        : double(lo.z()) + double(layer) * lattice.spacing_z;
    } else {
      z = (double(layer) + 0.5) * lattice.spacing_z;
    }
    positions.col(i) = Vec3<S>(S((double(ix) + 0.25 + shift) * ax),
                               S((double(iy) + 0.25 + shift) * ay), S(z));
  }
  return positions;
}

}  // namespace granlayer

#pragma once
/// \file
/// Random non-overlapping placement by sequential insertion: a disordered start at low density.
///
/// Each sphere is tried at uniformly random positions until one overlaps no sphere already
/// placed. Insertion jams near packing fraction 0.38 in bulk (ρ ≈ 0.7) and earlier in the slab
/// (at H = 1.75σ it fails at ρ = 0.5 and is slow from 0.45); above that use
/// `lattice_placement` and let the dynamics melt it.

#include <string>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/placement_region.hpp"
#include "granlayer/neighbor/cell_grid.hpp"

namespace granlayer {

/// Options of `random_placement`.
struct RandomPlacementOptions {
  /// Tries per sphere before giving up, >= 1.
  long attempts_per_sphere = 100000;
};

/// `n` sphere centres placed uniformly at random in `geometry` with no two closer than the
/// diameter. Periodic sides must be at least two diameters long (the insertion grid's cells are
/// one diameter). Throws ParameterError for invalid input and RuntimeError, naming the sphere it
/// stopped at, when insertion cannot place them all.
template <Geometry G>
Matrix3X<typename G::scalar_type> random_placement(const G& geometry, Index n, Random& random,
                                                  RandomPlacementOptions options = {}) {
  using S = typename G::scalar_type;
  geometry.validate();
  require_in_range<Index>("n", n, 0, Index(1) << 40, "[0, 2^40]");
  require_in_range("attempts_per_sphere", options.attempts_per_sphere, 1L, 1L << 40, "[1, 2^40]");
  if (n > 0) require_valid_density(geometry, density_of(geometry, n));

  const S sigma = geometry.diameter;
  const S sigma2 = sigma * sigma;
  const auto [lo, hi] = detail::centre_region(geometry);
  Matrix3X<S> positions(3, n);

  // Cells no smaller than σ: a new sphere can only overlap spheres in its own or an adjacent
  // cell. Only the grid's cell stencils are used; the member lists grow as spheres are placed,
  // so nothing is rebuilt.
  CellGrid<S> grid(geometry, sigma, CellLayout::cubes);
  std::vector<std::vector<Index>> members(static_cast<std::size_t>(grid.cell_count()));

  for (Index i = 0; i < n; ++i) {
    bool placed = false;
    for (long attempt = 0; attempt < options.attempts_per_sphere && !placed; ++attempt) {
      Vec3<S> p;
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] = static_cast<S>(random.uniform(double(lo[axis]), double(hi[axis])));
      }
      const Index cell = grid.cell_of(p);
      bool free = true;
      for (const Index c : grid.cells_around(cell)) {
        for (const Index j : members[static_cast<std::size_t>(c)]) {
          if (geometry.minimum_image((p - positions.col(j)).eval()).squaredNorm() < sigma2) {
            free = false;
            break;
          }
        }
        if (!free) break;
      }
      if (free) {
        positions.col(i) = p;
        members[static_cast<std::size_t>(cell)].push_back(i);
        placed = true;
      }
    }
    if (!placed) {
      throw RuntimeError("granlayer: random_placement placed only " + std::to_string(i) + " of " +
                         std::to_string(n) + " spheres (density " +
                         detail::format_value(density_of(geometry, n)) +
                         "); random insertion jams at high density: use lattice_placement");
    }
  }
  return positions;
}

}  // namespace granlayer

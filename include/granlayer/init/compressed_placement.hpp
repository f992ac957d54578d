#pragma once
/// \file
/// A dense disordered start for spheres of unequal sizes: random centres, the spheres grown
/// from a dilute size to their own in stages, the overlaps of each stage pushed apart.
///
/// A lattice holds one size, and random insertion jams early (random_placement.hpp), so a
/// mixture near the paper's packings is reached by compression. The spheres start at random
/// centres with their diameters shrunk to a packing fraction of 0.05, and grow in equal steps of
/// packing fraction. After each step every overlapping pair is pushed apart along its line of
/// centres, each sphere by half the overlap, pair after pair (the new positions are seen by the
/// next pair), and every centre is put back between the walls at its own radius, until no pair
/// overlaps by more than a tolerance. The last stage packs the spheres at (1 + margin) times
/// their diameters with overlaps below margin/2 of each pair's contact distance, so at their own
/// diameters no two touch. Near jamming the pushes stop converging: the compression then stops
/// and says how far it came, rather than returning overlapping spheres.
///
/// The result is not an equilibrium state: the event-driven engine's collisions melt it (run
/// some collisions per sphere before measuring, as after a lattice start).

#include <algorithm>
#include <cmath>
#include <string>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/init/sphere_sizes.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/pairs_within.hpp"

namespace granlayer {

/// Settings of `compressed_placement`.
struct CompressionOptions {
  /// The final stage's spheres are this much larger than their own diameters, relatively,
  /// (0, 0.1]: the room that keeps every pair apart once they shrink back.
  double margin = 1e-3;
  /// Growth stages from the dilute start to the final size, >= 1.
  int stages = 40;
  /// Sweeps over all pairs a stage may take before the compression is given up, >= 1.
  long sweeps_per_stage = 4000;
};

/// What `compressed_placement` reached.
struct CompressedPlacement {
  Matrix3X<double> positions;  ///< 3 × N centres, no two spheres overlapping at their diameters.
  long sweeps = 0;             ///< pair sweeps taken over all stages
};

namespace detail {

// True when no pair of spheres of `diameters` at centres `r` is closer than its contact
// distance.
template <class G>
bool apart_at_own_size(const G& geometry, CellGrid<double>& grid, const Matrix3X<double>& r,
                       const ArrayX<double>& diameters) {
  grid.rebuild(r);
  bool apart = true;
  for_each_pair_within(grid, geometry, r, diameters.maxCoeff(),
                       [&](Index i, Index j, const Vec3<double>&, double r2) {
                         const double contact = 0.5 * (diameters[i] + diameters[j]);
                         if (r2 < contact * contact) apart = false;
                       });
  return apart;
}

}  // namespace detail

/// Centres for spheres of `diameters` (length units, each > 0 and at most the geometry's
/// diameter, which must be the largest or more) in `geometry`, no two overlapping, by the
/// compression of the file comment, drawn from `random`. Throws ParameterError naming
/// `diameters` for sizes out of range or a packing fraction over 0.74, and naming
/// `packing_fraction` when the compression stalls before the spheres reach their size (the
/// message gives the packing fraction it reached).
template <Geometry G>
CompressedPlacement compressed_placement(const G& geometry, const ArrayX<double>& diameters,
                                         Random& random, CompressionOptions options = {}) {
  static_assert(std::is_same_v<typename G::scalar_type, double>,
                "compressed_placement works in double precision");
  geometry.validate();
  require_in_range("margin", options.margin, 1e-9, 0.1, "(0, 0.1]");
  require_in_range("stages", options.stages, 1, 1 << 20, "[1, 2^20]");
  require_in_range("sweeps_per_stage", options.sweeps_per_stage, 1L, 1L << 40, "[1, 2^40]");
  const Index n = diameters.size();
  CompressedPlacement out{Matrix3X<double>(3, n), 0};
  if (n == 0) return out;
  const double largest = diameters.maxCoeff();
  const double margin = options.margin;
  const Vec3<double> lengths = geometry.lengths();
  for (int a = 0; a < 3; ++a) {
    if (!G::periodic[std::size_t(a)] && largest * (1 + margin) >= lengths[a]) {
      throw ParameterError("diameters", "granlayer: the largest of 'diameters', " +
                                            detail::format_value(largest) +
                                            ", leaves no room between the walls " +
                                            detail::format_value(lengths[a]) +
                                            " apart; allowed: below it");
    }
  }
  if (!(diameters.minCoeff() > 0) || largest > geometry.diameter) {
    throw ParameterError("diameters", "granlayer: 'diameters' must lie in (0, " +
                                          detail::format_value(geometry.diameter) +
                                          "] (the geometry's diameter bounds them)");
  }
  const double volume = lengths.prod();
  const double target = packing_fraction(diameters, volume);
  if (target > 0.7405) {
    throw ParameterError("diameters", "granlayer: the spheres' packing fraction " +
                                          detail::format_value(target) +
                                          " exceeds close packing (0.7405)");
  }

  Matrix3X<double>& r = out.positions;
  for (Index i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const bool walls = !G::periodic[std::size_t(a)];
      const double lo = walls ? 0.5 * diameters[i] * (1 + margin) : 0.0;
      const double hi = walls ? lengths[a] - lo : lengths[a];
      r(a, i) = random.uniform(lo, hi);
    }
  }
  // The scale s of the diameters at each stage: packing fraction from 0.05 (or the target, if
  // lower) to the final one in equal steps, s³ being proportional to it.
  const double final_fraction = target * std::pow(1 + margin, 3);
  const double first_fraction = std::min(0.05, final_fraction);
  CellGrid<double> grid(geometry, largest * (1 + margin));
  double reached = 0;  // the packing fraction of the last stage that settled
  for (int stage = 1; stage <= options.stages; ++stage) {
    const double fraction =
        first_fraction + (final_fraction - first_fraction) * stage / options.stages;
    const double scale = std::cbrt(fraction / target);
    const bool last = stage == options.stages;
    // Overlaps allowed at the end of a stage, relative to the pair's contact distance: loose
    // on the way, tight at the end (where they must stay below the margin).
    const double tolerance = last ? 0.5 * margin : 0.02;
    bool settled = false;
    for (long sweep = 0; sweep < options.sweeps_per_stage && !settled; ++sweep) {
      ++out.sweeps;
      grid.rebuild(r);
      double worst = 0;
      // Pairs found at the sweep's start; each push is applied at once, so a later pair sees
      // where the earlier ones moved its spheres.
      for_each_pair_within(grid, geometry, r, largest * scale,
                           [&](Index i, Index j, const Vec3<double>&, double) {
                             const double contact = 0.5 * scale * (diameters[i] + diameters[j]);
                             const Vec3<double> d = geometry.minimum_image(
                                 (r.col(i) - r.col(j)).eval());
                             const double distance = d.norm();
                             const double overlap = contact - distance;
                             if (overlap <= 0) return;
                             worst = std::max(worst, overlap / contact);
                             // Coincident centres: any direction parts them.
                             const Vec3<double> unit =
                                 distance > 0 ? (d / distance).eval() : Vec3<double>::UnitX().eval();
                             r.col(i) += 0.5 * overlap * unit;
                             r.col(j) -= 0.5 * overlap * unit;
                           });
      for (Index i = 0; i < n; ++i) {
        r.col(i) = geometry.wrap(r.col(i).eval());
        for (int a = 0; a < 3; ++a) {
          if (G::periodic[std::size_t(a)]) continue;
          const double radius = 0.5 * scale * diameters[i];
          r(a, i) = std::clamp(r(a, i), radius, lengths[a] - radius);
        }
      }
      // The last stage ends only once no pair is closer than its own contact distance: a push
      // late in a sweep may have moved a sphere onto another.
      settled = worst < tolerance && (!last || detail::apart_at_own_size(geometry, grid, r, diameters));
    }
    if (!settled) {
      throw ParameterError(
          "packing_fraction",
          "granlayer: the compression stalled at packing fraction " +
              detail::format_value(reached) + " on its way to the " +
              detail::format_value(target) + " asked for: the spheres jam before reaching it; "
              "allowed: a lower packing fraction (or more stages and sweeps)");
    }
    reached = std::min(fraction, target);
  }
  return out;
}

}  // namespace granlayer

#pragma once
/// \file
/// Pairs closer than a cutoff, from any neighbour structure: the distance filter that every
/// neighbour query shares.

#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/neighbor/concepts.hpp"

namespace granlayer {

/// Calls `f(i, j, d, r2)` once for every pair with |d| < `cutoff`, where d = r_i − r_j is the
/// nearest periodic image and r2 = |d|². The structure must have been rebuilt on `positions`
/// with a range of at least `cutoff`.
template <NeighborStructure N, Geometry G, class F>
void for_each_pair_within(const N& neighbors, const G& geometry,
                          const Matrix3X<typename G::scalar_type>& positions,
                          typename G::scalar_type cutoff, F&& f) {
  using S = typename G::scalar_type;
  const S cutoff2 = cutoff * cutoff;
  neighbors.for_each_candidate_pair([&](Index i, Index j) {
    const Vec3<S> d = geometry.minimum_image((positions.col(i) - positions.col(j)).eval());
    const S r2 = d.squaredNorm();
    if (r2 < cutoff2) f(i, j, d, r2);
  });
}

/// As `for_each_pair_within`, but the distance is measured in the x–y projection:
/// `f(i, j, dx, dy, r2)` with r2 = dx² + dy² < cutoff². The structure must be a columns layout
/// (or otherwise offer every pair close in projection).
template <NeighborStructure N, Geometry G, class F>
void for_each_projected_pair_within(const N& neighbors, const G& geometry,
                                    const Matrix3X<typename G::scalar_type>& positions,
                                    typename G::scalar_type cutoff, F&& f) {
  using S = typename G::scalar_type;
  const S cutoff2 = cutoff * cutoff;
  neighbors.for_each_candidate_pair([&](Index i, Index j) {
    const Vec3<S> d = geometry.minimum_image((positions.col(i) - positions.col(j)).eval());
    const S r2 = d.x() * d.x() + d.y() * d.y();
    if (r2 < cutoff2) f(i, j, d.x(), d.y(), r2);
  });
}

}  // namespace granlayer

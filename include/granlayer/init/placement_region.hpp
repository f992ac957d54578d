#pragma once
/// \file
/// Where a sphere centre may be placed in each geometry.

#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"

namespace granlayer::detail {

/// Lower and upper corners of the region allowed to sphere centres: the whole box along
/// periodic axes, and between the plates' contact heights along the bounded one.
template <Geometry G>
std::pair<Vec3<typename G::scalar_type>, Vec3<typename G::scalar_type>> centre_region(
    const G& geometry) {
  using S = typename G::scalar_type;
  Vec3<S> lo = Vec3<S>::Zero();
  Vec3<S> hi = geometry.lengths();
  for (int axis = 0; axis < 3; ++axis) {
    if (!G::periodic[axis]) {
      lo[axis] += geometry.diameter / 2;
      hi[axis] -= geometry.diameter / 2;
    }
  }
  return {lo, hi};
}

}  // namespace granlayer::detail

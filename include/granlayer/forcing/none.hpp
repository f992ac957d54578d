#pragma once
/// \file
/// No energy input: the forcing of free cooling and of elastic equilibrium runs.

#include "granlayer/core/types.hpp"

namespace granlayer {

/// Does nothing, at no cost: an empty type that an engine holds with [[no_unique_address]], so
/// a scene without forcing stores no forcing state and its hooks compile away.
struct NoForcing {
  template <class Context>
  void after_pair_collision(Context&, Index, Index) {}
  template <class Context>
  void after_wall_collision(Context&, Index, int) {}
  template <class Context>
  void apply(Context&, double, double) {}
};

}  // namespace granlayer

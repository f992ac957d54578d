#pragma once
/// \file
/// Conversions between particle number, box size and the density ρ = N σ³ / V.
///
/// For the slab V = L_x L_y H, the convention of the reference paper (whose printed formula is
/// inverted; see docs/paper.md). At H = 1.75σ the areal density N σ²/(L_x L_y) is 1.75 ρ and the
/// packing fraction is π ρ / 6.

#include <cmath>
#include <limits>
#include <numbers>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/close_packing.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"

namespace granlayer {

/// ρ = N σ³ / V of `n` spheres in `geometry`.
template <class Geometry>
double density_of(const Geometry& geometry, Index n) {
  const double sigma = geometry.diameter;
  return static_cast<double>(n) * sigma * sigma * sigma / static_cast<double>(geometry.volume());
}

/// Packing fraction η = (π/6) ρ: the fraction of V the spheres fill.
inline double packing_fraction(double density) { return std::numbers::pi / 6.0 * density; }

/// The largest density `geometry` admits: the slab's close packing for its gap, or fcc in the
/// periodic box.
template <class S>
double max_density(const Slab<S>& slab) {
  return slab_close_packing(static_cast<double>(slab.height / slab.diameter)).density;
}
template <class S>
double max_density(const PeriodicBox<S>&) {
  return bulk_close_packing_density;
}

/// Throws ParameterError unless 0 < `density` < the close packing of `geometry`.
template <class Geometry>
void require_valid_density(const Geometry& geometry, double density) {
  const double limit = max_density(geometry);
  require_positive("density", density);
  require_in_range("density", density, 0.0, limit,
                   "(0, " + detail::format_value(limit) +
                       "]: above that no packing of spheres fits this geometry");
}

/// Number of spheres that gives `density` in `geometry` (rounded to the nearest integer, at
/// least 1). The density the rounded number actually gives is `density_of(geometry, n)`.
template <class Geometry>
Index number_for_density(const Geometry& geometry, double density) {
  geometry.validate();
  require_valid_density(geometry, density);
  const double sigma = geometry.diameter;
  const double n = density * static_cast<double>(geometry.volume()) / (sigma * sigma * sigma);
  return std::max<Index>(1, static_cast<Index>(std::llround(n)));
}

/// The square slab (L_x = L_y = L) that holds `n` spheres at `density`, for gap `height`.
template <class S = double>
Slab<S> square_slab_for_density(Index n, double density, S height = S(1.75), S diameter = S(1)) {
  require_in_range<Index>("n", n, 1, std::numeric_limits<Index>::max(), "[1, inf)");
  Slab<S> slab{.lx = 1, .ly = 1, .height = height, .diameter = diameter};
  slab.validate();
  require_valid_density(slab, density);
  const double sigma = diameter;
  const double side =
      std::sqrt(static_cast<double>(n) * sigma * sigma * sigma / (density * static_cast<double>(height)));
  slab.lx = slab.ly = static_cast<S>(side);
  return slab;
}

/// The cubic periodic box that holds `n` spheres at `density`.
template <class S = double>
PeriodicBox<S> cubic_box_for_density(Index n, double density, S diameter = S(1)) {
  require_in_range<Index>("n", n, 1, std::numeric_limits<Index>::max(), "[1, inf)");
  PeriodicBox<S> box{.lx = 1, .ly = 1, .lz = 1, .diameter = diameter};
  box.validate();
  require_valid_density(box, density);
  const double sigma = diameter;
  const auto side = static_cast<S>(std::cbrt(static_cast<double>(n) / density) * sigma);
  box.lx = box.ly = box.lz = side;
  return box;
}

}  // namespace granlayer

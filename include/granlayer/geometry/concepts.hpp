#pragma once
/// \file
/// What a simulation box must provide.
///
/// | expression                | type / result        | meaning                                    |
/// |---------------------------|----------------------|--------------------------------------------|
/// | `G::scalar_type`          | float or double      | precision of lengths                       |
/// | `G::periodic`             | `std::array<bool,3>` | which axes wrap (compile-time constant)    |
/// | `g.validate()`            | —                    | throws ParameterError if out of range      |
/// | `g.lengths()`             | `Vec3<S>`            | extent along x, y, z                       |
/// | `g.volume()`              | `S`                  | the volume V of ρ = N σ³ / V               |
/// | `g.diameter`              | `S`                  | sphere diameter σ                          |
/// | `g.minimum_image(d)`      | `Vec3<S>`            | shortest periodic image of a separation    |
/// | `g.wrap(p)`               | `Vec3<S>`            | `p` folded into the box along periodic axes|
/// | `g.contains_center(p)`    | `bool`               | a centre at `p` is inside the walls        |

#include <array>
#include <concepts>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// A box with a scalar type and a compile-time set of periodic axes.
template <class G>
concept Geometry = requires(const G g, const Vec3<typename G::scalar_type> v) {
  typename G::scalar_type;
  requires std::floating_point<typename G::scalar_type>;
  { G::periodic } -> std::convertible_to<std::array<bool, 3>>;
  g.validate();
  { g.lengths() } -> std::convertible_to<Vec3<typename G::scalar_type>>;
  { g.volume() } -> std::convertible_to<typename G::scalar_type>;
  { g.diameter } -> std::convertible_to<typename G::scalar_type>;
  { g.minimum_image(v) } -> std::convertible_to<Vec3<typename G::scalar_type>>;
  { g.wrap(v) } -> std::convertible_to<Vec3<typename G::scalar_type>>;
  { g.contains_center(v) } -> std::convertible_to<bool>;
};

/// A geometry bounded by plates at z = 0 and z = height (the slab).
template <class G>
concept PlateGeometry = Geometry<G> && requires(const G g) {
  { g.height } -> std::convertible_to<typename G::scalar_type>;
  { g.z_min() } -> std::convertible_to<typename G::scalar_type>;
  { g.z_max() } -> std::convertible_to<typename G::scalar_type>;
};

}  // namespace granlayer

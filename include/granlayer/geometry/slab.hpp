#pragma once
/// \file
/// The thin-layer geometry: periodic in x and y, confined by two flat plates in z.

#include <array>
#include <cmath>
#include <limits>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/periodic_axis.hpp"

namespace granlayer {

/// A box of sides `lx` × `ly`, periodic in x and y, between plates at z = 0 and z = `height`.
/// Sphere centres live in [diameter/2, height − diameter/2].
///
/// An aggregate, so scenes read as `Slab<>{.lx = 40, .ly = 40, .height = 1.75}`. Everything that
/// consumes a geometry calls `validate()` first.
template <class S = double>
struct Slab {
  using scalar_type = S;

  S lx = 0;                ///< Periodic side along x (length units), > 0.
  S ly = 0;                ///< Periodic side along y (length units), > 0.
  S height = S(1.75);      ///< Plate-to-plate distance H (length units), >= diameter.
  S diameter = S(1);       ///< Sphere diameter σ (length units), > 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(lx, ly, height, diameter);
  }

  /// Which axes wrap around: x and y do, z is bounded by the plates.
  static constexpr std::array<bool, 3> periodic{true, true, false};

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const {
    require_positive("diameter", diameter);
    require_positive("lx", lx);
    require_positive("ly", ly);
    require_in_range("height", height, diameter, std::numeric_limits<S>::max(),
                     "[diameter, inf): the plates must leave room for one sphere");
  }

  /// Extent of the box along each axis (lx, ly, height).
  [[nodiscard]] Vec3<S> lengths() const { return {lx, ly, height}; }

  /// Volume L_x L_y H: the volume the paper's density ρ = N σ³ / V refers to.
  [[nodiscard]] S volume() const { return lx * ly * height; }

  /// Lowest and highest allowed height of a sphere centre.
  [[nodiscard]] S z_min() const { return diameter / 2; }
  [[nodiscard]] S z_max() const { return height - diameter / 2; }

  /// True when a sphere centred at `p` lies between the plates (x and y are not checked: they
  /// wrap).
  [[nodiscard]] bool contains_center(const Vec3<S>& p) const {
    return p.z() >= z_min() && p.z() <= z_max();
  }

  /// The periodic image of the separation `d` that is shortest in x and y; z is unchanged.
  [[nodiscard]] Vec3<S> minimum_image(const Vec3<S>& d) const {
    return {detail::nearest_image(d.x(), lx), detail::nearest_image(d.y(), ly), d.z()};
  }

  /// `p` with x and y folded back into [0, lx) and [0, ly).
  [[nodiscard]] Vec3<S> wrap(const Vec3<S>& p) const {
    return {detail::fold_into_box(p.x(), lx), detail::fold_into_box(p.y(), ly), p.z()};
  }
};

}  // namespace granlayer

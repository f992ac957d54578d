#pragma once
/// \file
/// A fully periodic box: the bulk reference in which the engines are validated against the
/// hard-sphere equation of state.

#include <array>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/periodic_axis.hpp"

namespace granlayer {

/// A box of sides `lx` × `ly` × `lz`, periodic along all three axes.
template <class S = double>
struct PeriodicBox {
  using scalar_type = S;

  S lx = 0;           ///< Side along x (length units), > 0.
  S ly = 0;           ///< Side along y (length units), > 0.
  S lz = 0;           ///< Side along z (length units), > 0.
  S diameter = S(1);  ///< Sphere diameter σ (length units), > 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(lx, ly, lz, diameter);
  }

  static constexpr std::array<bool, 3> periodic{true, true, true};

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const {
    require_positive("diameter", diameter);
    require_positive("lx", lx);
    require_positive("ly", ly);
    require_positive("lz", lz);
  }

  [[nodiscard]] Vec3<S> lengths() const { return {lx, ly, lz}; }
  [[nodiscard]] S volume() const { return lx * ly * lz; }

  /// Every centre is allowed: there are no walls.
  [[nodiscard]] bool contains_center(const Vec3<S>&) const { return true; }

  /// The periodic image of the separation `d` that is shortest along every axis.
  [[nodiscard]] Vec3<S> minimum_image(const Vec3<S>& d) const {
    return {detail::nearest_image(d.x(), lx), detail::nearest_image(d.y(), ly),
            detail::nearest_image(d.z(), lz)};
  }

  /// `p` folded back into [0, lx) × [0, ly) × [0, lz).
  [[nodiscard]] Vec3<S> wrap(const Vec3<S>& p) const {
    return {detail::fold_into_box(p.x(), lx), detail::fold_into_box(p.y(), ly),
            detail::fold_into_box(p.z(), lz)};
  }
};

}  // namespace granlayer

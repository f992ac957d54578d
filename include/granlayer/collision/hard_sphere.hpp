#pragma once
/// \file
/// Smooth, frictionless hard spheres with constant normal restitution.

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// The hard-sphere collision rule: the normal part of the relative velocity is reversed and
/// multiplied by the restitution; the tangential part is kept (smooth spheres exert no friction).
template <class S = double>
struct HardSphereCollision {
  using scalar_type = S;

  S restitution = S(1);       ///< e between spheres, (0, 1]; 1 is elastic.
  S wall_restitution = S(1);  ///< e_wall between a sphere and a plate, (0, 1].
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(restitution, wall_restitution);
  }

  /// Throws ParameterError naming the restitution out of (0, 1].
  void validate() const {
    require_in_range("restitution", restitution, S(0), S(1), "(0, 1]");
    require_positive("restitution", restitution);
    require_in_range("wall_restitution", wall_restitution, S(0), S(1), "(0, 1]");
    require_positive("wall_restitution", wall_restitution);
  }

  /// Δv_i for spheres i, j of equal mass with unit normal `n` = r̂_ij and relative velocity
  /// `v_ij` = v_i − v_j; sphere j gets −Δv_i. Only called for approaching pairs (v_ij · n < 0).
  [[nodiscard]] Vec3<S> pair_velocity_change(const Vec3<S>& n, const Vec3<S>& v_ij) const {
    return (-(S(1) + restitution) / S(2) * n.dot(v_ij)) * n;
  }

  /// Δv of a sphere moving at `v` into a plate whose unit normal `n` points into the box.
  [[nodiscard]] Vec3<S> wall_velocity_change(const Vec3<S>& n, const Vec3<S>& v) const {
    return (-(S(1) + wall_restitution) * n.dot(v)) * n;
  }
};

}  // namespace granlayer

#pragma once
/// \file
/// Smooth, frictionless hard spheres with constant normal restitution: the
/// event-driven engine's default collision rule (an ImpulsiveCollision).

#include "granlayer/collision/impact.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// The normal part of the relative velocity is reversed and multiplied by the restitution; the
/// tangential part is kept (smooth spheres exert no friction). An impact the engine marks
/// elastic (the TC model, a global sink) is given restitution 1.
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

  /// Δv_i = −(1 + e) (m_j/M) (n·v_ij) n and Δv_j = −(m_i/m_j) Δv_i, M = m_i + m_j: the
  /// reduced mass μ = m_i m_j/M takes the impulse. The loss is −m_i Δv_i·(v_ij + (M/2m_j) Δv_i),
  /// which is (1 − e²) μ (n·v_ij)²/2. Unit masses compile to the shares 1/2, and to the same
  /// arithmetic as an equal-mass rule.
  template <class State>
  [[nodiscard]] GRANLAYER_INLINE PairChange<S> pair(const PairImpact<S, State>& impact) const {
    // The factor first: it is known before the impact's speed, off the dependency chain. The
    // change is filled member by member, which keeps it in registers in the engine's loop.
    const S total = impact.first_mass + impact.second_mass;
    const S first_share = impact.second_mass / total;
    const S second_share = impact.first_mass / total;
    const S reversal = impact.elastic ? S(-2) : -(S(1) + restitution);
    PairChange<S> change;
    change.first = (reversal * first_share * impact.normal_speed) * impact.normal;
    change.second = -((reversal * second_share * impact.normal_speed) * impact.normal);
    change.lost = -impact.first_mass *
                  change.first.dot(impact.velocity + change.first * (S(1) / (2 * first_share)));
    return change;
  }

  /// Δv = −(1 + e_wall)(n·v) n in the plate's frame.
  template <class State>
  [[nodiscard]] GRANLAYER_INLINE PlateChange<S> plate(const PlateImpact<S, State>& impact) const {
    const S factor = impact.elastic ? S(-2) : -(S(1) + wall_restitution);
    const Vec3<S>& v = impact.velocity;
    PlateChange<S> change;
    change.velocity = (factor * impact.normal_speed) * impact.normal;
    change.lost = S(0.5) * (v.squaredNorm() - (v + change.velocity).squaredNorm());
    return change;
  }
};

}  // namespace granlayer

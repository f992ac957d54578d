#pragma once
/// \file
/// What an event-driven engine tells a collision rule of one impact, and what the rule answers
/// (the ImpulsiveCollision concept, collision/concepts.hpp).
///
/// Velocities are in the engine's stored units: the real ones divided by `velocity_scale`,
/// which is 1 unless a dissipation policy rescales every velocity at once (GlobalSink). A rule
/// linear in the velocities (constant restitution) can ignore the scale; a rule that depends on
/// a speed (a restitution falling with impact speed) reads the real one as
/// `velocity_scale × |v|`. What a rule returns is in the units it was given.

#include <type_traits>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// The per-sphere state of a rule that keeps none: the engine then stores nothing for it.
struct NoSphereState {
  template <class Archive>
  void visit_state(Archive&) {}
};

namespace detail {
template <class Rule>
struct sphere_state_of {
  using type = NoSphereState;
};
template <class Rule>
  requires requires { typename Rule::sphere_state; }
struct sphere_state_of<Rule> {
  using type = typename Rule::sphere_state;
};
}  // namespace detail

/// The per-sphere state a collision rule asks the engine to keep (`Rule::sphere_state`: spins
/// of rough spheres, a collision count), or NoSphereState. Masses are the engine's: the impacts
/// carry them.
template <class Rule>
using sphere_state_t = typename detail::sphere_state_of<Rule>::type;

/// A collision between spheres i and j, as the engine hands it to the rule.
template <class S, class State = NoSphereState>
struct PairImpact {
  Vec3<S> normal;        ///< Unit normal r̂_ij, from j's centre to i's.
  Vec3<S> velocity;      ///< v_i − v_j of the centres, approaching: normal · velocity < 0.
  S normal_speed;        ///< normal · velocity, as the engine computed it (< 0).
  S velocity_scale;      ///< Real velocities are this times the ones given (> 0).
  Index first;           ///< i, in the caller's numbering of the spheres.
  Index second;          ///< j, likewise.
  /// m_i and m_j, in the scene's mass unit (1 for spheres all alike, where they compile to
  /// constants).
  S first_mass = S(1);
  S second_mass = S(1);
  /// The engine asks for an elastic collision: the TC model found either sphere collided less
  /// than t_c ago, or the dissipation policy keeps collisions elastic (a global sink).
  bool elastic;
  State& first_state;   ///< i's rule state, which the rule may change.
  State& second_state;  ///< j's rule state.
};

/// The rule's answer to a PairImpact.
template <class S>
struct PairChange {
  Vec3<S> first;   ///< Δv_i.
  Vec3<S> second;  ///< Δv_j: m_i Δv_i + m_j Δv_j = 0, momentum is conserved.
  /// Kinetic energy the impact took out, translation and whatever the rule's state carries
  /// (spin), in the impact's mass unit times the given velocity units squared; >= 0 up to
  /// rounding.
  S lost;
};

/// A sphere meeting a plate, in the plate's frame (the frame of a vibrated plate moves).
template <class S, class State = NoSphereState>
struct PlateImpact {
  Vec3<S> normal;    ///< Unit normal of the plate, pointing into the box.
  Vec3<S> velocity;  ///< The sphere's velocity relative to the plate, normal · velocity < 0.
  S normal_speed;    ///< normal · velocity, as the engine computed it (< 0).
  S velocity_scale;  ///< As for PairImpact.
  Index sphere;      ///< The sphere, in the caller's numbering.
  int plate;         ///< 0 the bottom plate, 1 the lid.
  bool elastic;      ///< The engine asks for an elastic collision (as for PairImpact).
  /// The normal speed the engine will send the sphere off with at least, whatever the rule
  /// answers (>= 0): the resting rule's hop on a plate under gravity or in motion, 0 at still
  /// plates without gravity. A rule with friction takes the normal impulse it caps the
  /// tangential one by from it.
  S least_rebound;
  State& state;      ///< The sphere's rule state.
};

/// The rule's answer to a PlateImpact (per unit mass of the sphere: a plate's impulse does not
/// depend on it).
template <class S>
struct PlateChange {
  Vec3<S> velocity;  ///< Δv of the sphere (the same in the plate's frame and the box's).
  S lost;            ///< Kinetic energy lost in the plate's frame, per unit mass, >= 0.
};

}  // namespace granlayer

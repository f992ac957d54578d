#pragma once
/// \file
/// Rough hard spheres: normal restitution e, tangential restitution β and,
/// when a friction coefficient is given, Walton's Coulomb cap (an ImpulsiveCollision that
/// keeps a spin per sphere). The arithmetic is collision/rough_impulse.hpp's.
///
/// Conventions. β is the ratio of the tangential contact-point velocity after to before,
/// with its sign: g_t' = −β g_t. β = −1 is smooth (spins untouched, the HardSphereCollision
/// rule), β = 1 perfectly rough (g_t reversed, no energy lost to it), β = 0 stops the contact
/// point. Huthmann & Zippelius (1997) and Luding et al. (1998) use the same β; DynamO's
/// "tangential elasticity" is −β. The moment of inertia is I = q m σ²/4, q = 2/5 for a solid
/// sphere (the default), 2/3 for a thin shell.
///
/// Walton's model (Walton 1993; Foerster, Louge, Chang & Allia 1994): with a finite friction
/// coefficient μ, the contact sticks with β (Walton's β₀) while the tangential impulse this
/// needs is at most μ times the normal one, and slides otherwise; μ = +inf (the default) is the
/// constant-β model.
///
/// Impacts the engine marks elastic (the TC model) are elastic and smooth: e = 1 and no
/// tangential impulse, so the spins are left as they are and no energy is lost; this bounds the
/// collision rate of a collapsing cluster as for smooth spheres.
///
/// Spins are stored as rim velocities u = (σ/2) ω (RoughSphereState), in velocity units, so
/// the rule needs no diameter; the engine converts them to angular velocities for output.

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "granlayer/collision/impact.hpp"
#include "granlayer/collision/rough_impulse.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// What the engine keeps per sphere for a rough rule: its spin, as the rim velocity
/// u = (σ/2) ω (velocity units).
struct RoughSphereState {
  Vec3<double> rim_velocity = Vec3<double>::Zero();
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(rim_velocity);
  }
};

namespace detail {
// μ >= 0, +inf allowed (no cap); NaN and negative values refused.
template <class S>
void require_friction(const char* name, S value) {
  if (!(value >= S(0))) {
    throw ParameterError(name, "granlayer: parameter '" + std::string(name) + "' = " +
                                   format_value(value) +
                                   " is out of range; allowed: [0, inf] (inf: no Coulomb cap)");
  }
}
}  // namespace detail

/// Rough spheres, of the masses the impacts carry (see the file comment for the conventions).
template <class S = double>
struct RoughHardSphereCollision {
  using scalar_type = S;
  using sphere_state = RoughSphereState;

  S restitution = S(1);                   ///< e between spheres, (0, 1].
  S wall_restitution = S(1);              ///< e_w at a plate, (0, 1].
  S tangential_restitution = S(-1);       ///< β between spheres, [−1, 1].
  S wall_tangential_restitution = S(-1);  ///< β_w at a plate, [−1, 1].
  /// μ between spheres, [0, inf]: finite selects Walton's model (sticking with β).
  S friction = std::numeric_limits<S>::infinity();
  S wall_friction = std::numeric_limits<S>::infinity();  ///< μ_w at a plate, [0, inf].
  S inertia = S(0.4);  ///< q in I = q m σ²/4, (0, 2/3]: 2/5 a solid sphere.

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(restitution, wall_restitution, tangential_restitution, wall_tangential_restitution,
            friction, wall_friction, inertia);
  }

  /// Throws ParameterError naming the first coefficient out of its range.
  void validate() const {
    require_in_range("restitution", restitution, S(0), S(1), "(0, 1]");
    require_positive("restitution", restitution);
    require_in_range("wall_restitution", wall_restitution, S(0), S(1), "(0, 1]");
    require_positive("wall_restitution", wall_restitution);
    require_in_range("tangential_restitution", tangential_restitution, S(-1), S(1), "[-1, 1]");
    require_in_range("wall_tangential_restitution", wall_tangential_restitution, S(-1), S(1),
                     "[-1, 1]");
    detail::require_friction("friction", friction);
    detail::require_friction("wall_friction", wall_friction);
    require_in_range("inertia", inertia, S(0), S(2) / S(3), "(0, 2/3] (2/5 a solid sphere)");
    require_positive("inertia", inertia);
  }

  /// Rotational kinetic energy of one sphere per unit of its mass: q |u|²/2 (I = q m σ_i²/4
  /// with the sphere's own diameter, u = (σ_i/2) ω).
  [[nodiscard]] S rotational_energy(const RoughSphereState& state) const {
    return S(0.5) * inertia * state.rim_velocity.squaredNorm();
  }

  template <class State>
  [[nodiscard]] GRANLAYER_INLINE PairChange<S> pair(const PairImpact<S, State>& impact) const {
    PairChange<S> change;
    if (impact.elastic) {
      const S total = impact.first_mass + impact.second_mass;
      change.first = (S(-2) * (impact.second_mass / total) * impact.normal_speed) * impact.normal;
      change.second = (S(2) * (impact.first_mass / total) * impact.normal_speed) * impact.normal;
      change.lost = S(0);
      return change;
    }
    Vec3<S>& u_i = impact.first_state.rim_velocity;
    Vec3<S>& u_j = impact.second_state.rim_velocity;
    const Vec3<S> contact = impact.velocity - (u_i + u_j).cross(impact.normal);
    // g_n: the spins add nothing along the normal.
    const S per_first_mass = S(1) / impact.first_mass;
    const S per_second_mass = S(1) / impact.second_mass;
    const RoughImpulse<S> j =
        rough_impulse(impact.normal, contact, impact.normal_speed,
                      {restitution, tangential_restitution, friction},
                      pair_compliance(per_first_mass, per_second_mass, inertia, inertia));
    // The impulse J at the contact point turns both rims the same way: Δu = −n × J_t/(q m).
    const Vec3<S> spin_change = impact.normal.cross(j.tangential) / -inertia;
    u_i += spin_change * per_first_mass;
    u_j += spin_change * per_second_mass;
    const Vec3<S> impulse = j.impulse(impact.normal);
    change.first = impulse * per_first_mass;
    change.second = -impulse * per_second_mass;
    change.lost = j.lost;
    return change;
  }

  template <class State>
  [[nodiscard]] GRANLAYER_INLINE PlateChange<S> plate(const PlateImpact<S, State>& impact) const {
    PlateChange<S> change;
    if (impact.elastic) {
      change.velocity = (S(-2) * impact.normal_speed) * impact.normal;
      change.lost = S(0);
      return change;
    }
    Vec3<S>& u = impact.state.rim_velocity;
    const Vec3<S> contact = impact.velocity - u.cross(impact.normal);
    // The resting rule will send the sphere off at least at `least_rebound`: the friction the
    // plate can exert follows the impulse it really gives.
    const RoughImpulse<S> j = rough_impulse(
        impact.normal, contact, impact.normal_speed,
        {wall_restitution, wall_tangential_restitution, wall_friction},
        plate_compliance(S(1), inertia), impact.least_rebound - impact.normal_speed);
    u += impact.normal.cross(j.tangential) / -inertia;
    change.velocity = j.impulse(impact.normal);
    change.lost = j.lost;
    return change;
  }
};

}  // namespace granlayer

#pragma once
/// \file
/// The impulse of one collision of rough hard spheres: normal restitution e, tangential
/// restitution β and, optionally, a Coulomb cap μ on the tangential impulse (Walton's model).
/// The rule's arithmetic, apart from the bodies it acts on, so that pairs, plates and later
/// unequal spheres share it.
///
/// Spins enter as *rim velocities* u = a ω (a the radius): the velocity of a sphere's surface,
/// relative to its centre, where the contact normal leaves it. In these units neither the
/// contact point's velocity nor the impulse's effect on a spin needs the radius:
///   contact point velocity of a pair  g = v_i − v_j − (u_i + u_j) × n   (n from j to i),
///   of a sphere at a plate            g = v − u × n                       (n into the box),
///   an impulse J on sphere i          Δv_i = J / m_i,  Δu_i = −(n × J) / (q_i m_i),
/// with I_i = q_i m_i a_i² (q = 2/5 a solid sphere, 2/3 a thin shell), and the rotational
/// energy is q m |u|² / 2. The contact point answers an impulse J = J_n n + J_t as
///   Δg = k_n J_n n + k_t J_t,  k_n = 1/m_i + 1/m_j,  k_t = k_n + 1/(q_i m_i) + 1/(q_j m_j)
/// (a plate: one sphere's terms only). The collision sets g_n' = −e g_n and g_t' = −β g_t, so
///   J_n = −(1 + e) g_n / k_n,   J_t = −(1 + β) g_t / k_t,
/// which conserve linear momentum and the angular momentum about the contact point. With a
/// finite μ the contact sticks (β) only while |J_t| ≤ μ J_n; otherwise it slides, with
/// |J_t| = μ J_n along −g_t, which is an effective β' = −1 + μ J_n k_t / |g_t| between −1 and β.
/// The kinetic energy lost, translation and rotation, is
///   (1 − e²) g_n² / (2 k_n) + (1 − β'²) |g_t|² / (2 k_t).

#include <cmath>

#include "granlayer/core/config.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// How readily the contact point's relative velocity answers an impulse (the inverse effective
/// masses k_n, k_t of the file comment).
template <class S>
struct ContactCompliance {
  S normal;      ///< k_n = 1/m_i + 1/m_j (1/m at a plate).
  S tangential;  ///< k_t = k_n + 1/(q_i m_i) + 1/(q_j m_j) (one sphere's terms at a plate).
};

/// Two spheres of inverse masses `inverse_mass_i`, `inverse_mass_j` and inertia factors q_i, q_j.
template <class S>
[[nodiscard]] constexpr ContactCompliance<S> pair_compliance(S inverse_mass_i, S inverse_mass_j,
                                                             S inertia_i, S inertia_j) {
  const S normal = inverse_mass_i + inverse_mass_j;
  return {normal, normal + inverse_mass_i / inertia_i + inverse_mass_j / inertia_j};
}

/// A sphere and a plate of infinite mass.
template <class S>
[[nodiscard]] constexpr ContactCompliance<S> plate_compliance(S inverse_mass, S inertia) {
  return {inverse_mass, inverse_mass + inverse_mass / inertia};
}

/// The coefficients of one kind of contact (between spheres, or at a plate).
template <class S>
struct RoughContactLaw {
  S restitution;             ///< e, (0, 1].
  S tangential_restitution;  ///< β, [−1, 1]: −1 smooth, 1 perfectly rough.
  S friction;                ///< μ >= 0; +inf: no cap (constant β).
};

/// The impulse on the first body, J = J_n n + J_t (j, or the plate, gets −J), and the energy
/// it takes out. The parts are kept apart: only J_t turns spins, and n × J_t is exactly zero
/// for a smooth contact, where n × (J_n n) would leave rounding.
template <class S>
struct RoughImpulse {
  S normal;            ///< J_n >= 0.
  Vec3<S> tangential;  ///< J_t, across the normal.
  S lost;              ///< Kinetic energy lost, translation and rotation, in the masses' units.
  [[nodiscard]] Vec3<S> impulse(const Vec3<S>& n) const { return normal * n + tangential; }
};

/// The impulse of a contact of normal `normal` at whose point the relative velocity is
/// `contact_velocity` (approaching: g_n = normal · contact_velocity < 0, passed as
/// `normal_speed`). `least_normal_impulse` raises the normal impulse the Coulomb cap is taken
/// from, when the engine will push harder than the restitution does (a sphere resting on a
/// plate: the resting rule); 0 otherwise.
template <class S>
[[nodiscard]] GRANLAYER_INLINE RoughImpulse<S> rough_impulse(const Vec3<S>& normal,
                                                             const Vec3<S>& contact_velocity,
                                                             S normal_speed,
                                                             const RoughContactLaw<S>& law,
                                                             const ContactCompliance<S>& k,
                                                             S least_normal_impulse = S(0)) {
  const Vec3<S> slip = contact_velocity - normal_speed * normal;  // g_t
  const S normal_impulse = -(S(1) + law.restitution) * normal_speed / k.normal;
  Vec3<S> tangential = (-(S(1) + law.tangential_restitution) / k.tangential) * slip;
  // The cap compares squares, so a sticking contact needs no square root; μ = +inf never caps.
  const S pressed = normal_impulse > least_normal_impulse ? normal_impulse : least_normal_impulse;
  const S cap = law.friction * pressed;
  const S squared = tangential.squaredNorm();
  if (squared > cap * cap) tangential *= cap / std::sqrt(squared);
  RoughImpulse<S> result;
  result.normal = normal_impulse;
  result.tangential = tangential;
  result.lost = S(0.5) * (S(1) - law.restitution * law.restitution) * normal_speed * normal_speed /
                    k.normal -
                tangential.dot(slip + (S(0.5) * k.tangential) * tangential);
  return result;
}

}  // namespace granlayer

#pragma once
/// \file
/// The linear spring-dashpot contact solved exactly: restitution and contact time from the
/// stiffness and damping, and the inverse, so a scene can be set by (e, t_c).
///
/// With all parameters per unit mass (force = m Y δ − m γ δ̇), the overlap δ of a contact obeys
///   two equal spheres (reduced mass m/2):  δ̈ + 2γ δ̇ + 2Y δ = 0,
///   a sphere on an immovable plate:        δ̈ +  γ δ̇ +  Y δ = 0.
/// Both are δ̈ + 2ζω₀ δ̇ + ω₀² δ = 0 with ω₀² = c Y and 2ζω₀ = c γ (c = 2 for a pair, 1 for a
/// plate). The contact lasts half a damped period, t_c = π / √(ω₀² − (cγ/2)²), and the normal
/// velocity comes out scaled by e = exp(−(cγ/2) t_c). The force is not clipped: near the end of
/// a contact the dashpot pulls, as in the paper (e = 0.8688 and 0.905 for its parameters).

#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Which contact a relation refers to: the reduced mass differs.
enum class ContactPartner {
  sphere,  ///< two equal spheres: reduced mass m/2
  plate,   ///< a sphere on a plate of infinite mass
};

/// Stiffness and damping of one normal contact, per unit sphere mass.
template <class S = double>
struct NormalContact {
  S young = S(0);    ///< Y (1/time²): restoring force per unit mass and unit overlap, > 0.
  S damping = S(0);  ///< γ_n (1/time): damping force per unit mass and unit normal speed, >= 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(young, damping);
  }
};

namespace detail {
template <class S>
constexpr S reduced_mass_factor(ContactPartner partner) {
  return partner == ContactPartner::sphere ? S(2) : S(1);
}
}  // namespace detail

/// Throws ParameterError, naming the damping as `damping_name`, when the contact is overdamped
/// (no rebound: 4Y ≤ cγ², c = 2 for spheres, 1 for a plate).
template <class S>
void require_underdamped(const NormalContact<S>& law, ContactPartner partner,
                         std::string_view damping_name) {
  const S c = detail::reduced_mass_factor<S>(partner);
  const S half_rate = c * law.damping / 2;
  if (!(c * law.young - half_rate * half_rate > S(0))) {
    throw ParameterError(damping_name,
                         "granlayer: parameter '" + std::string(damping_name) + "' = " +
                             detail::format_value(law.damping) +
                             " overdamps the contact; allowed: < " +
                             detail::format_value(2 * std::sqrt(law.young / c)) +
                             " (= 2 sqrt(Y/c), c = 2 between spheres, 1 at a plate)");
  }
}

/// Duration of a binary contact (time units). Throws ParameterError when it is overdamped.
template <class S>
S contact_time(const NormalContact<S>& law, ContactPartner partner) {
  require_underdamped(law, partner, "damping");
  const S c = detail::reduced_mass_factor<S>(partner);
  const S half_rate = c * law.damping / 2;
  return std::numbers::pi_v<S> / std::sqrt(c * law.young - half_rate * half_rate);
}

/// Normal coefficient of restitution of a binary contact, in (0, 1].
template <class S>
S restitution(const NormalContact<S>& law, ContactPartner partner) {
  const S c = detail::reduced_mass_factor<S>(partner);
  return std::exp(-c * law.damping / 2 * contact_time(law, partner));
}

/// Tangential restitution β (g_t' = −β g_t, collision/rough_hard_sphere.hpp's convention) of
/// a binary contact of `law` with a viscous shear force −m γ_s v_t (`shear` = γ_s per unit mass;
/// v_t the contact point's tangential velocity, spin included) between spheres of moment of
/// inertia I = q m σ²/4 (`inertia` = q; the soft engine's spheres are solid, 2/5). The force
/// acts on both centres and, through the arm σ/2, on both spins: the slip decays as
/// dv_t/dt = −c (1 + 1/q) γ_s v_t (c = 2 between spheres, 1 at a plate; 7 γ_s for a solid pair)
/// for the normal contact's duration t_c, so β = −exp(−c (1 + 1/q) γ_s t_c). This neglects the
/// turn of the normal during the contact, of order |v_t| t_c / σ.
template <class S>
S tangential_restitution(const NormalContact<S>& law, S shear, ContactPartner partner,
                         S inertia = S(0.4)) {
  const S c = detail::reduced_mass_factor<S>(partner);
  return -std::exp(-c * (S(1) + S(1) / inertia) * shear * contact_time(law, partner));
}

/// The stiffness and damping that give restitution `e` ∈ (0, 1] and contact time `t_c` > 0:
/// the inverse of `restitution` and `contact_time`.
template <class S>
NormalContact<S> contact_from_restitution(S e, S t_c, ContactPartner partner) {
  require_in_range("restitution", e, S(0), S(1), "(0, 1]");
  require_positive("restitution", e);
  require_positive("contact_time", t_c);
  const S c = detail::reduced_mass_factor<S>(partner);
  const S half_rate = -std::log(e) / t_c;  // cγ/2
  const S omega = std::numbers::pi_v<S> / t_c;
  return {.young = (omega * omega + half_rate * half_rate) / c, .damping = 2 * half_rate / c};
}

}  // namespace granlayer

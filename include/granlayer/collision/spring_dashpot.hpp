#pragma once
/// \file
/// Linear spring-dashpot contacts for soft spheres: a restoring force Y m δ along the normal,
/// normal damping −γ_n m v_n, and (rough spheres) a viscous shear force −γ_s m v_t, where v_t is
/// the tangential relative velocity at the contact point, spin included. Sphere–sphere and
/// sphere–plate contacts each have their own parameters. All forces are per unit sphere mass.
/// No static friction and no tangential spring: the paper's model.

#include <algorithm>
#include <cmath>
#include <limits>

#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

namespace detail {

template <class S>
void validate_normal(const NormalContact<S>& law, ContactPartner partner, const char* young_name,
                     const char* damping_name) {
  require_positive(young_name, law.young);
  require_in_range(damping_name, law.damping, S(0), std::numeric_limits<S>::max(), "[0, inf)");
  require_underdamped(law, partner, damping_name);
}

// The largest stable step of velocity Verlet on one binary contact. The dashpots see the
// velocity of the half step before, so on δ'' = −ω² δ − λ δ' a step maps (δ_n, v_{n−1/2}) by a
// matrix of trace 2 − (ω dt)² − λ dt and determinant 1 − λ dt. Both eigenvalues lie inside
// the unit circle iff (ω dt)² + 2λ dt < 4: dt < 4 / (λ + √(λ² + 4ω²)), which is 2/ω undamped
// and falls to 0.83/ω near critical damping (λ = 2ω), where the contact lasts many times 1/ω.
template <class S>
S oscillation_step(S omega2, S rate) {
  return S(4) / (rate + std::sqrt(rate * rate + 4 * omega2));
}

// The slip of a sliding contact decays as s' = −μ s, stepped as s ← (1 − μ dt) s: stable iff
// dt < 2/μ.
template <class S>
S slip_step(S rate) {
  return rate > 0 ? S(2) / rate : std::numeric_limits<S>::infinity();
}

// The smallest of the four bounds of a spring-dashpot law: the pair's spring-dashpot
// (ω² = 2Y, λ = 2γ_n: reduced mass m/2), the plate's (Y_w, γ_nw), the slip of a pair (μ = 7γ_s
// with spin: 2γ_s from the two spheres' translation and 5γ_s from their spin, as I = mσ²/10;
// 2γ_s without spin) and at a plate (μ = 3.5γ_sw, or γ_sw). A sphere held by several contacts
// at once has stiffer modes than one contact (a compressed chain 2ω): the bound is necessary,
// and k = 50 steps per contact keep a wide margin.
template <class S>
StepLimit<S> spring_dashpot_step_limit(const NormalContact<S>& sphere, const NormalContact<S>& plate,
                                       S shear, S plate_shear, bool rotates) {
  const S spin_share = rotates ? S(1) : S(0);
  const StepLimit<S> limits[4] = {
      {oscillation_step(2 * sphere.young, 2 * sphere.damping),
       "4/(2 gamma_n + sqrt((2 gamma_n)^2 + 8Y)) of a sphere-sphere contact"},
      {oscillation_step(plate.young, plate.damping),
       "4/(gamma_nw + sqrt(gamma_nw^2 + 4Y_w)) of a sphere-plate contact"},
      {slip_step((2 + 5 * spin_share) * shear),
       rotates ? "2/(7 gamma_s) of the slip between spheres" : "2/(2 gamma_s) of the slip between spheres"},
      {slip_step((1 + S(2.5) * spin_share) * plate_shear),
       rotates ? "2/(3.5 gamma_sw) of the slip at a plate" : "2/gamma_sw of the slip at a plate"},
  };
  StepLimit<S> tightest = limits[0];
  for (const StepLimit<S>& limit : limits) {
    if (limit.dt < tightest.dt) tightest = limit;
  }
  return tightest;
}

}  // namespace detail

/// Rough spheres: normal spring-dashpot plus viscous shear. The parameters a scene leaves at
/// zero are refused by `validate()`; `paper()` gives the values of the reference paper.
template <class S = double>
struct SpringDashpot {
  using scalar_type = S;
  /// The contact exerts a tangential force, so spheres need spin to follow it.
  static constexpr bool has_shear = true;

  NormalContact<S> sphere;  ///< Between two spheres: Y (1/time²), γ_n (1/time).
  S shear = S(0);           ///< γ_s between two spheres (1/time), >= 0.
  NormalContact<S> plate;   ///< Between a sphere and a plate: Y_w, γ_nw.
  S plate_shear = S(0);     ///< γ_sw between a sphere and a plate (1/time), >= 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(sphere, shear, plate, plate_shear);
  }

  /// The reference paper's contacts, in SI units: Y = Y_w = 1e7 s⁻², every γ = 200 s⁻¹.
  static constexpr SpringDashpot paper() {
    return {.sphere = {S(1e7), S(200)}, .shear = S(200), .plate = {S(1e7), S(200)},
            .plate_shear = S(200)};
  }

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const {
    detail::validate_normal(sphere, ContactPartner::sphere, "young", "gamma_n");
    detail::validate_normal(plate, ContactPartner::plate, "wall_young", "wall_gamma_n");
    require_in_range("gamma_s", shear, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    require_in_range("wall_gamma_s", plate_shear, S(0), std::numeric_limits<S>::max(),
                     "[0, inf)");
  }

  /// The pair law prepared for a force pass with spheres of diameter `sigma`.
  [[nodiscard]] SpringDashpotPairKernel<S, true> pair_kernel(S sigma) const {
    return {sphere, shear, sigma};
  }
  /// The plate law prepared likewise.
  [[nodiscard]] SpringDashpotPlateKernel<S, true> plate_kernel(S sigma) const {
    return {plate, plate_shear, sigma};
  }
  /// Elastic energy per unit mass stored in a sphere–sphere contact of overlap δ: Y δ²/2.
  [[nodiscard]] S pair_energy(S overlap) const { return sphere.young * overlap * overlap / 2; }
  /// The same in a sphere–plate contact: Y_w δ²/2.
  [[nodiscard]] S plate_energy(S overlap) const { return plate.young * overlap * overlap / 2; }
  /// The largest stable time step, spheres with spin (`rotates`) or without.
  [[nodiscard]] StepLimit<S> step_limit(bool rotates) const {
    return detail::spring_dashpot_step_limit(sphere, plate, shear, plate_shear, rotates);
  }

  /// The shorter of the two binary contact times: the one the time step must resolve.
  [[nodiscard]] S contact_time() const {
    return std::min(granlayer::contact_time(sphere, ContactPartner::sphere),
                    granlayer::contact_time(plate, ContactPartner::plate));
  }
};

/// Smooth soft spheres: the normal spring-dashpot alone. Spheres exert no torque on one another,
/// so a scene with these contacts needs no spin.
template <class S = double>
struct SmoothSpringDashpot {
  using scalar_type = S;
  static constexpr bool has_shear = false;

  NormalContact<S> sphere;  ///< Between two spheres: Y (1/time²), γ_n (1/time).
  NormalContact<S> plate;   ///< Between a sphere and a plate: Y_w, γ_nw.

  /// The reference paper's normal contacts (SpringDashpot::paper() without its shear).
  static constexpr SmoothSpringDashpot paper() {
    const SpringDashpot<S> rough = SpringDashpot<S>::paper();
    return {.sphere = rough.sphere, .plate = rough.plate};
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(sphere, plate);
  }

  void validate() const {
    detail::validate_normal(sphere, ContactPartner::sphere, "young", "gamma_n");
    detail::validate_normal(plate, ContactPartner::plate, "wall_young", "wall_gamma_n");
  }

  [[nodiscard]] SpringDashpotPairKernel<S, false> pair_kernel(S sigma) const {
    return {sphere, S(0), sigma};
  }
  [[nodiscard]] SpringDashpotPlateKernel<S, false> plate_kernel(S sigma) const {
    return {plate, S(0), sigma};
  }
  [[nodiscard]] S pair_energy(S overlap) const { return sphere.young * overlap * overlap / 2; }
  [[nodiscard]] S plate_energy(S overlap) const { return plate.young * overlap * overlap / 2; }
  [[nodiscard]] StepLimit<S> step_limit(bool rotates) const {
    return detail::spring_dashpot_step_limit(sphere, plate, S(0), S(0), rotates);
  }

  [[nodiscard]] S contact_time() const {
    return std::min(granlayer::contact_time(sphere, ContactPartner::sphere),
                    granlayer::contact_time(plate, ContactPartner::plate));
  }
};

}  // namespace granlayer

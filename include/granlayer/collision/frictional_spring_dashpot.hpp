#pragma once
/// \file
/// Spring-dashpot contacts with Coulomb friction and a tangential spring: the paper's law
/// (collision/spring_dashpot.hpp) plus static friction, an option for scenes that want it.
/// Each contact remembers its accumulated tangential displacement ξ (the engine keeps it per
/// pair and per sphere and plate, carries it across list rebuilds and checkpoints it); the
/// tangential force is F_t = −k_t ξ − γ_s v_t, capped at |F_t| <= μ |F_n|
/// (collision/frictional_kernels.hpp has the step). All parameters are per unit sphere mass.
///
/// The convention is LAMMPS's `pair gran/hooke/history Kn Kt gamma_n gamma_t xmu dampflag`
/// (and `fix wall/gran hooke/history` at the plates), with forces per unit mass. For spheres of
/// mass m (LAMMPS's m_eff is m/2 for a pair and m at a wall):
/// | here        | LAMMPS, pairs          | LAMMPS, wall              |
/// |-------------|------------------------|---------------------------|
/// | Y, Y_w      | Kn = m Y               | Kn = m Y_w                |
/// | k_t, k_tw   | Kt = m k_t             | Kt = m k_tw               |
/// | γ_n, γ_nw   | gamma_n = 2 γ_n        | gamma_n = γ_nw            |
/// | γ_s, γ_sw   | gamma_t = 2 γ_s        | gamma_t = γ_sw            |
/// | μ, μ_w      | xmu = μ                | xmu = μ_w                 |
/// dampflag = 1 (the tangential dashpot on; γ_s = 0 is dampflag = 0). As in LAMMPS, the cap
/// bounds by the whole normal force, spring and dashpot, |F_n| (the dashpot may pull), ξ is
/// projected into the present tangent plane each step (not rotated: it shortens as the plane
/// turns), it restarts at zero when a contact opens, and at the cap it is set so that
/// −k_t ξ − γ_s v_t is the capped force. Between spheres the contact point is the middle of
/// the overlap (LAMMPS's lever for the torque; collision/frictional_kernels.hpp says where
/// LAMMPS differs). LAMMPS's usual k_t = 2/7 Y (its `Kt NULL`) gives the
/// tangential oscillation of a pair, 7 k_t, the frequency of the normal one, 2Y (see
/// step_limit); `with_friction` takes it as the default.

#include <algorithm>
#include <limits>

#include "granlayer/collision/frictional_kernels.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/error.hpp"

namespace granlayer {

/// Rough spheres with friction: normal spring-dashpot, tangential spring and shear, Coulomb
/// cap. A scene with these contacts needs spin (the engine refuses a store without it) and
/// runs on one thread (the engine refuses more: the threads' lists do not carry ξ).
template <class S = double>
struct FrictionalSpringDashpot {
  using scalar_type = S;
  static constexpr bool has_shear = true;
  /// The tangential force acts through the contact point: without spin a sphere could not
  /// roll, and its friction would be that of a block (TimeSteppedEngine refuses the scene).
  static constexpr bool needs_spin = true;

  NormalContact<S> sphere;              ///< Between two spheres: Y (1/time²), γ_n (1/time).
  S shear = S(0);                       ///< γ_s between two spheres (1/time), >= 0.
  S tangential_stiffness = S(0);        ///< k_t between two spheres (1/time²), >= 0.
  S friction = S(0.5);                  ///< μ between two spheres, >= 0; default 0.5.
  NormalContact<S> plate;               ///< Between a sphere and a plate: Y_w, γ_nw.
  S plate_shear = S(0);                 ///< γ_sw (1/time), >= 0.
  S plate_tangential_stiffness = S(0);  ///< k_tw (1/time²), >= 0.
  S plate_friction = S(0.5);            ///< μ_w, >= 0; default 0.5.

  /// `viscous`'s contacts with friction μ between spheres and μ_w at the plates, and LAMMPS's
  /// usual tangential springs, k_t = 2/7 Y and k_tw = 2/7 Y_w.
  static constexpr FrictionalSpringDashpot with_friction(const SpringDashpot<S>& viscous, S mu,
                                                         S mu_wall) {
    return {.sphere = viscous.sphere,
            .shear = viscous.shear,
            .tangential_stiffness = S(2) / S(7) * viscous.sphere.young,
            .friction = mu,
            .plate = viscous.plate,
            .plate_shear = viscous.plate_shear,
            .plate_tangential_stiffness = S(2) / S(7) * viscous.plate.young,
            .plate_friction = mu_wall};
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(sphere, shear, tangential_stiffness, friction, plate, plate_shear,
            plate_tangential_stiffness, plate_friction);
  }

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const {
    constexpr S most = std::numeric_limits<S>::max();
    detail::validate_normal(sphere, ContactPartner::sphere, "young", "gamma_n");
    detail::validate_normal(plate, ContactPartner::plate, "wall_young", "wall_gamma_n");
    require_in_range("gamma_s", shear, S(0), most, "[0, inf)");
    require_in_range("wall_gamma_s", plate_shear, S(0), most, "[0, inf)");
    require_in_range("tangential_stiffness", tangential_stiffness, S(0), most, "[0, inf)");
    require_in_range("wall_tangential_stiffness", plate_tangential_stiffness, S(0), most,
                     "[0, inf)");
    require_in_range("mu", friction, S(0), most, "[0, inf)");
    require_in_range("mu_wall", plate_friction, S(0), most, "[0, inf)");
  }

  /// The pair law prepared for a force pass with spheres of diameter `sigma` and step `dt`
  /// (0: a pass that evaluates the present state and leaves every ξ as it is).
  [[nodiscard]] FrictionalPairKernel<S> pair_kernel(S sigma, S dt) const {
    return {sphere, shear, tangential_stiffness, friction,
            detail::shear_over_stiffness(shear, tangential_stiffness), sigma,
            S(10) / (sigma * sigma), dt};
  }
  /// The plate law prepared likewise.
  [[nodiscard]] FrictionalPlateKernel<S> plate_kernel(S sigma, S dt) const {
    return {plate, plate_shear, plate_tangential_stiffness, plate_friction,
            detail::shear_over_stiffness(plate_shear, plate_tangential_stiffness), sigma,
            S(5) / sigma, dt};
  }
  /// Elastic energy per unit mass stored in the normal spring of a sphere–sphere contact of
  /// overlap δ: Y δ²/2 (the tangential spring's k_t|ξ|²/2 is not counted).
  [[nodiscard]] S pair_energy(S overlap) const { return sphere.young * overlap * overlap / 2; }
  /// The same at a plate: Y_w δ²/2.
  [[nodiscard]] S plate_energy(S overlap) const { return plate.young * overlap * overlap / 2; }

  /// The largest stable time step, spheres with spin (`rotates`) or without: the normal
  /// bounds of SpringDashpot and, in place of its slip bounds, the tangential oscillations.
  ///
  /// The tangential mode of a pair: F_t = −m k_t ξ on i and its negative on j, through contact
  /// points σ/2 from the centres, so d(v_i − v_j)/dt = −2 k_t ξ and each spin gains
  /// α = −(5/σ) n × F_t/m (I = q m (σ/2)², q = 2/5). The contact point's tangential velocity,
  /// v_t = v_i − v_j − (σ/2)(ω_i + ω_j) × n, then changes at −2 k_t ξ (1 + 1/q) = −7 k_t ξ: with
  /// ξ' = v_t, an oscillation ξ'' = −7 k_t ξ − 7 γ_s ξ' (2 k_t and 2 γ_s without spin). At a
  /// plate (mass m, not m/2) the factor is 1 + 1/q = 7/2: 3.5 k_tw and 3.5 γ_sw (k_tw, γ_sw).
  /// ξ is stepped as the normal overlap is, by the half-step velocity, so the same bound
  /// 4/(λ + √(λ² + 4ω²)) holds; with k_t = 0 it is SpringDashpot's slip bound 2/λ. (A pair's
  /// lever is r/2 < σ/2, which makes its spin factor smaller: the bound is on the safe side.)
  [[nodiscard]] StepLimit<S> step_limit(bool rotates) const {
    const S pair_factor = rotates ? S(7) : S(2);
    const S plate_factor = rotates ? S(3.5) : S(1);
    const StepLimit<S> limits[4] = {
        {detail::oscillation_step(2 * sphere.young, 2 * sphere.damping),
         "4/(2 gamma_n + sqrt((2 gamma_n)^2 + 8Y)) of a sphere-sphere contact"},
        {detail::oscillation_step(plate.young, plate.damping),
         "4/(gamma_nw + sqrt(gamma_nw^2 + 4Y_w)) of a sphere-plate contact"},
        {detail::oscillation_step(pair_factor * tangential_stiffness, pair_factor * shear),
         rotates ? "4/(7 gamma_s + sqrt((7 gamma_s)^2 + 28 k_t)) of the tangential spring "
                   "between spheres"
                 : "4/(2 gamma_s + sqrt((2 gamma_s)^2 + 8 k_t)) of the tangential spring "
                   "between spheres"},
        {detail::oscillation_step(plate_factor * plate_tangential_stiffness,
                                  plate_factor * plate_shear),
         rotates ? "4/(3.5 gamma_sw + sqrt((3.5 gamma_sw)^2 + 14 k_tw)) of the tangential "
                   "spring at a plate"
                 : "4/(gamma_sw + sqrt(gamma_sw^2 + 4 k_tw)) of the tangential spring at a "
                   "plate"},
    };
    StepLimit<S> tightest = limits[0];
    for (const StepLimit<S>& limit : limits) {
      if (limit.dt < tightest.dt) tightest = limit;
    }
    return tightest;
  }

  /// The shorter of the two binary contact times of the normal law.
  [[nodiscard]] S contact_time() const {
    return std::min(granlayer::contact_time(sphere, ContactPartner::sphere),
                    granlayer::contact_time(plate, ContactPartner::plate));
  }
};

}  // namespace granlayer

#pragma once
/// \file
/// The frictional spring-dashpot contact as the time-stepped engine evaluates it
/// (FrictionalSpringDashpot hands these out): the normal spring-dashpot, and along the tangent
/// a spring on the contact's accumulated tangential displacement ξ plus the viscous shear,
/// capped by Coulomb's law. Each contact's ξ is its history, kept by the engine and passed in;
/// the kernel integrates it, keeps it in the tangent plane and shortens it at the cap. Every
/// force is per unit sphere mass; every angular acceleration is torque per moment of inertia,
/// I = m σ² / 10 (solid spheres).
///
/// Per contact, with v_t the tangential velocity of the contact point (spin included, the
/// half-step velocities the dashpots see) and F_n the normal force, spring and dashpot:
///   ξ ← ξ + v_t dt, then ξ ← ξ − (ξ·n) n            (dt = 0: ξ left as it is)
///   F_t = −k_t ξ − γ_s v_t, and if |F_t| > μ |F_n|:
///     F_t ← (μ |F_n| / |F_t|) F_t, and ξ set so that −k_t ξ − γ_s v_t is that capped force.
/// This is LAMMPS's `pair gran/hooke/history` step by step (collision/frictional_spring_dashpot.hpp
/// maps the parameters), with two differences. A capped contact whose ξ is still zero: LAMMPS
/// drops its tangential force for that step, here it is capped like any other. And between
/// spheres the contact point is the middle of the overlap, r/2 from each centre, for the
/// torque (as LAMMPS) and for the contact point's velocity (LAMMPS takes σ/2 there): the
/// torques then balance the tangential forces' moment exactly, so a pair conserves angular
/// momentum, and the tangential force's power is F_t·v_t, what the kernel reports. At a plate
/// the lever is σ/2, as in SpringDashpot.

#include <cmath>

#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/collision/restitution.hpp"

namespace granlayer {

namespace detail {

/// γ_s / k_t, the lag of the spring behind the dashpot at the cap; 0 without a spring.
template <class S>
constexpr S shear_over_stiffness(S shear, S stiffness) {
  return stiffness > S(0) ? shear / stiffness : S(0);
}

/// The Coulomb cap on a tangential force `ft` (n scalars) of a contact with normal force
/// `normal` and tangential velocity `vt`: when |ft| > `friction` |normal|, ft is scaled down to
/// that bound and the displacement `xi` set so that the spring and the dashpot give the capped
/// force. `shear_over_stiffness` = γ_s / k_t (0 without a spring: ξ then scales with the force).
template <class S, int N>
inline void coulomb_cap(S* ft, S* xi, const S* vt, S normal, S friction,
                        S shear_over_stiffness) {
  S ft2 = 0;
  for (int c = 0; c < N; ++c) ft2 += ft[c] * ft[c];
  const S bound = friction * std::abs(normal);
  // Selects, not a branch: whether a contact slips changes from contact to contact, and a
  // mispredicted branch costs more than the few operations both ways. Below the cap ξ and the
  // force stay as they are, bit for bit (a scale of 1 is exact).
  const bool slips = ft2 > bound * bound;
  const S capped_scale = bound / std::sqrt(ft2);  // unused (inf or NaN) when ft2 = 0
  const S scale = slips ? capped_scale : S(1);
  for (int c = 0; c < N; ++c) {
    const S lag = shear_over_stiffness * vt[c];
    const S held = scale * (xi[c] + lag) - lag;
    xi[c] = slips ? held : xi[c];
    ft[c] *= scale;
  }
}

}  // namespace detail

/// The pair kernel of the frictional law, prepared for one force pass of step `dt`.
template <class S>
struct FrictionalPairKernel {
  NormalContact<S> law;      // Y, γ_n
  S shear;                   // γ_s
  S stiffness;               // k_t
  S friction;                // μ
  S shear_over_stiffness;    // γ_s / k_t, 0 when k_t = 0
  S diameter;
  S spin_per_lever;          // m/I = 10/σ²: α = −(m/I) ℓ n × F_t with lever ℓ = r/2
  S dt;                      // ξ grows by v_t dt; 0 leaves it

  /// One pair. `d` = r_i − r_j with |d|² = `r2` < σ²; `dv` = v_i − v_j; `spin_sum` = ω_i + ω_j
  /// (read only if `Rotates`); `xi` the pair's ξ, 3 scalars, oriented as v_i − v_j (zero for
  /// a new contact), updated here. Contact point velocity: v_i − v_j − (r/2)(ω_i + ω_j) × n.
  template <bool Rotates, bool Dissipation>
  void apply(const S* d, S r2, const S* dv, const S* spin_sum, S* xi,
             ContactResult<S>& out) const {
    // 1/r² and r side by side (both in the divider, pipelined), 1/r from them.
    const S inv_r2 = S(1) / r2;
    const S r = std::sqrt(r2);
    const S inv_r = r * inv_r2;
    const S n[3] = {d[0] * inv_r, d[1] * inv_r, d[2] * inv_r};
    const S vn = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
    S vt[3] = {dv[0] - vn * n[0], dv[1] - vn * n[1], dv[2] - vn * n[2]};
    const S lever = r / 2;
    if constexpr (Rotates) {
      const S* w = spin_sum;
      const S half = lever;
      vt[0] -= half * (w[1] * n[2] - w[2] * n[1]);
      vt[1] -= half * (w[2] * n[0] - w[0] * n[2]);
      vt[2] -= half * (w[0] * n[1] - w[1] * n[0]);
    }
    const S normal = law.young * (diameter - r) - law.damping * vn;
    if (dt != S(0)) {
      for (int c = 0; c < 3; ++c) xi[c] += vt[c] * dt;
      // The contact's tangent plane turns as the pair rolls round each other: ξ follows it.
      const S off_plane = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
      for (int c = 0; c < 3; ++c) xi[c] -= off_plane * n[c];
    }
    S ft[3];
    for (int c = 0; c < 3; ++c) ft[c] = -stiffness * xi[c] - shear * vt[c];
    detail::coulomb_cap<S, 3>(ft, xi, vt, normal, friction, shear_over_stiffness);
    for (int c = 0; c < 3; ++c) out.force[c] = normal * n[c] + ft[c];
    if constexpr (Dissipation) {
      out.dissipated_normal = law.damping * vn * vn;
      // What the tangential force takes from the relative motion: the dashpot's and the
      // slip's losses, and what the tangential spring stores (given back as it relaxes).
      out.dissipated_tangential = -(ft[0] * vt[0] + ft[1] * vt[1] + ft[2] * vt[2]);
    }
    if constexpr (Rotates) {
      // α_i = α_j = −(m/I)(r/2) n × F_t: the contact point is r/2 from each centre.
      const S rate = spin_per_lever * lever;
      out.spin_up[0] = -rate * (n[1] * ft[2] - n[2] * ft[1]);
      out.spin_up[1] = -rate * (n[2] * ft[0] - n[0] * ft[2]);
      out.spin_up[2] = -rate * (n[0] * ft[1] - n[1] * ft[0]);
    } else {
      (void)lever;
    }
  }
};

/// The plate kernel of the frictional law: Y_w, γ_nw, γ_sw, k_tw, μ_w, for a pass of step `dt`.
template <class S>
struct FrictionalPlateKernel {
  NormalContact<S> law;
  S shear;
  S stiffness;
  S friction;
  S shear_over_stiffness;
  S diameter;
  S spin_rate;  // 5/σ
  S dt;

  /// One sphere on the plate with normal `up` ẑ (up = +1 bottom, −1 lid), overlap > 0,
  /// velocity `v`, spin `w` (read only if `Rotates`), plate speed `plate_speed` along z; `xi`
  /// the contact's ξ in the plate's plane, 2 scalars (x, y; zero for a new contact), updated
  /// here. Contact point velocity relative to the plate: v − ż_b ẑ − (σ/2) ω × n.
  template <bool Rotates, bool Dissipation>
  void apply(S up, S overlap, const S* v, const S* w, S plate_speed, S* xi,
             ContactResult<S>& out) const {
    S vt[2] = {v[0], v[1]};
    if constexpr (Rotates) {
      // ω × (up ẑ) = up (ω_y, −ω_x, 0).
      const S half = diameter / 2;
      vt[0] -= half * up * w[1];
      vt[1] += half * up * w[0];
    }
    const S vn = up * (v[2] - plate_speed);
    const S normal = law.young * overlap - law.damping * vn;
    if (dt != S(0)) {
      xi[0] += vt[0] * dt;
      xi[1] += vt[1] * dt;
    }
    S ft[2] = {-stiffness * xi[0] - shear * vt[0], -stiffness * xi[1] - shear * vt[1]};
    detail::coulomb_cap<S, 2>(ft, xi, vt, normal, friction, shear_over_stiffness);
    out.force[0] = ft[0];
    out.force[1] = ft[1];
    out.force[2] = up * normal;
    if constexpr (Dissipation) {
      out.dissipated_normal = law.damping * vn * vn;
      out.dissipated_tangential = -(ft[0] * vt[0] + ft[1] * vt[1]);
    }
    if constexpr (Rotates) {
      // −(5/σ) n × F_t with n = up ẑ: −(5/σ) up (−F_y, F_x, 0).
      const S c = spin_rate * up;
      out.spin_up[0] = c * ft[1];
      out.spin_up[1] = -c * ft[0];
      out.spin_up[2] = S(0);
    }
  }
};

}  // namespace granlayer

#pragma once
/// \file
/// The linear spring-dashpot contact as the time-stepped engine evaluates it: kernels on plain
/// scalars, so the force loop stays free of temporaries, prepared once per force pass with the
/// constants they need. These are the law (SpringDashpot and SmoothSpringDashpot hand them
/// out); the engine and the tests call the same code. Every force is per unit sphere mass;
/// every angular acceleration is torque per moment of inertia, I = m σ² / 10 (solid spheres).

#include <cmath>

#include "granlayer/collision/restitution.hpp"

namespace granlayer {

/// What one contact gives: the force on sphere i (j gets −force), the angular acceleration of
/// each sphere (equal for both spheres of a pair), and the dissipated power per unit mass split
/// into normal and tangential parts (filled only when the kernel is asked for them).
template <class S>
struct ContactResult {
  S force[3];
  S spin_up[3];
  S dissipated_normal;
  S dissipated_tangential;
};

/// The largest time step a contact law is stable at, and which bound sets it (for the message
/// that refuses a larger one).
template <class S>
struct StepLimit {
  S dt;               ///< Time units; +inf when nothing limits it.
  const char* bound;  ///< The bound, as a formula in the law's parameters.
};

/// The pair kernel of the spring-dashpot law: normal spring Y and dashpot γ_n, and with `Shear`
/// a viscous shear γ_s on the tangential velocity of the contact point.
template <class S, bool Shear>
struct SpringDashpotPairKernel {
  S diameter;
  S young;          // Y
  S damping;        // γ_n
  S shear;          // γ_s
  S normal_excess;  // γ_n − γ_s: the normal dashpot beyond the shear part (see below)
  S shear_half;     // γ_s σ/2
  S spin_rate;      // 5 γ_s / σ
  S spin_half;      // 5 γ_s / 2 = spin_rate · σ/2

  SpringDashpotPairKernel(const NormalContact<S>& law, S shear_rate, S sigma)
      : diameter(sigma),
        young(law.young),
        damping(law.damping),
        shear(shear_rate),
        normal_excess(law.damping - shear_rate),
        shear_half(shear_rate * sigma / 2),
        spin_rate(S(5) * shear_rate / sigma),
        spin_half(S(5) * shear_rate / 2) {}

  /// One pair. `d` = r_i − r_j with |d|² = `r2` < σ²; `dv` = v_i − v_j; `spin_sum` = ω_i + ω_j
  /// (read only if `Rotates`). Contact point velocity: v_c = v_i − v_j − (σ/2)(ω_i + ω_j) × n.
  ///
  /// Written for a short dependency chain: the square root and the division are the slow
  /// part, so everything that does not need them (d·dv, ω × d, d × dv, d·ω) is formed in
  /// parallel with them, and what follows is a few multiply-adds. With n = d/r, w = ω_i + ω_j:
  ///   v_n = v_c·n = (d·dv)/r                       ((w × n)·n = 0),
  ///   v_t = v_c − v_n n = dv − v_n n − (σ/2r) w × d,
  ///   F   = (Y(σ − r) − γ_n v_n) n − γ_s v_t
  ///       = [Y(σ − r)/r − (γ_n − γ_s)(d·dv)/r²] d − γ_s dv + (γ_s σ/2r) w × d,
  ///   α   = −(5/σ) n × F_t = (5γ_s/σ) n × v_t, and with n × (w × n) = w − (n·w) n,
  ///       = (5γ_s/σ)(d × dv)/r − (5γ_s/2) [w − (d·w) d / r²].
  /// This is the direct form rearranged: it agrees with it to rounding.
  template <bool Rotates, bool Dissipation>
  void apply(const S* d, S r2, const S* dv, const S* spin_sum, ContactResult<S>& out) const {
    // 1/r² and r side by side (both in the divider, pipelined), 1/r from them.
    const S inv_r2 = S(1) / r2;
    const S r = std::sqrt(r2);
    const S along = d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2];  // d·dv
    const S inv_r = r * inv_r2;
    const S vn = along * inv_r;
    if constexpr (Dissipation) out.dissipated_normal = damping * vn * vn;
    if constexpr (!Shear) {
      const S scale = (young * (diameter - r) - damping * vn) * inv_r;
      for (int c = 0; c < 3; ++c) out.force[c] = scale * d[c];
    } else {
      S wxd[3] = {0, 0, 0};  // w × d
      if constexpr (Rotates) {
        const S* w = spin_sum;
        wxd[0] = w[1] * d[2] - w[2] * d[1];
        wxd[1] = w[2] * d[0] - w[0] * d[2];
        wxd[2] = w[0] * d[1] - w[1] * d[0];
      }
      const S scale = young * (diameter - r) * inv_r - normal_excess * along * inv_r2;
      const S twist = shear_half * inv_r;
      for (int c = 0; c < 3; ++c) out.force[c] = scale * d[c] + (twist * wxd[c] - shear * dv[c]);
      if constexpr (Dissipation) {
        S vt2 = 0;
        for (int c = 0; c < 3; ++c) {
          const S vt = dv[c] - vn * d[c] * inv_r - diameter / 2 * inv_r * wxd[c];
          vt2 += vt * vt;
        }
        out.dissipated_tangential = shear * vt2;
      }
      if constexpr (Rotates) {
        const S* w = spin_sum;
        const S dxv[3] = {d[1] * dv[2] - d[2] * dv[1], d[2] * dv[0] - d[0] * dv[2],
                          d[0] * dv[1] - d[1] * dv[0]};  // d × dv
        const S dw = d[0] * w[0] + d[1] * w[1] + d[2] * w[2];
        const S roll = spin_rate * inv_r;
        const S tilt = spin_half * dw * inv_r2;
        for (int c = 0; c < 3; ++c) out.spin_up[c] = roll * dxv[c] + (tilt * d[c] - spin_half * w[c]);
      }
    }
  }
};

/// The plate kernel of the spring-dashpot law: Y_w, γ_nw, and with `Shear` the shear γ_sw.
template <class S, bool Shear>
struct SpringDashpotPlateKernel {
  NormalContact<S> law;
  S shear;
  S diameter;
  S spin_rate;  // 5/σ, kept so the loop does not divide for each contact

  SpringDashpotPlateKernel(const NormalContact<S>& normal, S shear_rate, S sigma)
      : law(normal), shear(shear_rate), diameter(sigma), spin_rate(S(5) / sigma) {}

  /// One sphere on the plate with normal `up` · ẑ (up = +1 bottom, −1 lid), overlap > 0,
  /// velocity `v`, spin `w` (read only if `Rotates`), plate speed `plate_speed` along z.
  /// Contact point velocity relative to the plate: v − ż_b ẑ − (σ/2) ω × n.
  template <bool Rotates, bool Dissipation>
  void apply(S up, S overlap, const S* v, const S* w, S plate_speed, ContactResult<S>& out) const {
    S vc[3] = {v[0], v[1], v[2] - plate_speed};
    if constexpr (Rotates) {
      // ω × (up ẑ) = up (ω_y, −ω_x, 0).
      const S half = diameter / 2;
      vc[0] -= half * up * w[1];
      vc[1] += half * up * w[0];
    }
    const S vn = up * vc[2];
    const S normal = law.young * overlap - law.damping * vn;
    out.force[0] = S(0);
    out.force[1] = S(0);
    out.force[2] = up * normal;
    if constexpr (Dissipation) out.dissipated_normal = law.damping * vn * vn;
    if constexpr (Shear) {
      const S fx = -shear * vc[0];
      const S fy = -shear * vc[1];
      out.force[0] = fx;
      out.force[1] = fy;
      if constexpr (Dissipation) out.dissipated_tangential = shear * (vc[0] * vc[0] + vc[1] * vc[1]);
      if constexpr (Rotates) {
        // −(5/σ) n × F_t with n = up ẑ: −(5/σ) up (−F_y, F_x, 0).
        const S c = spin_rate * up;
        out.spin_up[0] = c * fy;
        out.spin_up[1] = -c * fx;
        out.spin_up[2] = S(0);
      }
    }
  }
};

}  // namespace granlayer

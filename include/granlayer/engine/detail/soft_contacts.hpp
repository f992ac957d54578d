#pragma once
/// \file
/// The spring-dashpot contact kernels of the time-stepped engine, on plain scalars so the force
/// loop stays free of temporaries. Every force is per unit sphere mass; every angular
/// acceleration is torque per moment of inertia, I = m σ² / 10 (solid spheres).

#include <cmath>

#include "granlayer/collision/restitution.hpp"

namespace granlayer::detail {

/// What one contact gives: the force on sphere i (j gets −force), the angular acceleration of
/// each sphere (equal for both spheres of a pair), and the dissipated power per unit mass split
/// into normal and tangential parts (filled only when asked for).
template <class S>
struct ContactResult {
  S force[3];
  S spin_up[3];
  S dissipated_normal;
  S dissipated_tangential;
};

/// Pair kernel. `d` = r_i − r_j with |d|² = `r2` < σ²; `dv` = v_i − v_j; `spin_sum` = ω_i + ω_j
/// (ignored unless `Rotates`). Contact point velocity: v_i − v_j − (σ/2)(ω_i + ω_j) × n.
template <class S, bool Shear, bool Rotates, bool Dissipation>
inline void pair_contact(const NormalContact<S>& law, S shear, S diameter, const S* d, S r2,
                         const S* dv, const S* spin_sum, ContactResult<S>& out) {
  const S r = std::sqrt(r2);
  const S inv_r = S(1) / r;
  const S n[3] = {d[0] * inv_r, d[1] * inv_r, d[2] * inv_r};
  const S overlap = diameter - r;
  S vc[3] = {dv[0], dv[1], dv[2]};
  if constexpr (Rotates) {
    const S half = diameter / 2;
    vc[0] -= half * (spin_sum[1] * n[2] - spin_sum[2] * n[1]);
    vc[1] -= half * (spin_sum[2] * n[0] - spin_sum[0] * n[2]);
    vc[2] -= half * (spin_sum[0] * n[1] - spin_sum[1] * n[0]);
  }
  const S vn = vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
  const S normal = law.young * overlap - law.damping * vn;
  for (int k = 0; k < 3; ++k) out.force[k] = normal * n[k];
  if constexpr (Dissipation) out.dissipated_normal = law.damping * vn * vn;
  if constexpr (Shear) {
    const S vt[3] = {vc[0] - vn * n[0], vc[1] - vn * n[1], vc[2] - vn * n[2]};
    const S ft[3] = {-shear * vt[0], -shear * vt[1], -shear * vt[2]};
    for (int k = 0; k < 3; ++k) out.force[k] += ft[k];
    if constexpr (Dissipation) {
      out.dissipated_tangential = shear * (vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
    }
    if constexpr (Rotates) {
      // τ = (−σ/2 n) × m F_t on each sphere; divided by I = m σ²/10: −(5/σ) n × F_t.
      const S c = -S(5) / diameter;
      out.spin_up[0] = c * (n[1] * ft[2] - n[2] * ft[1]);
      out.spin_up[1] = c * (n[2] * ft[0] - n[0] * ft[2]);
      out.spin_up[2] = c * (n[0] * ft[1] - n[1] * ft[0]);
    }
  }
}

/// Plate kernel for a plate with normal `up` · ẑ (up = +1 bottom, −1 lid), overlap > 0, sphere
/// velocity `v`, spin `w` (ignored unless `Rotates`), plate speed `plate_speed` along z.
/// Contact point velocity relative to the plate: v − ż_b ẑ − (σ/2) ω × n.
template <class S, bool Shear, bool Rotates, bool Dissipation>
inline void plate_contact(const NormalContact<S>& law, S shear, S diameter, S up, S overlap,
                          const S* v, const S* w, S plate_speed, ContactResult<S>& out) {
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
      const S c = S(5) / diameter * up;
      out.spin_up[0] = c * fy;
      out.spin_up[1] = -c * fx;
      out.spin_up[2] = S(0);
    }
  }
}

}  // namespace granlayer::detail

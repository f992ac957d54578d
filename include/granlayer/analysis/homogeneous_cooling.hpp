#pragma once
/// \file
/// Kinetic theory of the homogeneous cooling state of rough hard spheres (Huthmann & Zippelius,
/// Phys. Rev. E 56, R6275 (1997); Luding, Huthmann, McNamara & Zippelius, Phys. Rev. E 58, 3416
/// (1998)): the reference the rough collision rule is checked against (docs/rough.md).
///
/// With molecular chaos and Maxwellian, uncorrelated velocities and spins at temperatures T_tr
/// and T_rot, averaging one collision's energy changes gives, per collision per sphere c
/// (2 × collisions / N) and with η = q(1 + β) / (2(1 + q)):
///   dT_tr/dc = −(4/3)(A T_tr − B T_rot),   dT_rot/dc = (4/3)(B T_tr − C T_rot),
///   A = (1 − e²)/4 + η(1 − η),   B = η²/q,   C = (η/q)(1 − η/q).
/// Counting collisions instead of time takes the collision frequency (and the density's Enskog
/// factor) out. The ratio R = T_rot/T_tr settles at the positive root of
/// B R² + (C − A) R − B = 0, where both temperatures decay as exp(−(4/3)(A − B R) c).

#include <cmath>

namespace granlayer {

/// The cooling state the theory predicts.
struct RoughCoolingState {
  double ratio;  ///< T_rot / T_tr (0 for smooth spheres, β = −1, which never spin up).
  double rate;   ///< −d ln T / dc, per collision per sphere ((1 − e²)/3 for smooth spheres).
};

/// For normal restitution `e`, tangential restitution `beta` (g_t' = −β g_t) and the inertia
/// factor `inertia` = q (I = q m σ²/4).
[[nodiscard]] inline RoughCoolingState rough_cooling_state(double e, double beta,
                                                           double inertia) {
  const double q = inertia;
  const double eta = q * (1 + beta) / (2 * (1 + q));
  const double a = (1 - e * e) / 4 + eta * (1 - eta);
  const double b = eta * eta / q;
  const double c = eta / q * (1 - eta / q);
  const double ratio =
      b > 0 ? ((a - c) + std::sqrt((a - c) * (a - c) + 4 * b * b)) / (2 * b) : 0.0;
  return {ratio, 4.0 / 3.0 * (a - b * ratio)};
}

}  // namespace granlayer

#pragma once
// The reference paper's vibrated layer: the plates' defaults of both runners, granlayer-soft's
// scene and granlayer-hard's with --forcing vibrated, so that the two start from one layer.

namespace granlayer::programs {

inline constexpr double default_frequency = 60;         // ν (Hz)
inline constexpr double default_gamma_accel = 3;        // Γ = A (2πν)² / g
inline constexpr double default_gravity = 9.80;         // g (m/s²)
inline constexpr double default_diameter = 1.19063e-3;  // σ (m)

}  // namespace granlayer::programs

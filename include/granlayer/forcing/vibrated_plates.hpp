#pragma once
/// \file
/// How the two plates of a time-stepped slab move: vibrated together sinusoidally, or still.
///
/// Both plates keep their gap H (the slab's height) and move by the same offset z_b(t): the
/// bottom plate sits at z_b(t), the lid at z_b(t) + H.
///
/// | expression          | result | meaning                                                |
/// |---------------------|--------|--------------------------------------------------------|
/// | `P::moves`          | bool   | false: the engine computes no plate motion at all      |
/// | `p.offset(t)`       | S      | z_b(t) (length)                                        |
/// | `p.velocity(t)`     | S      | ż_b(t) (length / time)                                 |
/// | `p.validate()`      | —      | throws ParameterError naming a parameter out of range  |

#include <cmath>
#include <limits>
#include <numbers>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Plates vibrated together: z_b(t) = A sin(2πνt).
template <class S = double>
struct VibratedPlates {
  using scalar_type = S;
  static constexpr bool moves = true;

  S amplitude = S(0);  ///< A (length), >= 0.
  S frequency = S(0);  ///< ν (1/time), > 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(amplitude, frequency);
  }

  /// Plates at frequency ν whose peak acceleration is Γ times `gravity`: A = Γ g / (2πν)².
  static VibratedPlates from_acceleration(S gamma, S frequency, S gravity) {
    require_in_range("gamma_accel", gamma, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    require_positive("frequency", frequency);
    require_positive("gravity", gravity);
    const S omega = 2 * std::numbers::pi_v<S> * frequency;
    return {.amplitude = gamma * gravity / (omega * omega), .frequency = frequency};
  }

  void validate() const {
    require_in_range("amplitude", amplitude, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    require_positive("frequency", frequency);
  }

  [[nodiscard]] S angular_frequency() const { return 2 * std::numbers::pi_v<S> * frequency; }
  /// Γ = A (2πν)² / g: the peak plate acceleration in units of `gravity`.
  [[nodiscard]] S acceleration_ratio(S gravity) const {
    return amplitude * angular_frequency() * angular_frequency() / gravity;
  }
  [[nodiscard]] S offset(S t) const { return amplitude * std::sin(angular_frequency() * t); }
  [[nodiscard]] S velocity(S t) const {
    return amplitude * angular_frequency() * std::cos(angular_frequency() * t);
  }
};

/// Plates at rest at z = 0 and z = H.
template <class S = double>
struct StillPlates {
  using scalar_type = S;
  static constexpr bool moves = false;

  void validate() const {}
  [[nodiscard]] static constexpr S offset(S) { return S(0); }
  [[nodiscard]] static constexpr S velocity(S) { return S(0); }
};

}  // namespace granlayer

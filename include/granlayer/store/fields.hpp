#pragma once
/// \file
/// Tags naming the per-particle fields a ParticleStore can hold.
///
/// A scene lists only the fields it needs; a field not listed takes no memory and its accessor
/// does not exist. Each tag gives the number of scalar components per particle and a name (used
/// in output files).

#include <string_view>

namespace granlayer::field {

/// Centre position r (length units).
struct Position {
  static constexpr int components = 3;
  static constexpr std::string_view name = "position";
};

/// Translational velocity v (length / time).
struct Velocity {
  static constexpr int components = 3;
  static constexpr std::string_view name = "velocity";
};

/// Angular velocity ω (rad / time): only rough, rotating spheres need it.
struct AngularVelocity {
  static constexpr int components = 3;
  static constexpr std::string_view name = "angular_velocity";
};

/// Force per unit mass accumulated in a time step (length / time²): soft spheres only.
struct Force {
  static constexpr int components = 3;
  static constexpr std::string_view name = "force";
};

/// Torque per unit moment of inertia accumulated in a time step (rad / time²): rotating soft
/// spheres only.
struct Torque {
  static constexpr int components = 3;
  static constexpr std::string_view name = "torque";
};

}  // namespace granlayer::field

#pragma once
/// \file
/// What a particle store must provide, role by role.
///
/// | concept            | expression                  | result                          |
/// |--------------------|-----------------------------|---------------------------------|
/// | ParticleStorage    | `T::scalar_type`            | float or double                 |
/// |                    | `t.size()`                  | `Index`, number of particles    |
/// |                    | `t.resize(n)`               | keeps the first particles       |
/// |                    | `t.positions()`             | `Matrix3X<S>&`, column i = r_i  |
/// | MovingParticles    | `t.velocities()`            | `Matrix3X<S>&`, column i = v_i  |
/// | SpinningParticles  | `t.angular_velocities()`    | `Matrix3X<S>&`, column i = ω_i  |
///
/// Engines ask for the smallest concept they use, so a store with no spin satisfies every
/// engine that never rotates.

#include <concepts>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// Positions of N identical spheres.
template <class T>
concept ParticleStorage = requires(T t, const T ct, Index n) {
  typename T::scalar_type;
  requires std::floating_point<typename T::scalar_type>;
  { ct.size() } -> std::convertible_to<Index>;
  t.resize(n);
  { t.positions() } -> std::same_as<Matrix3X<typename T::scalar_type>&>;
  { ct.positions() } -> std::same_as<const Matrix3X<typename T::scalar_type>&>;
};

/// Positions and velocities: what any dynamics needs.
template <class T>
concept MovingParticles = ParticleStorage<T> && requires(T t, const T ct) {
  { t.velocities() } -> std::same_as<Matrix3X<typename T::scalar_type>&>;
  { ct.velocities() } -> std::same_as<const Matrix3X<typename T::scalar_type>&>;
};

/// Rough spheres that also rotate.
template <class T>
concept SpinningParticles = MovingParticles<T> && requires(T t) {
  { t.angular_velocities() } -> std::same_as<Matrix3X<typename T::scalar_type>&>;
};

}  // namespace granlayer

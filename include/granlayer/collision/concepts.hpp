#pragma once
/// \file
/// What a collision model must provide. Two shapes, one per engine:
///
/// **ImpulsiveCollision** (event-driven hard spheres): a collision changes velocities at one
/// instant.
/// | expression                              | result    | meaning                            |
/// |-----------------------------------------|-----------|------------------------------------|
/// | `C::scalar_type`                        | S         | float or double                    |
/// | `c.pair_velocity_change(n, v_ij)`       | `Vec3<S>` | Δv_i for unit normal n = r̂_ij and  |
/// |                                         |           | relative velocity v_ij = v_i − v_j;|
/// |                                         |           | Δv_j = −Δv_i (equal masses)        |
/// | `c.wall_velocity_change(n, v)`          | `Vec3<S>` | Δv of a sphere hitting a plate     |
/// |                                         |           | whose normal n points into the box |
///
/// **ContactForceModel** (time-stepped soft spheres): a force per unit mass while overlapping.
/// | expression                                   | result            | meaning               |
/// |----------------------------------------------|-------------------|-----------------------|
/// | `c.pair_force(overlap, n, v_contact)`        | `ContactForce<S>` | on sphere i, per mass |
/// | `c.wall_force(overlap, n, v_contact)`        | `ContactForce<S>` | plate on sphere       |
/// | `c.contact_time()`                           | `S`               | duration of a binary  |
/// |                                              |                   | collision (sets dt)   |
///
/// Semantics shared by both: the normal n points from j to i (from the plate into the box), the
/// change conserves momentum for a pair, and never adds energy to a pair.

#include <concepts>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// Force on a sphere from one contact, split so torques and dissipation can be computed.
template <class S>
struct ContactForce {
  Vec3<S> normal = Vec3<S>::Zero();      ///< Along n: elastic restoring plus normal damping.
  Vec3<S> tangential = Vec3<S>::Zero();  ///< In the contact plane: shear damping (makes torque).
};

template <class C>
concept ImpulsiveCollision = requires(const C c, const Vec3<typename C::scalar_type>& n,
                                      const Vec3<typename C::scalar_type>& v) {
  typename C::scalar_type;
  { c.pair_velocity_change(n, v) } -> std::convertible_to<Vec3<typename C::scalar_type>>;
  { c.wall_velocity_change(n, v) } -> std::convertible_to<Vec3<typename C::scalar_type>>;
};

template <class C>
concept ContactForceModel = requires(const C c, typename C::scalar_type overlap,
                                     const Vec3<typename C::scalar_type>& n,
                                     const Vec3<typename C::scalar_type>& v) {
  typename C::scalar_type;
  { c.pair_force(overlap, n, v) } -> std::convertible_to<ContactForce<typename C::scalar_type>>;
  { c.wall_force(overlap, n, v) } -> std::convertible_to<ContactForce<typename C::scalar_type>>;
  { c.contact_time() } -> std::convertible_to<typename C::scalar_type>;
};

/// Either kind of collision model.
template <class C>
concept CollisionModel = ImpulsiveCollision<C> || ContactForceModel<C>;

}  // namespace granlayer

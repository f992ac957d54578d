#pragma once
/// \file
/// Eigen aliases shared by every part of the library.

#include <Eigen/Core>

namespace granlayer {

/// Signed index type for particles and cells (Eigen's, so sizes need no casts).
using Index = Eigen::Index;

/// A 3-vector of scalar type `S` (position, velocity, force, ...).
template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;

/// A 2-vector of scalar type `S` (x–y projections).
template <class S>
using Vec2 = Eigen::Matrix<S, 2, 1>;

/// One 3-vector per particle, stored column by column (structure of arrays).
template <class S>
using Matrix3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;

/// One scalar per particle.
template <class S>
using ArrayX = Eigen::Array<S, 1, Eigen::Dynamic>;

}  // namespace granlayer

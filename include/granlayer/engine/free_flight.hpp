#pragma once
/// \file
/// Event times under free flight (no gravity): the one place where the event-driven engine's
/// streaming law meets geometry. A different streaming law (gravity, a moving plate) supplies
/// these same functions.

#include <cmath>
#include <limits>

#include "granlayer/core/types.hpp"

namespace granlayer::free_flight {

inline constexpr double never = std::numeric_limits<double>::infinity();

/// Time from now until two spheres at separation `r` = r_i − r_j with relative velocity
/// `v` = v_i − v_j first touch (|r + v t| = `contact`), or `never`. A result at or beyond
/// `horizon` is of no interest to the caller and may be returned as `never` without computing
/// the root.
///
/// Receding or grazing pairs never collide. A pair found touching or overlapping (by rounding)
/// while approaching collides *now* (returns 0): never tunnels through. The root is taken in
/// the form c / (−b + √D), which keeps full precision when the pair is nearly touching.
inline double pair_collision_time(const Vec3<double>& r, const Vec3<double>& v, double contact,
                                  double horizon = never) {
  const double b = r.dot(v);
  if (b >= 0) return never;
  const double c = r.squaredNorm() - contact * contact;
  if (c <= 0) return 0;
  // √D ≤ −b, so the root c/(−b + √D) is at least c/(−2b): skip the square root when even
  // that bound lies beyond the horizon.
  if (c >= -2 * b * horizon) return never;
  const double v2 = v.squaredNorm();
  const double discriminant = b * b - v2 * c;
  if (discriminant <= 0) return never;
  return c / (-b + std::sqrt(discriminant));
}

/// Time from now until a centre at height `z` moving at `vz` reaches `z_min` (moving down) or
/// `z_max` (moving up), or `never`; `plate` is set to 0 (bottom) or 1 (top). A centre already
/// beyond the plate it moves toward (by rounding) hits it now.
inline double plate_collision_time(double z, double vz, double z_min, double z_max, int& plate) {
  if (vz == 0) {
    plate = -1;
    return never;
  }
  // Up or down is as random as the collisions before: the plate is picked by an index, not by
  // a branch that would mispredict half the time.
  const int up = int(vz > 0);
  const double heights[2] = {z_min, z_max};
  plate = up;
  return std::max(0.0, (heights[up] - z) / vz);
}

/// Time from now until a coordinate `x` moving at `vx` leaves the interval [lo, hi), or
/// `never`; `direction` is set to −1 or +1.
inline double exit_time(double x, double vx, double lo, double hi, int& direction) {
  if (vx > 0) {
    direction = 1;
    return std::max(0.0, (hi - x) / vx);
  }
  if (vx < 0) {
    direction = -1;
    return std::max(0.0, (lo - x) / vx);
  }
  direction = 0;
  return never;
}

}  // namespace granlayer::free_flight

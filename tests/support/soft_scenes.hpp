#pragma once
// Soft-sphere scenes the physics and stability tests share.
#include "granlayer/engine/time_stepped.hpp"

namespace granlayer::testing {

/// Rough spheres between still plates, no gravity: binary collisions.
struct Free : SoftSpherePolicies<> {
  using plates = StillPlates<>;
  using body_force = NoGravity;
};
/// Smooth spheres without spin, same surroundings.
struct SmoothFree : Free {
  using store = SoftSphereStore<>;
  using collision = SmoothSpringDashpot<>;
};

}  // namespace granlayer::testing

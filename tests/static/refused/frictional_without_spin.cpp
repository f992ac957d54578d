// Must not compile: a frictional law acts at the contact point and needs spheres that spin,
// so a store without spin is refused by TimeSteppedEngine's static_assert (the test
// static.frictional_needs_spin checks the compiler's message).
#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/engine/time_stepped.hpp"

namespace {
struct Blocks : granlayer::SoftSpherePolicies<> {
  using store = granlayer::SoftSphereStore<>;
  using collision = granlayer::FrictionalSpringDashpot<>;
};
}  // namespace

int main() { return int(sizeof(granlayer::TimeSteppedEngine<Blocks>)); }

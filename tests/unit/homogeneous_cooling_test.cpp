// The rough cooling state's kinetic theory in its limits: smooth spheres cool at Haff's
// (1 − e²)/3 per collision per sphere and never spin up; perfectly rough elastic spheres
// (e = 1, β = 1) lose no energy and keep translation and spin in equipartition.
#include <catch2/catch.hpp>

#include "granlayer/analysis/homogeneous_cooling.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("the rough cooling theory's limits", "[analysis][rough]") {
  for (const double e : {0.3, 0.9}) {
    const RoughCoolingState smooth = rough_cooling_state(e, -1, 0.4);
    CHECK(smooth.ratio == 0);
    CHECK_THAT(smooth.rate, WithinRel((1 - e * e) / 3, 1e-14));
  }
  for (const double q : {0.1, 0.4, 2.0 / 3.0}) {
    const RoughCoolingState rough = rough_cooling_state(1, 1, q);
    CHECK_THAT(rough.ratio, WithinRel(1.0, 1e-14));
    CHECK_THAT(rough.rate, WithinAbs(0.0, 1e-15));
  }
  // Roughness adds a channel of loss: at fixed e, any β in (−1, 1) cools faster than smooth.
  CHECK(rough_cooling_state(0.9, 0, 0.4).rate > rough_cooling_state(0.9, -1, 0.4).rate);
}

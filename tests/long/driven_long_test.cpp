// Long validations of driving and sinks (ctest label "long").
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;

namespace {
struct KickedSink : HardSpherePolicies {
  using forcing = GlobalKick;
  using dissipation = GlobalSink;
};
}  // namespace

TEST_CASE("the global sink holds the kinetic energy over 10^7 collisions", "[long][driven]") {
  // The paper's scene: elastic collisions, one global kick of 0.1 √(2T) per collision. The
  // velocity scale drifts by orders of magnitude over the run and is folded back many times;
  // the energy must stay at its start to rounding, with no overlap.
  const Slab<> slab = square_slab_for_density<double>(2048, 0.75);
  Random random(53);
  const Matrix3X<double> r = lattice_placement(slab, 2048, random);
  Matrix3X<double> v(3, 2048);
  thermal_velocities(v, 1.0, random);
  EventDrivenEngine<Slab<>, KickedSink> engine(
      {.geometry = slab,
       .positions = r,
       .velocities = v,
       .forcing = GlobalKick(KickOptions{.kick = 0.1 * std::sqrt(2.0)})});
  const double e0 = engine.kinetic_energy();
  for (int block = 0; block < 10; ++block) {
    engine.run_collisions(1000000);
    INFO("after " << (block + 1) << " million collisions");
    REQUIRE(std::abs(engine.kinetic_energy() / e0 - 1) < 1e-11);
  }
  CHECK(engine.largest_overlap() < 1e-9);
  engine.check_invariants();
}

// Long validations (ctest label "long", `ctest --preset long`): minutes, not seconds.
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/observe/temperature.hpp"

using namespace granlayer;

namespace {
struct MeasuredPolicies : HardSpherePolicies {
  using observer = CollisionalPressure;
};
}  // namespace

TEST_CASE("bulk equation of state and collision rate from 0.1 to 0.45", "[long][pressure]") {
  // Carnahan–Starling lies within about 1 % of the exact hard-sphere pressure up to η = 0.45
  // (it is low by ~1 % at 0.45). The Enskog collision rate ω = 4 n σ² g(σ) √(π T/m) is exact
  // given the contact value g(σ); with the Carnahan–Starling g(σ) = (1 − η/2)/(1 − η)³ it
  // inherits that 1 %. Each point: N = 1000, 32 blocks of 50 000 collisions after melting the
  // lattice; tolerance 4 block-averaged standard errors + 1 %.
  for (const double eta : {0.1, 0.2, 0.3, 0.4, 0.45}) {
    const PeriodicBox<> box = cubic_box_for_density<double>(1000, eta * 6 / std::numbers::pi);
    Random random(41);
    Matrix3X<double> v(3, 1000);
    const Matrix3X<double> r = lattice_placement(box, 1000, random);
    thermal_velocities(v, 1.0, random);
    EventDrivenEngine<PeriodicBox<>, MeasuredPolicies> engine(
        {.geometry = box, .positions = r, .velocities = v});
    engine.run_collisions(500000);
    const double temperature = granular_temperature(engine.velocities()).total;
    BlockAverage z;
    BlockAverage rate;
    for (int block = 0; block < 32; ++block) {
      engine.start_measurement();
      const double t0 = engine.time();
      engine.run_collisions(50000);
      rate.add(50000 / (engine.time() - t0));
      const PressureReading p = engine.observer().reading(engine.time(), box.lengths(), 1.0, false);
      z.add(p.tensor.mean() / (1000 / box.volume() * temperature));
    }
    const double expected = (1 + eta + eta * eta - eta * eta * eta) / std::pow(1 - eta, 3);
    CAPTURE(eta, z.mean(), z.standard_error(), expected);
    CHECK(std::abs(z.mean() - expected) < 4 * z.standard_error() + 0.01 * expected);
    const double g = (1 - eta / 2) / std::pow(1 - eta, 3);
    const double enskog =
        1000 * 0.5 * 4 * (1000 / box.volume()) * g * std::sqrt(std::numbers::pi * temperature);
    CAPTURE(rate.mean(), rate.standard_error(), enskog);
    CHECK(std::abs(rate.mean() - enskog) < 4 * rate.standard_error() + 0.01 * enskog);
  }
}

TEST_CASE("ten million collisions at rho = 0.80 leave no overlap and conserve energy",
          "[long][event_driven]") {
  const Slab<> slab = square_slab_for_density<double>(2048, 0.80);
  Random random(42);
  Matrix3X<double> v(3, 2048);
  const Matrix3X<double> r = lattice_placement(slab, 2048, random);
  thermal_velocities(v, 1.0, random);
  EventDrivenEngine<Slab<>> engine({.geometry = slab, .positions = r, .velocities = v});
  const double e0 = engine.kinetic_energy();
  for (int block = 0; block < 10; ++block) {
    engine.run_collisions(1000000);
    CHECK(engine.largest_overlap() < 1e-9);
  }
  // Rounding adds a few ulps per collision, as a random walk: √(10⁷)·1e-16 ≈ 3e-13.
  CHECK(std::abs(engine.kinetic_energy() / e0 - 1) < 1e-10);
  engine.check_invariants();
}

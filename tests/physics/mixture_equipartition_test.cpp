// Non-equipartition of a driven inelastic binary mixture: the event-driven engine's pair kicks
// against the kinetic theory's steady state (analysis/granular_mixture.hpp: the cooling rates of
// Garzó & Dufty 1999 in the Maxwellian approximation). The species settle at unequal
// temperatures, as granular mixtures do (Barrat & Trizac 2002), and the theory gives both the
// ratio and the scale. A dilute periodic box (η = 0.05), where the Enskog theory holds, for two
// size and mass ratios and two restitutions.
//
// Errors: block averages of snapshots two collisions per sphere apart. Each check allows 4
// standard errors plus 1.5 % for the ratio and 3 % for the scale, the Maxwellian
// approximation's neglect of the distributions' non-Gaussian parts (small at e >= 0.8). A
// mixture at equipartition would miss the ratio by 10 to 25 %.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "granlayer/analysis/granular_mixture.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/init/compressed_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"

using namespace granlayer;

namespace {
struct KickedMixture : HardSpherePolicies {
  using sizes = MixedSpheres;
  using forcing = GlobalKick;
};
}  // namespace

TEST_CASE("a kicked inelastic binary mixture breaks equipartition as kinetic theory says",
          "[mixture][physics][driven]") {
  const auto [ratio, mass, e] = GENERATE(table<double, double, double>(
      {{1.4, 2.744, 0.8}, {1.4, 2.744, 0.9}, {1.0, 4.0, 0.8}}));
  CAPTURE(ratio, mass, e);
  const Index n = 1000;
  const double eta = 0.05, kick = 0.1;
  ArrayX<double> d(n), m(n);
  for (Index i = 0; i < n; ++i) {
    d[i] = i % 2 ? ratio : 1.0;
    m[i] = i % 2 ? mass : 1.0;
  }
  const double side = std::cbrt(std::numbers::pi / 6 * d.cube().sum() / eta);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side, .diameter = std::max(1.0, ratio)};
  Random random(21);
  const CompressedPlacement start = compressed_placement(box, d, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 0.1, random);
  EventDrivenEngine<PeriodicBox<>, KickedMixture> engine(
      {.geometry = box, .positions = start.positions, .velocities = v, .diameters = d,
       .masses = m, .collision = {.restitution = e}, .options = {.tc_duration = 1e-6},
       .forcing = GlobalKick({.kick = kick})});
  engine.run_collisions(100 * n);
  BlockAverage small, large, ratio_of;
  for (int sample = 0; sample < 200; ++sample) {
    engine.run_collisions(2 * n);
    const Matrix3X<double> velocities = engine.velocities();
    const Vec3<double> centre = engine.momentum() / m.sum();
    double t[2] = {0, 0};
    for (Index i = 0; i < n; ++i) t[i % 2] += m[i] * (velocities.col(i) - centre).squaredNorm() / 3;
    small.add(t[0] / (n / 2));
    large.add(t[1] / (n / 2));
    ratio_of.add(t[0] / t[1]);
  }
  // Member by member: GCC 12 warns of nested designated initialisers of vectors.
  GranularMixture theory;
  theory.mixture.species.diameters = {1.0, ratio};
  theory.mixture.species.fractions = {0.5, 0.5};
  theory.mixture.density = n / box.volume();
  theory.masses = {1.0, mass};
  theory.restitution = e;
  const double expected = kicked_temperature_ratio(theory);
  const std::vector<double> temperatures = kicked_temperatures(theory, kick);
  CAPTURE(ratio_of.mean(), ratio_of.standard_error(), expected);
  CHECK(std::abs(expected - 1) > 0.04);
  CHECK(std::abs(ratio_of.mean() - expected) < 4 * ratio_of.standard_error() + 0.015 * expected);
  CAPTURE(small.mean(), large.mean(), temperatures[0], temperatures[1]);
  CHECK(std::abs(large.mean() - temperatures[1]) < 4 * large.standard_error() + 0.03 * temperatures[1]);
  CHECK(std::abs(small.mean() - temperatures[0]) < 4 * small.standard_error() + 0.03 * temperatures[0]);
}

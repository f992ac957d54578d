// Tutorial 7: a binary mixture. Small and large spheres (diameters 1 and 1.4, masses 1 and
// 2.744) in a periodic box, kept hot by pair kicks while inelastic collisions cool them: the two
// species settle at different temperatures, as granular mixtures do, at the ratio kinetic theory
// predicts (docs/mixtures.md).
//
// Units: the small sphere's diameter and mass. Temperatures are m ⟨|v − V|²⟩ / 3 per species,
// V the velocity of the centre of mass.
//
// `--quick` (the test run) averages 40 snapshots instead of 400.
#include <granlayer/granlayer.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace granlayer;

// A mixture is one policy away from spheres all alike: MixedSpheres keeps a radius and a mass
// per sphere, and every collision takes its impulse with the pair's reduced mass.
struct KickedMixture : HardSpherePolicies {
  using sizes = MixedSpheres;
  using forcing = GlobalKick;
};

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const Index n = 1000;
  const double eta = 0.05, e = 0.8, kick = 0.1;

  // Half small, half large, shuffled by the seed; masses d³ unless given.
  const SpeciesMix mix{.diameters = {1.0, 1.4}, .fractions = {0.5, 0.5}};
  Random random(7);
  const std::vector<int> species = species_of_spheres(mix, n, random);
  const ArrayX<double> d = diameters_of(mix, species);
  const ArrayX<double> m = d.cube();

  // The box for the packing fraction; its diameter is the largest, which sizes the lists. A
  // lattice holds one size, so the start is compressed from random centres.
  const double side = std::cbrt(std::numbers::pi / 6 * d.cube().sum() / eta);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side, .diameter = 1.4};
  const CompressedPlacement start = compressed_placement(box, d, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 0.1, random);

  EventDrivenEngine<PeriodicBox<>, KickedMixture> engine(
      {.geometry = box, .positions = start.positions, .velocities = v, .diameters = d,
       .masses = m, .collision = {.restitution = e}, .options = {.tc_duration = 1e-6},
       .forcing = GlobalKick({.kick = kick})});
  engine.run_collisions(100 * n);  // to the steady state

  const int snapshots = quick ? 40 : 400;
  double t_small = 0, t_large = 0;
  for (int s = 0; s < snapshots; ++s) {
    engine.run_collisions(2 * n);
    const std::vector<Temperature> t =
        species_temperatures(engine.velocities(), species, {1.0, std::pow(1.4, 3)});
    t_small += t[0].total / snapshots;
    t_large += t[1].total / snapshots;
  }

  // The kinetic theory of the kicked steady state (analysis/granular_mixture.hpp).
  GranularMixture theory;
  theory.mixture = {.species = mix, .density = n / box.volume()};
  theory.masses = {1.0, std::pow(1.4, 3)};
  theory.restitution = e;
  const std::vector<double> expected = kicked_temperatures(theory, kick);

  std::printf("binary mixture, eta = %.2f, e = %.2f, %d snapshots\n", eta, e, snapshots);
  std::printf("  T small = %.5f (theory %.5f), T large = %.5f (theory %.5f)\n", t_small,
              expected[0], t_large, expected[1]);
  std::printf("  T small / T large = %.4f (theory %.4f; equipartition would be 1)\n",
              t_small / t_large, expected[0] / expected[1]);
  // The check the test relies on: the species differ, as the theory says.
  const bool agrees = std::abs(t_small / t_large - expected[0] / expected[1]) < 0.03;
  return agrees ? 0 : 1;
}

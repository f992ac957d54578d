// Tutorial 5: the paper's vibrated layer with hard spheres, composed in C++: gravity and
// vibrated plates as policies of the event-driven engine, the plates' energy input mapped, and
// the energy budget closed.
//
// Units: SI, as in tutorial 4. σ = 1.19063 mm, lengths in metres, times in seconds, energies per
// unit sphere mass (m²/s²). The event-driven engine takes the geometry's diameter as its length
// scale and any time unit the velocities imply, so SI works as it is.
//
// The restitutions are those the paper's soft contacts give in a binary collision (0.869
// between spheres, 0.905 at a plate), computed from the contacts here. tc_duration has two
// jobs with gravity: the TC model and the resting rule, which sends a sphere the plate would
// carry off on a hop of tc (docs/architecture.md). 1 µs is granlayer-hard's default.
//
// `--quick` (the test run) settles and averages 0.1 s each instead of 0.5 s.
#include <granlayer/granlayer.hpp>

#include <cmath>
#include <cstdio>
#include <string>

using namespace granlayer;

// Plates vibrated together under gravity, each plate collision's energy binned in x–y. The
// other roles keep their defaults (shell lists, calendar queue, inelastic collisions).
struct VibratedLayer : HardSpherePolicies {
  using plates = VibratedPlates<double>;  // or StillPlates<double> (the default)
  using body_force = Gravity<double>;     // or NoGravity (the default)
  using probe = PlateWorkMap<double>;     // NoEnergyProbe (free), PlateWorkTotals or PlateWorkMap
};
using Engine = EventDrivenEngine<Slab<>, VibratedLayer>;

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const double settle = quick ? 0.1 : 0.5;  // s
  const double window = quick ? 0.1 : 0.5;  // s: 6 or 30 periods of 60 Hz

  // A quarter of the paper's box at its filling: 500 spheres in 22σ × 22σ, gap 1.75σ.
  constexpr double sigma = 1.19063e-3;
  const Slab<> slab{.lx = 22 * sigma, .ly = 22 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  const Index n = 500;
  Random random(5);
  const Matrix3X<double> r = lattice_placement(slab, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1e-4, random);  // T/m = 1e-4 m²/s²

  const SpringDashpot<> soft = SpringDashpot<>::paper();
  const HardSphereCollision<> collision{
      .restitution = restitution(soft.sphere, ContactPartner::sphere),
      .wall_restitution = restitution(soft.plate, ContactPartner::plate)};
  const auto plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80);  // A = 0.207 mm
  Engine engine({.geometry = slab,
                 .positions = r,
                 .velocities = v,
                 .collision = collision,
                 .options = {.tc_duration = 1e-6},
                 .plates = plates,
                 .body_force = {.acceleration = 9.80},
                 .probe = PlateWorkMap<double>(XYBins<double>(slab.lx, slab.ly, 2 * sigma)),
                 .seed = 5});
  std::printf("N = %td in 22 x 22 sigma, e = %.4f, e_wall = %.4f, Gamma = %.2f\n", n,
              collision.restitution, collision.wall_restitution, plates.acceleration_ratio(9.80));

  engine.run_until(settle);
  // A new averaging window: the energy accounts and the probe's map restart.
  engine.start_measurement();
  auto energy = [&] { return engine.kinetic_energy() + engine.potential_energy(); };
  const double start = energy();

  // The horizontal temperature, ten snapshots per period.
  BlockAverage t_horizontal;
  const int samples = int(std::lround(window * 600));
  for (int k = 1; k <= samples; ++k) {
    engine.run_until(settle + k / 600.0);
    t_horizontal.add(granular_temperature(engine.velocities()).horizontal);
  }

  // The budget per unit mass: the plates' work on their motion in, the losses in collisions
  // (plate ones in the plate's frame) out, and the resting rule's small lift: it closes to
  // rounding, since every flight and collision is exact.
  const auto accounts = engine.energy_accounts();
  const double change = energy() - start;
  const double budget = accounts.injected - accounts.dissipated + accounts.lifted;
  const PlateWorkMap<double>& map = engine.probe();
  double hottest = 0;
  for (Index bin = 0; bin < map.bins().count(); ++bin) hottest = std::max(hottest, map.power_per_area(bin));
  std::printf("T_h                 = %.4g +- %.2g m^2/s^2\n", t_horizontal.mean(),
              t_horizontal.standard_error());
  std::printf("plates' power in    = %.4g W/kg (largest bin: %.4g W/kg per m^2)\n",
              map.totals().power(), hottest);
  std::printf("drive, losses, lift = %.4g, %.4g, %.3g W/kg\n", accounts.injected / window,
              accounts.dissipated / window, accounts.lifted / window);
  std::printf("budget residual     = %+.2e of the losses\n", (change - budget) / accounts.dissipated);
  std::printf("events: %lld, of which %lld sphere-sphere and %lld plate collisions, %lld hops\n",
              static_cast<long long>(engine.counts().events()),
              static_cast<long long>(engine.counts().collisions),
              static_cast<long long>(engine.counts().wall_collisions),
              static_cast<long long>(engine.counts().lifted));
  return std::abs(change - budget) <= 1e-9 * accounts.dissipated ? 0 : 1;
}

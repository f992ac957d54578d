// Tutorial 4: compose a soft-sphere scene of your own: the paper's vibrated layer, smaller, with
// an energy probe, and its energy budget closed.
//
// Units: SI, as in the paper. σ = 1.19063 mm, lengths in metres, times in seconds. Forces are per
// unit sphere mass (Y in 1/s², γ in 1/s), so the mass never enters; powers come out per unit mass
// (W/kg, i.e. m²/s³). Multiply by m = ρ_material π σ³ / 6 for watts.
//
// The scene's roles are the member types of SoftSpherePolicies<S>; its defaults are the paper's
// vibrated layer (rough rotating spheres, spring-dashpot contacts with shear, plates vibrated
// together, gravity) without a probe. This scene adds PlateWorkTotals, the probe that sums the
// plates' work on the spheres, which also switches on the engine's energy accounts.
//
// `--quick` (the test run) settles and averages 0.2 s each instead of 0.5 s.
#include <granlayer/granlayer.hpp>

#include <cmath>
#include <cstdio>
#include <string>

using namespace granlayer;

struct Probed : SoftSpherePolicies<> {
  using probe = PlateWorkTotals<>;  // NoEnergyProbe (free), PlateWorkTotals or PlateWorkMap
  // The other roles, at their defaults:
  //   using store = RoughSphereStore<>;     // or SoftSphereStore<> (no spin)
  //   using collision = SpringDashpot<>;    // or SmoothSpringDashpot<> (no shear, no torque)
  //   using plates = VibratedPlates<>;      // or StillPlates<>
  //   using body_force = Gravity<>;         // or NoGravity
};
using Engine = TimeSteppedEngine<Probed>;

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const double settle = quick ? 0.2 : 0.5;   // s: past the start's transient
  const double window = quick ? 0.2 : 0.5;   // s: a whole number of 60 Hz periods (12 or 30)

  // The paper's layer has N = 2000 in a 44σ box; this one keeps its areal density in a 22σ box.
  constexpr double sigma = 1.19063e-3;
  const Slab<> slab{.lx = 22 * sigma, .ly = 22 * sigma, .height = 1.75 * sigma,
                    .diameter = sigma};
  const Index n = 500;
  Random random(4);
  RoughSphereStore<> spheres(n);
  spheres.positions() = lattice_placement(slab, n, random);
  thermal_velocities(spheres.velocities(), 1e-4, random);  // T/m = 1e-4 m²/s², no spin

  // Contacts: the paper's (Y = 1e7 s⁻², every γ = 200 s⁻¹: e = 0.869 between spheres, 0.905
  // at a plate). To set a contact by its restitution and duration instead, use
  // contact_from_restitution(e, t_c, ContactPartner::sphere) for `.sphere` (and `.plate`).
  const SpringDashpot<> contacts = SpringDashpot<>::paper();
  // Plates at 60 Hz with peak acceleration Γ = 3 g: A = Γ g / (2πν)² = 0.207 mm.
  const auto plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80);
  Engine engine({.geometry = slab,
                 .particles = spheres,
                 .collision = contacts,
                 .options = {.steps_per_contact = 50},  // dt = t_c / 50 = 14 µs
                 .plates = plates,
                 .body_force = {.acceleration = 9.80}});
  std::printf("N = %td in %.0f x %.0f sigma, gap 1.75 sigma; dt = %.3g s, Gamma = %.2f\n", n,
              slab.lx / sigma, slab.ly / sigma, double(engine.dt()),
              plates.acceleration_ratio(9.80));

  engine.run_for(settle);
  // A new averaging window: the probe's sums, the energy accounts and the deepest overlap.
  engine.start_measurement();
  auto energy = [&] {
    return engine.kinetic_energy() + engine.potential_energy() + engine.pair_elastic_energy();
  };
  const double start = energy();

  // Average the horizontal temperature and Ψ8 over snapshots every 0.01 s.
  Psi8Meter<Slab<>> psi8(slab);
  BlockAverage t_horizontal, order;
  const Index chunk = engine.steps_for(0.01);
  const Index chunks = std::lround(window / 0.01);
  for (Index k = 0; k < chunks; ++k) {
    engine.run(chunk);
    t_horizontal.add(granular_temperature(engine.particles().velocities()).horizontal);
    order.add(psi8.measure(engine.particles().positions()).global);
  }

  // The energy budget per unit mass: what the plates did on the spheres went into the spheres'
  // energy (kinetic with rotation, gravitational, elastic in pair contacts) or was dissipated
  // in pair contacts. It closes to O(dt).
  const auto& accounts = engine.energy_accounts();
  const double elapsed = accounts.elapsed;
  const double plate_work = accounts.plate_work[0] + accounts.plate_work[1];
  const double lost = accounts.dissipated_pair_normal + accounts.dissipated_pair_tangential;
  const double change = energy() - start;
  std::printf("T_h                 = %.4g +- %.2g m^2/s^2\n", t_horizontal.mean(),
              t_horizontal.standard_error());
  std::printf("Psi8                = %.3f +- %.3f\n", order.mean(), order.standard_error());
  std::printf("power in (plates)   = %.4g W/kg (probe: %.4g)\n", plate_work / elapsed,
              double(engine.probe().power()));
  std::printf("power of the drive  = %.4g W/kg\n", accounts.drive_work / elapsed);
  std::printf("dissipated in pairs = %.4g W/kg\n", lost / elapsed);
  std::printf("budget residual     = %+.2e of the dissipation\n",
              (plate_work - change - lost) / lost);
  std::printf("deepest overlap     = %.4f sigma\n", double(engine.largest_overlap().depth));
  return std::isfinite(change) ? 0 : 1;
}

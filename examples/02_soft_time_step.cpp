// Tutorial 2: what the time step of the soft-sphere engine buys, and what it costs.
//
// The soft engine resolves each contact with k = t_c / dt steps (TimeStepOptions::
// steps_per_contact, default 50). Two measurements tell how good a given k is:
//  - a binary collision, whose restitution and duration have closed forms
//    (collision/restitution.hpp): the integrator's error on the very quantities the paper's
//    physics depends on;
//  - the energy budget of a vibrated layer: the plates' work against the kinetic, potential and
//    elastic energy and the losses, which closes only as dt → 0.
// The cost of a simulated second grows as k. docs/accuracy.md has the fuller measurement
// (benchmarks/accuracy_soft.cpp: more k, float against double, an elastic gas, the steady
// temperature of the vibrated layer).
#include <granlayer/granlayer.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter, SI units throughout

// Binary collisions happen between still plates without gravity.
struct Collision : SoftSpherePolicies<> {
  using plates = StillPlates<>;
  using body_force = NoGravity;
};
// The vibrated layer with the plates' work recorded.
struct Vibrated : SoftSpherePolicies<> {
  using probe = PlateWorkTotals<>;
};

// Two spheres meet head-on at 0.2 m/s; returns (e, t_c) measured, the end of the contact
// located between steps by linear interpolation of the gap.
std::pair<double, double> head_on(double k) {
  const Slab<> slab{.lx = 8 * sigma, .ly = 8 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  RoughSphereStore<> pair(2);
  pair.positions() << 3.5 * sigma, 4.5 * sigma, 4 * sigma, 4 * sigma, 0.875 * sigma,
      0.875 * sigma;
  pair.velocities().row(0) << 0.1, -0.1;
  TimeSteppedEngine<Collision> engine({.geometry = slab,
                                       .particles = pair,
                                       .collision = SpringDashpot<>::paper(),
                                       .options = {.steps_per_contact = k}});
  double previous_gap = 0;
  for (long step = 1;; ++step) {
    engine.step();
    const auto& r = engine.particles().positions();
    const double gap = (r.col(1) - r.col(0)).norm() - sigma;
    if (gap > 0) {
      const auto& v = engine.particles().velocities();
      const double end = (double(step) - 1 - previous_gap / (gap - previous_gap)) * engine.dt();
      return {(v(0, 1) - v(0, 0)) / 0.2, end};
    }
    previous_gap = gap;
  }
}

// The relative residual of the plates' energy budget over 0.1 s of a 150-sphere layer, and the
// wall-clock seconds per simulated second and sphere.
std::pair<double, double> budget(double k) {
  const Slab<> slab{.lx = 16 * sigma, .ly = 16 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  Random random(21);
  RoughSphereStore<> store(150);
  store.positions() = lattice_placement(slab, 150, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  TimeSteppedEngine<Vibrated> engine(
      {.geometry = slab,
       .particles = store,
       .collision = SpringDashpot<>::paper(),
       .options = {.steps_per_contact = k},
       .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80)});
  engine.run_for(0.2);  // past the start
  engine.start_measurement();
  const double start = engine.kinetic_energy() + engine.potential_energy() +
                       engine.pair_elastic_energy();
  const auto clock = std::chrono::steady_clock::now();
  engine.run_for(0.1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  const auto& accounts = engine.energy_accounts();
  const double lost = accounts.dissipated_pair_normal + accounts.dissipated_pair_tangential;
  const double change = engine.kinetic_energy() + engine.potential_energy() +
                        engine.pair_elastic_energy() - start;
  const double residual = (accounts.plate_work[0] + accounts.plate_work[1] - change - lost) / lost;
  return {residual, seconds / 0.1 / 150};
}

}  // namespace

int main(int argc, char** argv) {
  // `--quick` (the test run) stops after the first two rows.
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const auto law = SpringDashpot<>::paper();
  const double e = restitution(law.sphere, ContactPartner::sphere);
  const double tc = contact_time(law.sphere, ContactPartner::sphere);
  std::printf("closed form: e = %.6f, t_c = %.6f ms\n", e, tc * 1e3);
  std::printf("| k = t_c/dt | dt (us) | e - e_exact | t_c rel. error | budget residual | "
              "cost (us per simulated s and sphere) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const double k : {12.5, 25.0, 50.0, 100.0, 200.0}) {
    const auto [e_measured, tc_measured] = head_on(k);
    const auto [residual, cost] = budget(k);
    std::printf("| %g | %.2f | %+.2e | %+.2e | %+.2e | %.0f |\n", k, tc / k * 1e6,
                e_measured - e, tc_measured / tc - 1, residual, cost * 1e6);
    if (quick && k >= 25.0) break;
  }
  return 0;
}

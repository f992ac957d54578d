// Tutorial 6: rough hard spheres. A gas of spheres that spin, with normal and tangential
// restitution (e, β), cools in a periodic box; translation and spin settle at the ratio of
// temperatures kinetic theory predicts, and both decay at its rate (docs/rough.md).
//
// Units: σ = m = 1, initial kT = 1, time in σ √(m/kT₀). Spins are angular velocities ω (1/time);
// a sphere's moment of inertia is I = q m σ²/4 (q = 2/5, solid). The rotational temperature is
// I ⟨|ω − Ω|²⟩ / 3, Ω the mean spin.
//
// `--quick` (the test run) cools 1000 spheres for a few collisions each instead of 4000.
#include <granlayer/granlayer.hpp>

#include <cmath>
#include <cstdio>
#include <string>

using namespace granlayer;

// Rough spheres need nothing but their collision rule: the engine keeps a spin per sphere
// because the rule asks for one (a smooth scene stores none). Cell lists suit a dilute gas.
struct RoughGas : HardSpherePolicies {
  using collision = RoughHardSphereCollision<double>;
  using neighbors = CellCrossing;
};

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const Index n = quick ? 1000 : 4000;
  const double e = 0.9, beta = 0.0, q = 0.4;

  // The theory (Huthmann & Zippelius 1997; analysis/homogeneous_cooling.hpp): per collision per
  // sphere c, T_rot/T_tr settles at `ratio` and both decay as exp(−rate c).
  const RoughCoolingState theory = rough_cooling_state(e, beta, q);
  const double ratio = theory.ratio, rate = theory.rate;

  // A dilute gas (0.05 spheres per σ³), velocities and spins both at kT = 1: equipartition,
  // which the collisions break at once.
  const PeriodicBox<> box = cubic_box_for_density<double>(n, 0.05);
  Random random(6);
  const Matrix3X<double> r = lattice_placement(box, n, random);
  Matrix3X<double> v(3, n), w(3, n);
  thermal_velocities(v, 1.0, random);
  thermal_velocities(w, 1.0 / (q / 4), random);  // I ⟨ω_x²⟩ = 1
  EventDrivenEngine<PeriodicBox<>, RoughGas> engine(
      {.geometry = box,
       .positions = r,
       .velocities = v,
       .angular_velocities = w,
       .collision = {.restitution = e, .tangential_restitution = beta, .inertia = q}});

  std::printf("N = %td, e = %.2f, beta = %.2f, q = %.2f: theory T_rot/T_tr = %.4f, "
              "-d ln T / dc = %.4f\n", n, e, beta, q, ratio, rate);
  std::printf("%8s %12s %12s %10s %14s\n", "c", "T_tr", "T_rot", "T_rot/T_tr", "T_tr exp(rate c)");
  const int rows = quick ? 6 : 12;
  for (int row = 0; row <= rows; ++row) {
    const double per_sphere = 2.0 * double(engine.counts().collisions) / double(n);
    const double t_tr = granular_temperature(engine.velocities()).total;
    const double t_rot = rotational_temperature(engine.angular_velocities(), q, box.diameter);
    // Once the ratio has settled, T_tr e^{rate c} stays constant.
    std::printf("%8.2f %12.5g %12.5g %10.4f %14.5g\n", per_sphere, t_tr, t_rot, t_rot / t_tr,
                t_tr * std::exp(rate * per_sphere));
    engine.run_collisions(n);  // n collisions, two spheres each: c grows by 2
  }
  // The budget: what the collisions took out is what translation and spin lost together.
  std::printf("energy now: translational %.5g, rotational %.5g (of %.5g at the start)\n",
              engine.kinetic_energy(), engine.rotational_energy(),
              0.5 * v.squaredNorm() + 0.5 * (q / 4) * w.squaredNorm());
  return 0;
}

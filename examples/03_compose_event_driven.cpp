// Tutorial 3: compose an event-driven scene of your own, measure it, write a trajectory, and
// stop and restart it from a checkpoint.
//
// The scene: inelastic smooth hard spheres (e = 0.9 between spheres and at the plates) in the
// paper's slab (H = 1.75σ, periodic in x and y), kept hot by the paper's global kicking, with the
// collisional pressure measured. Units: σ = m = 1, and the spheres start at kT = 1; hard spheres
// have no energy scale, so the steady temperature is set by the kick size and e alone.
//
// Each role of the engine is a member type of a policies struct. Derive from HardSpherePolicies
// and override only the roles the scene changes; the others keep their defaults (shell
// neighbour lists, the calendar queue, inelastic collisions, no forcing, no observer).
//
// Output: a table on stdout, and in the working directory `03_compose.xyz` (extended XYZ:
// positions, velocities, |ψ8_i| of every sphere, one frame every N collisions) and
// `03_compose.ckpt` (the engine's whole state halfway through the measurement).
// `--quick` (the test run) measures for 40 collisions per sphere instead of 200.
#include <granlayer/granlayer.hpp>
#include <granlayer/checkpoint/checkpoint.hpp>  // save_checkpoint, load_checkpoint
#include <granlayer/io/trajectory.hpp>          // io::TrajectoryWriter, io::TrajectoryFrame

#include <cmath>
#include <cstdio>
#include <string>

using namespace granlayer;

// The scene's policies: global kicks as the forcing, the collisional virial as the observer.
// InelasticCollisions (the default dissipation) takes the energy out again.
struct KickedSlab : HardSpherePolicies {
  using forcing = GlobalKick;            // NoForcing, GlobalKick, LocalKick or HotWall
  using observer = CollisionalPressure;  // NoObserver (free) or CollisionalPressure
};
using Engine = EventDrivenEngine<Slab<>, KickedSlab>;

namespace {

// |ψ8_i| of every sphere after a Psi8Meter::measure: a per-particle column for the trajectory.
ArrayX<double> local_order(const Psi8Meter<Slab<>>& meter) {
  const auto& values = meter.per_particle();
  ArrayX<double> out(Index(values.size()));
  for (Index i = 0; i < out.size(); ++i) out[i] = std::abs(values[std::size_t(i)]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";

  // The box and the start: a layered crystal at ρ = 0.70, melted by the dynamics.
  const Slab<> slab{.lx = 20, .ly = 20, .height = 1.75};  // lengths in σ
  Random random(3);
  const Index n = number_for_density(slab, 0.70);            // ρ = N σ³ / (L² H)
  const Matrix3X<double> r = lattice_placement(slab, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);                        // kT/m = 1, zero total momentum

  // The engine: collision rule, engine options, then one object per policy that has settings.
  // tc_duration switches on the TC model against inelastic collapse (the runners' 1e-5).
  Engine engine({.geometry = slab,
                 .positions = r,
                 .velocities = v,
                 .collision = {.restitution = 0.9, .wall_restitution = 0.9},
                 .options = {.tc_duration = 1e-5, .skin = 0.3},
                 .forcing = GlobalKick({.kick = 0.1, .per_collision = 1}),
                 .seed = 3});

  // Equilibrate: 50 collisions per sphere takes the crystal to the driven steady state.
  engine.run_collisions(50 * n);
  engine.start_measurement();  // restarts the pressure sums and the energy accounts

  // Measure in chunks of N collisions: a Ψ8 and temperature sample and a trajectory frame each.
  const Index chunks = quick ? 40 : 200;
  io::TrajectoryWriter trajectory(
      "03_compose.xyz", {.metadata = {{"program", "03_compose_event_driven"}, {"seed", "3"}}});
  Psi8Meter<Slab<>> psi8(slab);
  BlockAverage order, temperature;
  bool checkpointed = false;
  for (Index k = 0; k < chunks; ++k) {
    engine.run_collisions(n);
    const Matrix3X<double> positions = engine.positions();
    order.add(psi8.measure(positions).global);
    temperature.add(granular_temperature(engine.velocities()).total);
    io::TrajectoryFrame frame{.time = engine.time(), .step = engine.counts().collisions,
                              .positions = positions};
    frame.set_box(slab)                                 // Lattice and pbc="T T F"
        .add_vector("velocity", engine.velocities())    // written as `velo` (OVITO: Velocity)
        .add_scalar("psi8", local_order(psi8));
    trajectory.write(frame);
    if (k + 1 == chunks / 2) {
      save_checkpoint("03_compose.ckpt", engine, "tutorial 3, halfway");
      checkpointed = true;
    }
  }
  trajectory.close();  // reports a full disk; the destructor would not

  // Pressure: the observer's time averages over the measurement, scaled by the temperature.
  const PressureReading p =
      engine.observer().reading(engine.time(), slab.lengths(), slab.diameter, /*slab=*/true);
  const double t = temperature.mean();
  const auto accounts = engine.energy_accounts();
  const double span = engine.time() - accounts.since;
  std::printf("N = %td, rho = %.4f, e = 0.9, global kicks of 0.1 per collision\n", n,
              density_of(slab, n));
  std::printf("T                 = %.5f +- %.5f\n", t, temperature.standard_error());
  std::printf("Psi8              = %.4f +- %.4f\n", order.mean(), order.standard_error());
  std::printf("P_xy sigma^3 / T  = %.4f\n", p.lateral / t);
  std::printf("P_N  (plates) / T = %.4f, (virial) / T = %.4f\n", p.normal_from_plates / t,
              p.normal_from_virial / t);
  std::printf("power in / out    = %.5f / %.5f per unit time\n", accounts.injected / span,
              accounts.dissipated / span);
  std::printf("trajectory        : %lld frames in 03_compose.xyz\n",
              static_cast<long long>(trajectory.frames_written()));

  // Restart: the checkpoint holds the whole state (queue, neighbour lists, random generator,
  // kick credit, observer sums), so the loaded engine continues bit for bit as the saved one
  // did. Run the second half again from it and compare with where `engine` ended.
  if (checkpointed) {
    Engine resumed = load_checkpoint<Engine>("03_compose.ckpt");
    resumed.run_collisions((chunks - chunks / 2) * n);
    const bool same = resumed.positions() == engine.positions() &&
                      resumed.velocities() == engine.velocities() &&
                      resumed.time() == engine.time();
    std::printf("restart           : resumed from 03_compose.ckpt (halfway), ends %s\n",
                same ? "in the same state, bit for bit" : "ELSEWHERE (a bug)");
    if (!same) return 1;
  }
  return 0;
}

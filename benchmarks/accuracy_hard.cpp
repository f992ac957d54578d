// What the TC model's threshold costs in accuracy and saves in time: a freely cooling gas of
// inelastic hard spheres in a periodic box, run until its energy falls to a target fraction (a
// tenth, or a thousandth to go through clustering). One CSV row per (density, e, t_c, seed,
// target); the data of docs/accuracy.md (scripts/accuracy runs it).
//
// The reference is Haff's law. With molecular chaos and a Maxwellian, a collision loses on
// average (1 − e²) T, so dT/dt = −(1 − e²) ω T / 3 with the collision frequency per sphere
// ω ∝ √T, and T(t) = T0 / (1 + t/t_H)² with t_H = 6 / ((1 − e²) ω0). The energy reaches a
// fraction f at t = t_H (1/√f − 1). ω0 is measured, not assumed: an elastic run from the same
// start counts its collisions, so Enskog's correction at finite density is included. The exact dynamics
// (t_c = 0) follow Haff's law until clusters form; the TC model makes a collision within t_c
// of a sphere's previous one elastic, which slows the cooling. The row reports the time taken
// against Haff's, and what the run cost: events and wall-clock seconds. A run that has not
// cooled within its budget of collisions stalled: the exact dynamics in inelastic collapse.
//
// With --rough, the same for rough spheres (RoughHardSphereCollision, β = 0 and a solid
// sphere's inertia, spins starting at the translational temperature): the TC model makes a
// collision elastic and smooth, so it also stops the exchange between translation and spin
// for t_c; the rows add the ratio T_rot/T_tr when the target is reached, and the energy is
// translational plus rotational. There Haff's time is that of the rough cooling state's
// kinetic theory (analysis/homogeneous_cooling.hpp): per collision per sphere the energy
// falls at (4/3)(A − B R), with R the theory's T_rot/T_tr.
//
// Options: --quick (two small cases: the smoke test); --rough [--quick].
#include <granlayer/granlayer.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

using namespace granlayer;

namespace {

struct Case {
  Index n;
  double density;
  double restitution;
  double tc_over_free_time;  // t_c in units of the starting mean time between collisions
  std::uint64_t seed;
  double budget_per_sphere;  // collisions per sphere before the run counts as stalled
  double target = 1e-3;      // the run ends when the energy has fallen to this fraction
  double beta = -1;          // tangential restitution; above −1 the spheres are rough
};

constexpr double solid = 0.4;  // q of a solid sphere

struct Rough : HardSpherePolicies {
  using collision = RoughHardSphereCollision<double>;
};

struct Start {
  PeriodicBox<> box;
  Matrix3X<double> r, v;
};

Start thermal_start(const Case& c) {
  Start s{cubic_box_for_density<double>(c.n, c.density), {}, Matrix3X<double>(3, c.n)};
  Random random(c.seed);
  s.r = lattice_placement(s.box, c.n, random);
  thermal_velocities(s.v, 1.0, random);
  // Melt the lattice elastically first: cooling starts from an equilibrium fluid.
  EventDrivenEngine<PeriodicBox<>> melt({.geometry = s.box, .positions = s.r, .velocities = s.v});
  melt.run_collisions(10 * c.n);
  s.r = melt.positions();
  s.v = melt.velocities();
  return s;
}

// Collisions per sphere per unit time at the start, from an elastic run of the same state.
double collision_frequency(const Start& s) {
  EventDrivenEngine<PeriodicBox<>> elastic(
      {.geometry = s.box, .positions = s.r, .velocities = s.v});
  const Index n = s.r.cols();
  elastic.run_collisions(5 * n);
  return 2.0 * double(elastic.counts().collisions) / (double(n) * elastic.time());
}

template <class Policies>
void run(const Case& c) {
  constexpr bool rough = !std::is_same_v<Policies, HardSpherePolicies>;
  const Start s = thermal_start(c);
  const double omega0 = collision_frequency(s);
  const double e = c.restitution;
  // Haff's law: dT/dt = −k ω T with ω ∝ √T, so T = T0/(1 + k ω0 t/2)², the energy reaching a
  // fraction f at t = (2/(k ω0)) (1/√f − 1); k = (1 − e²)/3 for smooth spheres, the rough
  // theory's rate otherwise (it holds for the sum of both temperatures once R has settled).
  const double k = rough ? rough_cooling_state(e, c.beta, solid).rate : (1 - e * e) / 3;
  const double haff = 2.0 / (k * omega0) * (1 / std::sqrt(c.target) - 1);
  typename Policies::collision rule;
  Matrix3X<double> spins;
  if constexpr (rough) {
    rule = {.restitution = e, .tangential_restitution = c.beta, .inertia = solid};
    // Spins at the theory's settled ratio, so the cooling is Haff's from the start.
    spins.resize(3, c.n);
    Random random(c.seed + 1000);
    thermal_velocities(spins, rough_cooling_state(e, c.beta, solid).ratio / (solid / 4), random);
  } else {
    rule = {.restitution = e};
  }
  EventDrivenEngine<PeriodicBox<>, Policies> engine(
      {.geometry = s.box,
       .positions = s.r,
       .velocities = s.v,
       .angular_velocities = spins,
       .collision = rule,
       .options = {.tc_duration = c.tc_over_free_time / omega0}});
  auto energy_now = [&] { return engine.kinetic_energy() + engine.rotational_energy(); };
  const double e0 = energy_now();
  const auto budget = std::int64_t(c.budget_per_sphere * double(c.n) / 2);  // each involves two
  const std::int64_t block = std::max<std::int64_t>(1, c.n / 20);
  const auto clock = std::chrono::steady_clock::now();
  double t_before = 0, e_before = e0, reached_time = NAN;
  while (engine.counts().collisions < budget) {
    engine.run_collisions(block);
    const double energy = energy_now();
    if (energy <= c.target * e0) {
      // Interpolate log E linearly over the block to the crossing.
      const double f = std::log(e_before / (c.target * e0)) / std::log(e_before / energy);
      reached_time = t_before + f * (engine.time() - t_before);
      break;
    }
    t_before = engine.time();
    e_before = energy;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  const EventCounts& counts = engine.counts();
  if constexpr (rough) {
    const double ratio = rotational_temperature(engine.angular_velocities(), solid, 1.0) /
                         granular_temperature(engine.velocities()).total;
    std::printf("%g,%.6g,%.6g,", c.beta, ratio, rough_cooling_state(e, c.beta, solid).ratio);
  }
  std::printf("%lld,%g,%g,%g,%llu,%g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g\n", static_cast<long long>(c.n),
              c.density, e, c.tc_over_free_time, static_cast<unsigned long long>(c.seed), c.target,
              std::isnan(reached_time) ? 0 : 1, reached_time / haff, engine.time() / haff,
              omega0, 2.0 * double(counts.collisions) / double(c.n),
              double(counts.events()) / double(c.n),
              counts.collisions > 0 ? double(counts.elastic_by_tc) / double(counts.collisions) : 0.0,
              seconds);
  std::fflush(stdout);
}

}  // namespace

// The rough study: what the TC model changes in a rough gas (β = 0) cooling to a tenth, and
// the collapse it prevents in a dense, strongly inelastic one cooling to a thousandth.
void rough_study(bool quick) {
  std::printf("beta,rotational_ratio,rotational_ratio_theory,");
  if (quick) {
    std::printf("n,density,restitution,tc_over_free_time,seed,target,cooled,time_over_haff,"
                "end_time_over_haff,collision_frequency,collisions_per_sphere,events_per_sphere,"
                "elastic_by_tc_fraction,wall_seconds\n");
    run<Rough>({.n = 200, .density = 0.3, .restitution = 0.7, .tc_over_free_time = 1e-2,
                .seed = 1, .budget_per_sphere = 200, .target = 0.1, .beta = 0});
    return;
  }
  std::printf("n,density,restitution,tc_over_free_time,seed,target,cooled,time_over_haff,"
              "end_time_over_haff,collision_frequency,collisions_per_sphere,events_per_sphere,"
              "elastic_by_tc_fraction,wall_seconds\n");
  for (const double density : {0.3, 0.8}) {
    for (const double e : {0.9, 0.5}) {
      for (const double tc : {0.0, 1e-3, 1e-2, 1e-1}) {
        for (const std::uint64_t seed : {1, 2, 3}) {
          run<Rough>({.n = 4000, .density = density, .restitution = e, .tc_over_free_time = tc,
                      .seed = seed, .budget_per_sphere = 2000, .target = 0.1, .beta = 0});
        }
      }
    }
  }
  for (const double tc : {0.0, 1e-3, 1e-2, 1e-1}) {
    for (const std::uint64_t seed : {1, 2, 3}) {
      run<Rough>({.n = 4000, .density = 0.8, .restitution = 0.3, .tc_over_free_time = tc,
                  .seed = seed, .budget_per_sphere = 2000, .target = 1e-3, .beta = 0});
    }
  }
}

int main(int argc, char** argv) try {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const bool rough = !args.empty() && args[0] == "--rough";
  const std::size_t rest = rough ? 1 : 0;
  const bool quick = args.size() > rest && args[rest] == "--quick";
  if (args.size() > rest + (quick ? 1 : 0)) {
    std::fprintf(stderr, "usage: accuracy_hard [--rough] [--quick]\n");
    return 2;
  }
  if (rough) {
    rough_study(quick);
    return 0;
  }
  std::printf("n,density,restitution,tc_over_free_time,seed,target,cooled,time_over_haff,"
              "end_time_over_haff,collision_frequency,collisions_per_sphere,events_per_sphere,"
              "elastic_by_tc_fraction,wall_seconds\n");
  if (quick) {
    run<HardSpherePolicies>({.n = 200, .density = 0.3, .restitution = 0.7, .tc_over_free_time = 1e-3, .seed = 1,
         .budget_per_sphere = 200, .target = 0.1});
    run<HardSpherePolicies>({.n = 200, .density = 0.8, .restitution = 0.3, .tc_over_free_time = 0, .seed = 1,
         .budget_per_sphere = 50, .target = 1e-3});
    return 0;
  }
  const std::vector<double> thresholds{0, 1e-4, 1e-3, 1e-2, 3e-2, 1e-1, 3e-1};
  // The error: cooling to a tenth, while the gas is still homogeneous and the exact dynamics
  // follow Haff's law; five seeds give the scatter.
  for (const double density : {0.3, 0.8}) {
    for (const double e : {0.9, 0.7, 0.5, 0.3}) {
      for (const double tc : thresholds) {
        for (const std::uint64_t seed : {1, 2, 3, 4, 5}) {
          run<HardSpherePolicies>({.n = 4000, .density = density, .restitution = e,
                                   .tc_over_free_time = tc, .seed = seed,
                                   .budget_per_sphere = 2000, .target = 0.1});
        }
      }
    }
  }
  // The slowdown: cooling on to a thousandth, through clustering, where strongly inelastic
  // dense gases collapse without the TC model.
  for (const double e : {0.5, 0.3}) {
    for (const double tc : thresholds) {
      for (const std::uint64_t seed : {1, 2, 3}) {
        run<HardSpherePolicies>({.n = 4000, .density = 0.8, .restitution = e,
                                 .tc_over_free_time = tc, .seed = seed,
                                 .budget_per_sphere = 2000, .target = 1e-3});
      }
    }
  }
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "%s\n", error.what());
  return 1;
}

// granlayer-hard: runs one event-driven hard-sphere scene and reports what it measured.
//
//   granlayer-hard --n 2048 --density 0.75 --collisions 2000000 --json
//
// Units: σ = m = 1, initial temperature kT = 1. Pressures are reported as P σ³ / (kT) with T the
// granular temperature measured at the end of the run.
//
// Driving (--forcing) and dissipation (--dissipation) are compile-time policies; this program
// instantiates every combination it offers: none + inelastic, and each of global-kick,
// local-kick, hot-wall with inelastic or global-sink. --kick is the kick's standard deviation
// per component: in the units above for inelastic runs (default 0.1), in units of √(2T) with
// T the initial temperature for the global sink (the paper's 0.1, the default). Ψ8 and the lateral pressure are sampled
// at fixed time intervals (about two collisions per sphere apart); their error bars come from
// block averaging of those samples.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <granlayer/dissipation/global_sink.hpp>
#include <granlayer/engine/event_driven.hpp>
#include <granlayer/forcing/hot_wall.hpp>
#include <granlayer/forcing/random_kicks.hpp>
#include <granlayer/geometry/density.hpp>
#include <granlayer/init/lattice_placement.hpp>
#include <granlayer/init/velocities.hpp>
#include <granlayer/observe/block_average.hpp>
#include <granlayer/observe/collisional_pressure.hpp>
#include <granlayer/observe/psi8.hpp>
#include <granlayer/observe/temperature.hpp>
#include <granlayer/observe/velocity_distribution.hpp>

using namespace granlayer;

namespace {
template <class Neighbors, class Forcing, class Dissipation>
struct Measured : HardSpherePolicies {
  using neighbors = Neighbors;
  using forcing = Forcing;
  using dissipation = Dissipation;
  using observer = CollisionalPressure;
};
}  // namespace

namespace {

struct Scene {
  std::optional<long> n;
  std::optional<double> side;
  double density = 0;
  double height = 1.75;
  double e = 1.0;
  std::optional<double> e_wall;
  long equilibrate = -1;  // default: 20 collisions per sphere
  long collisions = -1;   // default: 100 collisions per sphere
  std::uint64_t seed = 1;
  std::string geometry = "slab";
  std::string neighbors = "list";
  double skin = 0.2;
  double tc = -1;         // default: 0 if elastic, 1e-5 otherwise
  std::string forcing = "none";
  std::string dissipation = "inelastic";
  std::optional<double> kick;  // default 0.1 (see the file comment for its units)
  double kicks_per_collision = 1;
  bool json = false;
};

struct Results {
  Index n = 0;
  double density = 0;
  EventCounts counts;
  double sim_time = 0;
  double wall_seconds = 0;
  double energy_drift = 0;
  double max_overlap = 0;
  Temperature temperature;
  double pressure_lateral = 0, pressure_lateral_error = 0, pressure_normal = 0,
         pressure_normal_virial = 0;
  double psi8 = 0, psi8_error = 0;
  std::int64_t production_collisions = 0;
  double power_in = 0, power_out = 0;  // per unit time, over the production run
  Vec3<double> momentum = Vec3<double>::Zero();
  double kick = 0;  // the kick's standard deviation in the run's velocity units
  double kurtosis_horizontal = 0, kurtosis_vertical = 0;  // sample means (Maxwellian: 3)
};

// The kick size in velocity units: --kick for inelastic runs, --kick × √(2T₀) for the sink.
double kick_size(const Scene& scene) {
  const double kick = scene.kick.value_or(0.1);
  return scene.dissipation == "global-sink" ? kick * std::sqrt(2.0) : kick;
}

template <class Forcing>
Forcing make_forcing(const Scene& scene) {
  if constexpr (std::is_same_v<Forcing, HotWall>) {
    return HotWall(kick_size(scene));
  } else if constexpr (std::is_same_v<Forcing, NoForcing>) {
    return {};
  } else {
    return Forcing(KickOptions{.kick = kick_size(scene), .per_collision = scene.kicks_per_collision});
  }
}

template <class Policies, class G>
Results run(const G& geometry, Index n, const Scene& scene) {
  using Forcing = typename Policies::forcing;
  Random random(scene.seed);
  const Matrix3X<double> r = lattice_placement(geometry, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  const double e_wall = scene.e_wall.value_or(scene.e);
  const double tc = scene.tc >= 0 ? scene.tc : (scene.e < 1 || e_wall < 1 ? 1e-5 : 0.0);
  EventDrivenEngine<G, Policies> engine(
      geometry, r, v, {.restitution = scene.e, .wall_restitution = e_wall},
      {.tc_duration = tc, .skin = scene.skin}, make_forcing<Forcing>(scene), {}, scene.seed);

  const long equilibrate = scene.equilibrate >= 0 ? scene.equilibrate : 20 * long(n);
  const long production = scene.collisions >= 0 ? scene.collisions : 100 * long(n);
  const double t_start = engine.time();
  engine.run_collisions(equilibrate);
  const double rate = engine.counts().collisions > 0
                          ? double(engine.counts().collisions) / (engine.time() - t_start)
                          : 1.0;
  const double sample_interval = double(n) / rate;  // about two collisions per sphere

  Results out;
  out.n = n;
  out.density = density_of(geometry, n);
  const double e0 = engine.kinetic_energy();
  const std::int64_t c0 = engine.counts().collisions;
  Psi8Meter<G> psi8(geometry);
  BlockAverage psi8_samples, lateral_samples, normal_samples, normal_plate_samples;
  BlockAverage kurtosis_h, kurtosis_v;
  double injected = 0, dissipated = 0;
  const double production_start = engine.time();
  const auto clock_start = std::chrono::steady_clock::now();
  while (engine.counts().collisions - c0 < production) {
    engine.start_measurement();
    const std::int64_t before = engine.counts().events();
    engine.run_until(engine.time() + sample_interval);
    if (engine.counts().events() == before) break;  // nothing moves any more
    const PressureReading p = engine.observer().reading(engine.time(), geometry.lengths(),
                                                        geometry.diameter, PlateGeometry<G>);
    const Matrix3X<double> velocities = engine.velocities();
    const double t = granular_temperature(velocities).total;
    const VelocityKurtosis kurtosis = velocity_kurtosis(velocities);
    kurtosis_h.add(kurtosis.horizontal);
    kurtosis_v.add(kurtosis.vertical);
    lateral_samples.add(p.lateral / t);
    if constexpr (PlateGeometry<G>) {
      normal_samples.add(p.normal_from_virial / t);
      normal_plate_samples.add(p.normal_from_plates / t);
    } else {
      normal_samples.add(p.tensor.z() / t);
      normal_plate_samples.add(p.tensor.z() / t);
    }
    psi8_samples.add(psi8.measure(engine.positions()).global);
    injected += engine.energy_accounts().injected;
    dissipated += engine.energy_accounts().dissipated;
  }
  const double span = engine.time() - production_start;
  if (span > 0) {
    out.power_in = injected / span;
    out.power_out = dissipated / span;
  }
  out.momentum = engine.momentum();
  out.kurtosis_horizontal = kurtosis_h.mean();
  out.kurtosis_vertical = kurtosis_v.mean();
  out.kick = std::is_same_v<Forcing, NoForcing> ? 0.0 : kick_size(scene);
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  out.production_collisions = engine.counts().collisions - c0;
  out.counts = engine.counts();
  out.sim_time = engine.time();
  out.energy_drift = engine.kinetic_energy() / e0 - 1;
  out.max_overlap = engine.max_overlap();
  out.temperature = granular_temperature(engine.velocities());
  out.pressure_lateral = lateral_samples.mean();
  out.pressure_lateral_error = lateral_samples.standard_error();
  out.pressure_normal = normal_plate_samples.mean();
  out.pressure_normal_virial = normal_samples.mean();
  out.psi8 = psi8_samples.mean();
  out.psi8_error = psi8_samples.standard_error();
  return out;
}

void print(const Results& r, const Scene& scene, bool json) {
  const double cps = r.wall_seconds > 0 ? double(r.production_collisions) / r.wall_seconds : 0;
  if (json) {
    std::printf(
        "{\"n\": %td, \"density\": %.10g, \"geometry\": \"%s\", \"height\": %.10g, "
        "\"e\": %.10g, \"e_wall\": %.10g, \"seed\": %llu, \"neighbors\": \"%s\", "
        "\"collisions\": %lld, \"wall_collisions\": %lld, \"events\": %lld, "
        "\"sim_time\": %.10g, \"wall_seconds\": %.6g, \"collisions_per_second\": %.6g, "
        "\"energy_relative_drift\": %.6g, \"max_overlap\": %.6g, "
        "\"temperature\": %.10g, \"temperature_horizontal\": %.10g, "
        "\"temperature_vertical\": %.10g, \"pressure_lateral\": %.10g, "
        "\"pressure_lateral_error\": %.6g, \"pressure_normal\": %.10g, "
        "\"pressure_normal_virial\": %.10g, \"psi8\": %.10g, \"psi8_error\": %.6g, "
        "\"forcing\": \"%s\", \"dissipation\": \"%s\", \"kick\": %.10g, "
        "\"kicks_per_collision\": %.10g, \"power_in\": %.10g, \"power_out\": %.10g, "
        "\"momentum\": [%.10g, %.10g, %.10g], \"velocity_kurtosis_horizontal\": %.6g, "
        "\"velocity_kurtosis_vertical\": %.6g}\n",
        r.n, r.density, scene.geometry.c_str(), scene.height, scene.e,
        scene.e_wall.value_or(scene.e), static_cast<unsigned long long>(scene.seed),
        scene.neighbors.c_str(),
        static_cast<long long>(r.production_collisions),
        static_cast<long long>(r.counts.wall_collisions), static_cast<long long>(r.counts.events()),
        r.sim_time, r.wall_seconds, cps, r.energy_drift, r.max_overlap, r.temperature.total,
        r.temperature.horizontal, r.temperature.vertical, r.pressure_lateral,
        r.pressure_lateral_error, r.pressure_normal, r.pressure_normal_virial, r.psi8,
        r.psi8_error, scene.forcing.c_str(), scene.dissipation.c_str(), r.kick,
        scene.kicks_per_collision, r.power_in, r.power_out, r.momentum.x(), r.momentum.y(),
        r.momentum.z(), r.kurtosis_horizontal, r.kurtosis_vertical);
    return;
  }
  std::printf("N = %td, rho = %.4f (%s), e = %.3g\n", r.n, r.density, scene.geometry.c_str(), scene.e);
  std::printf("%lld collisions in %.3f s: %.3f M collisions/s (%lld events in all)\n",
              static_cast<long long>(r.production_collisions), r.wall_seconds, cps / 1e6,
              static_cast<long long>(r.counts.events()));
  std::printf("T = %.6g (horizontal %.6g, vertical %.6g), energy drift %.3g, max overlap %.3g\n",
              r.temperature.total, r.temperature.horizontal, r.temperature.vertical,
              r.energy_drift, r.max_overlap);
  std::printf("velocity kurtosis: horizontal %.4g, vertical %.4g (Maxwellian: 3)\n",
              r.kurtosis_horizontal, r.kurtosis_vertical);
  std::printf("P_xy/T = %.5g +- %.2g, P_N/T = %.5g (virial %.5g), Psi8 = %.4f +- %.4f\n",
              r.pressure_lateral, r.pressure_lateral_error, r.pressure_normal,
              r.pressure_normal_virial, r.psi8, r.psi8_error);
  if (scene.forcing != "none") {
    std::printf("%s + %s, kick %.4g: power in %.6g, out %.6g; momentum (%.3g, %.3g, %.3g)\n",
                scene.forcing.c_str(), scene.dissipation.c_str(), r.kick, r.power_in,
                r.power_out, r.momentum.x(), r.momentum.y(), r.momentum.z());
  }
}

// A value in the half-open interval (0, hi], with a message that says so (CLI11's Range prints
// its bounds to six decimals, so a lower bound of 1e-9 would read as 0).
CLI::Validator above_zero_up_to(double hi) {
  return CLI::Validator(
      [hi](std::string& text) -> std::string {
        double value = 0;
        try {
          value = std::stod(text);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!(value > 0 && value <= hi)) {
          return "value " + text + " is outside (0, " + detail::format_value(hi) + "]";
        }
        return {};
      },
      "(0, " + detail::format_value(hi) + "]");
}

// Contradictory settings are refused before anything runs.
void check_combination(const Scene& scene) {
  const double e_wall = scene.e_wall.value_or(scene.e);
  if (scene.dissipation == "global-sink") {
    if (scene.forcing == "none") {
      throw ParameterError("dissipation", "granlayer-hard: --dissipation global-sink needs a "
                                          "--forcing (it removes what the kicks put in)");
    }
    if (scene.e != 1 || e_wall != 1) {
      throw ParameterError("e", "granlayer-hard: the global sink keeps collisions elastic; "
                                "allowed: --e 1 and --e-wall 1 with --dissipation global-sink");
    }
  } else if (scene.forcing != "none" && scene.e == 1 && e_wall == 1) {
    throw ParameterError("forcing", "granlayer-hard: --forcing " + scene.forcing +
                                        " with elastic collisions and no sink heats without "
                                        "bound; give --e < 1 or --dissipation global-sink");
  }
  if (scene.forcing == "hot-wall" && scene.geometry != "slab") {
    throw ParameterError("forcing", "granlayer-hard: --forcing hot-wall needs plates; allowed "
                                    "only with --geometry slab");
  }
  if (scene.kick && scene.forcing == "none") {
    throw ParameterError("kick", "granlayer-hard: --kick given without a --forcing");
  }
}

template <class Neighbors, class Dissipation, class G>
Results dispatch_forcing(const G& geometry, Index n, const Scene& scene) {
  if (scene.forcing == "global-kick") return run<Measured<Neighbors, GlobalKick, Dissipation>>(geometry, n, scene);
  if (scene.forcing == "local-kick") return run<Measured<Neighbors, LocalKick, Dissipation>>(geometry, n, scene);
  if constexpr (PlateGeometry<G>) {
    if (scene.forcing == "hot-wall") return run<Measured<Neighbors, HotWall, Dissipation>>(geometry, n, scene);
  }
  throw ParameterError("forcing", "granlayer-hard: unsupported --forcing " + scene.forcing);
}

template <class Neighbors, class G>
Results dispatch_neighbors(const G& geometry, Index n, const Scene& scene) {
  if (scene.forcing == "none") return run<Measured<Neighbors, NoForcing, InelasticCollisions>>(geometry, n, scene);
  if (scene.dissipation == "global-sink") return dispatch_forcing<Neighbors, GlobalSink>(geometry, n, scene);
  return dispatch_forcing<Neighbors, InelasticCollisions>(geometry, n, scene);
}

template <class G>
Results dispatch(const G& geometry, Index n, const Scene& scene) {
  return scene.neighbors == "list" ? dispatch_neighbors<ShellLists>(geometry, n, scene)
                                   : dispatch_neighbors<CellCrossing>(geometry, n, scene);
}

}  // namespace

int main(int argc, char** argv) {
  Scene scene;
  CLI::App app{"granlayer-hard: one event-driven hard-sphere scene (units: sigma = m = 1, "
               "initial kT = 1)"};
  auto* n_option = app.add_option("--n", scene.n, "number of spheres")->check(CLI::Range(1L, 100000000L));
  auto* l_option = app.add_option("--l", scene.side, "box side L (sigma); slab: L x L x H")
                       ->check(CLI::PositiveNumber);
  n_option->excludes(l_option);
  app.add_option("--density", scene.density, "rho = N sigma^3 / V (slab: V = L^2 H)")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--height", scene.height, "plate gap H in sigma (slab)")->capture_default_str()
      ->check(CLI::Range(1.0, 10.0));
  app.add_option("--e", scene.e, "sphere-sphere restitution, (0, 1]")->capture_default_str()
      ->check(above_zero_up_to(1.0));
  app.add_option("--e-wall", scene.e_wall, "sphere-plate restitution, (0, 1]; default: e")
      ->check(above_zero_up_to(1.0));
  app.add_option("--equilibrate", scene.equilibrate,
                 "sphere-sphere collisions before measuring; default 20 N")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--collisions", scene.collisions,
                 "sphere-sphere collisions measured; default 100 N")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", scene.seed, "random seed")->capture_default_str();
  app.add_option("--geometry", scene.geometry, "slab or periodic")->capture_default_str()
      ->check(CLI::IsMember({"slab", "periodic"}));
  app.add_option("--neighbors", scene.neighbors,
                 "cells (cell lists, cell-crossing events) or list (shell neighbour lists)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cells", "list"}));
  app.add_option("--skin", scene.skin, "shell skin of --neighbors list, in sigma, (0, 1]")
      ->capture_default_str()
      ->check(above_zero_up_to(1.0));
  app.add_option("--tc", scene.tc,
                 "TC-model duration (time units); default 0 if elastic, else 1e-5")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--forcing", scene.forcing, "none, global-kick, local-kick or hot-wall")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "global-kick", "local-kick", "hot-wall"}));
  app.add_option("--dissipation", scene.dissipation,
                 "inelastic (collisions with --e, --e-wall) or global-sink (elastic collisions, "
                 "velocities rescaled after each kick to hold the kinetic energy)")
      ->capture_default_str()
      ->check(CLI::IsMember({"inelastic", "global-sink"}));
  app.add_option("--kick", scene.kick,
                 "kick standard deviation per component, > 0; default 0.1 (inelastic: in units "
                 "sigma = m = kT0 = 1; global-sink: in units of sqrt(2 T0))")
      ->check(above_zero_up_to(1e6));
  app.add_option("--kicks-per-collision", scene.kicks_per_collision,
                 "pair kicks per sphere-sphere collision, in [1e-9, 1e9] (global-kick, local-kick)")
      ->capture_default_str()
      ->check(above_zero_up_to(1e9));
  app.add_flag("--json", scene.json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  try {
    if (!scene.n && !scene.side) {
      throw ParameterError("n", "granlayer-hard: give --n or --l");
    }
    check_combination(scene);
    Results results;
    if (scene.geometry == "slab") {
      Slab<> slab{.lx = 1, .ly = 1, .height = scene.height};
      if (scene.n) {
        slab = square_slab_for_density<double>(*scene.n, scene.density, scene.height);
      } else {
        slab.lx = slab.ly = *scene.side;
      }
      const Index n = scene.n ? Index(*scene.n) : number_for_density(slab, scene.density);
      results = dispatch(slab, n, scene);
    } else {
      PeriodicBox<> box{.lx = 1, .ly = 1, .lz = 1};
      if (scene.n) {
        box = cubic_box_for_density<double>(*scene.n, scene.density);
      } else {
        box.lx = box.ly = box.lz = *scene.side;
      }
      const Index n = scene.n ? Index(*scene.n) : number_for_density(box, scene.density);
      results = dispatch(box, n, scene);
    }
    print(results, scene, scene.json);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  return 0;
}

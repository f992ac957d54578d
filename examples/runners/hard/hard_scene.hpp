#pragma once
// One event-driven hard-sphere scene, described by values (the runner's flags), run and measured.
// granlayer-hard runs one; granlayer-sweep runs many. The policies are compile-time types: every
// combination of neighbours, forcing and dissipation the programs offer is instantiated here and
// picked from the scene's strings.
//
// Units: σ = m = 1, initial temperature kT = 1. Pressures are P σ³ / (kT) with T the granular
// temperature. --kick is the kick's standard deviation per component: in the units above for
// inelastic runs (default 0.1), in units of √(2T) with T the initial temperature for the global
// sink (the paper's 0.1, the default). Ψ8 and the pressures are sampled at fixed time intervals
// (`sample_every` × N sphere–sphere collisions apart, 4 N by default, converted to time with the
// collision rate of the equilibration); their error bars come from block averaging.
//
// --forcing vibrated: the plates vibrate together, z_b = A sin(2πνt), under gravity, as in the
// soft-sphere runner. Lengths stay in σ, times are in seconds (g and A are converted with
// --diameter, in metres), and the run is set in simulated seconds (--settle, --time) or in
// collisions as the other scenes. The spheres start with T/m = 1e-4 m²/s² as in granlayer-soft,
// and samples come ten per period. The outputs named as in granlayer-soft are in its SI units:
// temperature_horizontal_si and temperature_vertical_si (time averages, m²/s²), power_in (the
// plates' work on the spheres per second, W for spheres of 7800 kg/m³; power_in_per_mass in
// W/kg), power_drive (the moving plates' work), power_out = power_dissipated (inelastic
// collisions) and power_lifted (the resting rule, engine/event_driven.hpp). The other outputs
// keep their units of σ and seconds; under gravity the pressure observer takes each v_z as
// constant between the sphere's events, so pressure_normal_virial is not reported (null), while
// pressure_normal (the plates' impulse) and pressure_lateral are exact. TC defaults to 1 µs.
// The x–y maps of granlayer-soft's --fields (number density, horizontal temperature, local Ψ8
// and the plates' power per unit area, in its SI units) are kept in bins of --bin σ; the
// runner writes them with --fields FILE.
#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <granlayer/checkpoint/checkpoint_file.hpp>
#include <granlayer/checkpoint/state_archive.hpp>
#include <granlayer/core/version.hpp>
#include <granlayer/collision/rough_hard_sphere.hpp>
#include <granlayer/dissipation/global_sink.hpp>
#include <granlayer/engine/event_driven.hpp>
#include <granlayer/forcing/hot_wall.hpp>
#include <granlayer/forcing/make_forcing.hpp>
#include <granlayer/forcing/random_kicks.hpp>
#include <granlayer/geometry/density.hpp>
#include <granlayer/init/compressed_placement.hpp>
#include <granlayer/init/lattice_placement.hpp>
#include <granlayer/init/velocities.hpp>
#include <granlayer/observe/block_average.hpp>
#include <granlayer/observe/collisional_pressure.hpp>
#include <granlayer/observe/energy_input.hpp>
#include <granlayer/observe/layer_fields.hpp>
#include <granlayer/observe/psi8.hpp>
#include <granlayer/observe/temperature.hpp>
#include <granlayer/observe/velocity_distribution.hpp>

#include "common/bin_size.hpp"
#include "common/paper_layer.hpp"
#include "common/run_checkpoint.hpp"
#include "common/run_control.hpp"
#include "common/start_checks.hpp"
#include "common/stored_scene_checks.hpp"
#include "common/trajectory_output.hpp"
#include "hard/hard_mixture.hpp"
#include "hard/stalled_clock.hpp"

namespace granlayer::programs {

/// The values the scene's string fields take; the runners check their flags against these.
inline const std::vector<std::string> forcing_names = {"none", "global-kick", "local-kick", "hot-wall",
                                                       "vibrated"};
inline const std::vector<std::string> dissipation_names = {"inelastic", "global-sink"};
/// The kick's standard deviation when none is given (units: see the file comment).
inline constexpr double default_kick = 0.1;
/// Collisions per sphere (× N) between samples when --sample-every is not given. The sampling
/// study of docs/accuracy.md finds the same error bars of Ψ8 and the pressures from every 0.125
/// to every 4 (the order's correlation time is longer), while each Ψ8 snapshot costs O(N): at
/// every 1 sampling took a fifth of the run (docs/performance.md).
inline constexpr double default_sample_every = 4;
/// The most pair kicks per collision the runners take: a collision's kicks are all given before
/// the next event, so the cost of a collision grows with them (at 1e4, 10^4 collisions took
/// minutes), and stronger driving is a larger kick.
inline constexpr double most_kicks_per_collision = 100;
/// Vibrated scenes: the plates' defaults are granlayer-soft's (common/paper_layer.hpp).
inline constexpr double vibrated_start_temperature = 1e-4;  // T/m, m²/s²
inline constexpr double steel_density = 7800;         // kg/m³: powers in W, as granlayer-soft
inline constexpr int samples_per_period = 10;

struct HardScene {
  std::optional<long> n;
  std::optional<double> side;
  double density = 0;
  double height = 1.75;
  double e = 1.0;
  std::optional<double> e_wall;
  long equilibrate = -1;  // sphere-sphere collisions; -1: equilibrate_per_sphere × N
  long collisions = -1;   // sphere-sphere collisions measured; -1: collisions_per_sphere × N
  double equilibrate_per_sphere = 20;
  double collisions_per_sphere = 100;
  std::uint64_t seed = 1;
  std::string geometry = "slab";
  std::string neighbors = "list";
  double skin = 0.3;
  double tc = -1;  // default: 0 if elastic, 1e-5 otherwise
  std::string forcing = "none";
  std::string dissipation = "inelastic";
  std::optional<double> kick;  // default: default_kick
  double kicks_per_collision = 1;
  // Collisions per sphere (× N) between samples of Ψ8 and the pressures; default:
  // default_sample_every, or the whole measurement when that is shorter. Vibrated: not used.
  std::optional<double> sample_every;
  // --forcing vibrated only:
  std::optional<double> frequency;    // ν (Hz)
  std::optional<double> gamma_accel;  // Γ = A (2πν)² / g
  std::optional<double> gravity;      // g (m/s²)
  std::optional<double> diameter;     // σ (m)
  std::optional<double> settle;       // simulated seconds before measuring, instead of --equilibrate
  std::optional<double> time;         // simulated seconds measured, instead of --collisions
  std::optional<double> bin;          // σ: the maps' bin size (default 0.25)
  // Rough spheres (collision/rough_hard_sphere.hpp): β, β_w (default β), μ and μ_w (given:
  // Walton's model; μ_w defaults to μ), the inertia factor q (default 2/5).
  double beta = -1;
  std::optional<double> beta_wall;
  std::optional<double> mu;
  std::optional<double> mu_wall;
  std::optional<double> inertia;
  // Mixtures (hard_mixture.hpp): species or a polydispersity, and the packing fraction.
  MixtureScene mixture;

  [[nodiscard]] double wall_restitution() const { return e_wall.value_or(e); }
  [[nodiscard]] double wall_tangential_restitution() const { return beta_wall.value_or(beta); }
  /// Spheres spin: a tangential restitution above −1 between spheres or at the plates.
  [[nodiscard]] bool rough() const { return beta > -1 || wall_tangential_restitution() > -1; }
  [[nodiscard]] RoughHardSphereCollision<double> rough_rule() const {
    constexpr double no_cap = std::numeric_limits<double>::infinity();
    return {.restitution = e,
            .wall_restitution = wall_restitution(),
            .tangential_restitution = beta,
            .wall_tangential_restitution = wall_tangential_restitution(),
            .friction = mu.value_or(no_cap),
            .wall_friction = mu_wall.value_or(mu.value_or(no_cap)),
            .inertia = inertia.value_or(0.4)};
  }
  /// Collisions take energy out: e < 1 or |β| < 1 between spheres, or (plates) at the plates.
  [[nodiscard]] bool dissipates(bool plates) const {
    const bool pairs = e < 1 || (rough() && std::abs(beta) < 1);
    const bool walls = wall_restitution() < 1 || (rough() && std::abs(wall_tangential_restitution()) < 1);
    return pairs || (plates && walls);
  }
  [[nodiscard]] bool vibrated() const { return forcing == "vibrated"; }
  /// g in σ/s² and the plates in σ and Hz (vibrated scenes).
  [[nodiscard]] double gravity_in_diameters() const {
    return gravity.value_or(default_gravity) / diameter.value_or(default_diameter);
  }
  [[nodiscard]] VibratedPlates<double> plates_in_diameters() const {
    return VibratedPlates<double>::from_acceleration(gamma_accel.value_or(default_gamma_accel),
                                                     frequency.value_or(default_frequency),
                                                     gravity_in_diameters());
  }

  /// Checkpoints start with the scene: a resumed run knows what it runs.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(n, side, density, height, e, e_wall, equilibrate, collisions, equilibrate_per_sphere,
            collisions_per_sphere, seed, geometry, neighbors, skin, tc, forcing, dissipation, kick,
            kicks_per_collision, sample_every, frequency, gamma_accel, gravity, diameter, settle,
            time, bin, beta, beta_wall, mu, mu_wall, inertia, mixture);
  }
};

struct HardResults {
  Index n = 0;
  double density = 0;
  EventCounts counts;
  double sim_time = 0;
  double wall_seconds = 0;
  double wall_seconds_events = 0;  // of wall_seconds, the time in the event loop (no sampling)
  double energy_drift = 0;
  double max_overlap = 0;
  Temperature temperature;
  // Rough scenes: I⟨|ω − Ω|²⟩/3 and Σ I|ω|²/2 at the end (run units), and (vibrated) the time
  // average of the former in m²/s².
  std::optional<double> temperature_rotational, energy_rotational, temperature_rotational_si;
  double pressure_lateral = 0, pressure_lateral_error = 0, pressure_normal = 0,
         pressure_normal_virial = 0;
  double psi8 = 0, psi8_error = 0;
  Index samples = 0;  // of Ψ8 and the pressures
  std::int64_t equilibration_collisions = 0;  // before the measurement; counts include them
  std::int64_t collisions_target = 0;         // what the measurement was asked to run
  std::int64_t production_collisions = 0;
  double power_in = 0, power_out = 0;  // per unit time, over the production run
  Vec3<double> momentum = Vec3<double>::Zero();
  double kick = 0;  // the kick's standard deviation in the run's velocity units
  double kurtosis_horizontal = 0, kurtosis_vertical = 0;  // sample means (Maxwellian: 3)
  Matrix3X<double> final_positions;  // the sphere centres at the end of the run
  double side = 0, height = 0;       // the box: L and H (slab) or L and L (periodic)
  std::int64_t process_collisions = 0;  // measured by this process (a resumed run: since then)
  // Vibrated scenes (SI units, see the file comment):
  double temperature_horizontal_si = 0, temperature_vertical_si = 0;  // time averages, m²/s²
  double power_in_per_mass = 0, power_drive_per_mass = 0, power_dissipated_per_mass = 0,
         power_lifted_per_mass = 0;  // W/kg
  double sphere_mass = 0;            // kg
  double amplitude = 0;              // A (m)
  double measured_time = 0;          // simulated seconds averaged over
  // The maps (vibrated): per bin x, y (m), number density (1/m²), horizontal temperature
  // (m²/s²), |mean ψ8|, the plates' power per unit area (W/m²), as granlayer-soft's --fields.
  std::vector<std::array<double, 6>> fields;
  Index bins_x = 0, bins_y = 0;
  // Mixtures: Σ π d³/6 / V, and each species at the end (hard_mixture.hpp).
  std::optional<double> packing_fraction;
  std::vector<SpeciesResult> species;
  HardScene scene;                      // what ran (resolved; from the checkpoint if resumed)
  RunEnding ending;
  // Why the run measured less than it was asked to, when it ended by itself ("" when it did all).
  std::string shortfall;

  /// Measured collisions per wall-clock second of this process.
  [[nodiscard]] double collisions_per_second() const {
    return wall_seconds > 0 ? double(process_collisions) / wall_seconds : 0;
  }
  /// The same per second of the event loop alone: the engine's rate, without what sampling,
  /// trajectories and checkpoints cost.
  [[nodiscard]] double collisions_per_second_events() const {
    return wall_seconds_events > 0 ? double(process_collisions) / wall_seconds_events : 0;
  }
};

namespace scene_detail {

// granlayer-hard's checkpoints: this, then the engine's type.
inline const std::string checkpoint_kind_prefix = "granlayer-hard/";

// The resolved scene as (flag name, value, is text) entries, every number exact: the
// checkpoint's description is them as a TOML scene file, a trajectory's metadata them one by one.
struct SceneEntry {
  std::string key, value;
  bool text;
};
inline std::vector<SceneEntry> scene_entries(const HardScene& s) {
  auto number = [](double x) {  // the shortest text that reads back as x: 0.2 stays "0.2"
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, x).ptr;
    return std::string(text, end);
  };
  std::vector<SceneEntry> entries = {
      {"n", std::to_string(s.n.value_or(0)), false},
      {"density", number(s.density), false},
      {"height", number(s.height), false},
      {"geometry", s.geometry, true},
      {"e", number(s.e), false},
      {"e-wall", number(s.wall_restitution()), false},
      {"tc", number(s.tc), false},
      {"forcing", s.forcing, true},
      {"dissipation", s.dissipation, true},
      {"kicks-per-collision", number(s.kicks_per_collision), false},
      {"neighbors", s.neighbors, true},
      {"skin", number(s.skin), false},
      {"seed", std::to_string(s.seed), false},
      {"equilibrate", std::to_string(s.equilibrate), false},
      {"collisions", std::to_string(s.collisions), false}};
  if (s.sample_every) entries.push_back({"sample-every", number(*s.sample_every), false});
  if (s.kick) entries.push_back({"kick", number(*s.kick), false});
  auto optional_number = [&](const char* key, const std::optional<double>& value) {
    if (value) entries.push_back({key, number(*value), false});
  };
  optional_number("frequency", s.frequency);
  optional_number("gamma-accel", s.gamma_accel);
  optional_number("gravity", s.gravity);
  optional_number("diameter", s.diameter);
  optional_number("settle", s.settle);
  optional_number("time", s.time);
  optional_number("bin", s.bin);
  if (s.rough()) {
    entries.push_back({"beta", number(s.beta), false});
    entries.push_back({"beta-wall", number(s.wall_tangential_restitution()), false});
    optional_number("mu", s.mu);
    optional_number("mu-wall", s.mu_wall);
    optional_number("inertia", s.inertia);
  }
  const auto list = [&](const char* key, const std::vector<double>& values) {
    if (values.empty()) return;
    std::string text = "[";
    for (std::size_t k = 0; k < values.size(); ++k) text += (k ? ", " : "") + number(values[k]);
    entries.push_back({key, text + "]", false});
  };
  list("diameters", s.mixture.diameters);
  list("fractions", s.mixture.fractions);
  list("masses", s.mixture.masses);
  optional_number("polydispersity", s.mixture.polydispersity);
  if (s.mixture.polydispersity) entries.push_back({"size-distribution", s.mixture.size_distribution, true});
  return entries;
}

// The scene as a TOML scene file that --scene reads back to the same run.
inline std::string scene_toml(const HardScene& s) {
  std::string toml;
  for (const SceneEntry& entry : scene_entries(s)) {
    toml += entry.key + " = " + (entry.text ? "\"" + entry.value + "\"" : entry.value) + "\n";
  }
  return toml;
}

template <class Neighbors, class Forcing, class Dissipation, class Collision = HardSphereCollision<>,
          class Sizes = EqualSpheres>
struct Measured : HardSpherePolicies {
  using sizes = Sizes;
  using collision = Collision;
  using neighbors = Neighbors;
  using forcing = Forcing;
  using dissipation = Dissipation;
  using observer = CollisionalPressure;
};

// The vibrated layer: plates vibrated together under gravity, the plates' work mapped.
template <class Neighbors, class Collision = HardSphereCollision<>>
struct Vibrated : Measured<Neighbors, NoForcing, InelasticCollisions, Collision> {
  using plates = VibratedPlates<double>;
  using body_force = Gravity<double>;
  using probe = PlateWorkMap<double>;
};

// The kick size in velocity units: --kick for inelastic runs, --kick × √(2T₀) for the sink.
inline double kick_size(const HardScene& scene) {
  const double kick = scene.kick.value_or(default_kick);
  return scene.dissipation == "global-sink" ? kick * std::sqrt(2.0) : kick;
}

// What every event-driven forcing is made from (forcing/make_forcing.hpp).
inline KickOptions kick_options(const HardScene& scene) {
  return {.kick = kick_size(scene), .per_collision = scene.kicks_per_collision};
}

// T/m at the start: 1, or (vibrated) granlayer-soft's start in m²/s², in σ²/s².
inline double start_temperature(const HardScene& scene) {
  if (!scene.vibrated()) return 1.0;
  const double diameter_m = scene.diameter.value_or(default_diameter);
  return vibrated_start_temperature / (diameter_m * diameter_m);
}

inline long collision_count(long given, double per_sphere, Index n) {
  return given >= 0 ? given : std::lround(per_sphere * double(n));
}

// What the runner accumulates besides the engine's state: kept in checkpoints after it.
struct Measurement {
  bool measuring = false;      // equilibration done
  double sample_interval = 0;  // time between samples
  double e0 = 0;               // kinetic energy when the measurement started
  std::int64_t c0 = 0;         // sphere-sphere collisions before it
  double start_time = 0;       // simulated time it started
  BlockAverage psi8, lateral, normal, normal_plate, kurtosis_h, kurtosis_v;
  double injected = 0, dissipated = 0;
  std::optional<TrajectoryProgress> trajectory;  // when the run writes one
  // Vibrated scenes: time-averaged temperatures (σ²/s²), plate work and the lift.
  BlockAverage temperature_h, temperature_v;
  double plate_work = 0, lifted = 0;
  std::optional<LayerFields<double>> fields;  // the snapshots' maps
  std::vector<double> map_work;               // per bin: both plates' work per unit area
  BlockAverage temperature_rot;               // rough vibrated scenes (σ²/s²)
  // The sample interval under way: its end in simulated time (-1: none open), its start, and
  // (no rate known yet: no equilibration) the collision count that ends the first one.
  double next_sample = -1, interval_start = 0;
  std::int64_t first_interval_end = 0;

  template <class Archive>
  void visit_state(Archive& archive) {
    archive(measuring, sample_interval, e0, c0, start_time, psi8, lateral, normal, normal_plate,
            kurtosis_h, kurtosis_v, injected, dissipated, trajectory, temperature_h,
            temperature_v, plate_work, lifted, fields, map_work, temperature_rot, next_sample,
            interval_start, first_interval_end);
  }
};

// I⟨|ω − Ω|²⟩/3 of a rough engine's spheres now (run units; a mixture's mass-weighted).
template <class Engine>
double rotational_temperature_of(const Engine& engine) {
  if constexpr (Engine::mixed) {
    return rotational_temperature(engine.angular_velocities(), engine.collision().inertia,
                                  engine.diameters(), engine.masses());
  } else {
    return rotational_temperature(engine.angular_velocities(), engine.collision().inertia,
                                  engine.geometry().diameter);
  }
}

template <class Policies, class G>
HardResults run(const G& geometry, Index n, HardScene scene, RunControl& control,
                const CheckpointContents* resumed) {
  using Forcing = typename Policies::forcing;
  using Engine = EventDrivenEngine<G, Policies>;
  constexpr bool vibrated = Engine::plates_move;
  constexpr bool mixed = Engine::mixed;
  const std::string kind = checkpoint_kind_prefix + state_kind<Engine>();
  std::optional<Engine> engine;
  Measurement m;
  // A mixture's sizes, drawn from the seed (the same in a resumed run).
  MixtureSizes sizes;
  if constexpr (mixed) sizes = mixture_sizes(scene.mixture, n, scene.seed);
  if (resumed != nullptr) {
    read_run_checkpoint<HardScene>(*resumed, kind, control.resume, engine, m);
    require_state_size(control.resume, n, engine->size());
    // --collisions on resume counts the collisions still to measure.
    if (control.further >= 0) {
      scene.collisions = long(control.further) +
                         long(m.measuring ? engine->counts().collisions - m.c0 : 0);
    }
  } else {
    Random random(scene.seed);
    // A mixture cannot start on a lattice: it is compressed from random centres.
    Matrix3X<double> r;
    if constexpr (mixed) {
      r = compressed_placement(geometry, sizes.diameters, random).positions;
    } else {
      r = lattice_placement(geometry, n, random);
    }
    Matrix3X<double> v(3, n);
    thermal_velocities(v, start_temperature(scene), random);
    if constexpr (mixed) {
      // Equal kT for every sphere at the start: velocities scaled by 1/√m.
      for (Index i = 0; i < n; ++i) v.col(i) /= std::sqrt(sizes.masses[i]);
    }
    // The scene is resolved (see resolve()): counts, e_wall and tc are explicit.
    typename Policies::collision collision;
    // Rough spheres start with their spins at the translational temperature (equipartition).
    Matrix3X<double> spins;
    if constexpr (Engine::spins) {
      collision = scene.rough_rule();
      spins.resize(3, n);
      const double moment = collision.inertia * geometry.diameter * geometry.diameter / 4;
      thermal_velocities(spins, start_temperature(scene) / moment, random);
    } else {
      collision = {.restitution = scene.e, .wall_restitution = scene.wall_restitution()};
    }
    const EventDrivenOptions options{.tc_duration = scene.tc, .skin = scene.skin};
    if constexpr (vibrated) {
      engine.emplace(typename Engine::Setup{
          .geometry = geometry,
          .positions = r,
          .velocities = v,
          .angular_velocities = spins,
          .collision = collision,
          .options = options,
          .plates = scene.plates_in_diameters(),
          .body_force = {.acceleration = scene.gravity_in_diameters()},
          .probe = PlateWorkMap<double>(XYBins<double>(geometry.lx, geometry.ly, *scene.bin)),
          .seed = scene.seed});
    } else {
      if constexpr (mixed) {
        // Spins at the translational temperature for each sphere's own moment of inertia.
        if constexpr (Engine::spins) {
          for (Index i = 0; i < n; ++i) {
            spins.col(i) *= geometry.diameter /
                            (sizes.diameters[i] * std::sqrt(sizes.masses[i]));
          }
        }
      }
      engine.emplace(typename Engine::Setup{.geometry = geometry,
                                            .positions = r,
                                            .velocities = v,
                                            .angular_velocities = spins,
                                            .diameters = sizes.diameters,
                                            .masses = sizes.masses,
                                            .collision = collision,
                                            .options = options,
                                            .forcing = make_forcing<Forcing>(kick_options(scene)),
                                            .seed = scene.seed});
    }
  }

  if (control.started) control.started();
  HardResults out;
  const std::int64_t production = scene.collisions;
  Psi8Meter<G> psi8(geometry);
  // Ψ8 with each pair's cutoff scaled by its contact distance in a mixture.
  auto measure_psi8 = [&](const Matrix3X<double>& positions) {
    if constexpr (mixed) {
      return psi8.measure(positions, sizes.diameters);
    } else {
      return psi8.measure(positions);
    }
  };
  // The temperature: a mixture's mass-weighted, in its centre-of-mass frame.
  auto temperature_of = [&](const Matrix3X<double>& velocities) {
    if constexpr (mixed) {
      return mixture_temperature(sphere_mass_temperatures(velocities, sizes.species, sizes.masses,
                                                          sizes.species_diameters.size()),
                                 sizes);
    } else {
      return granular_temperature(velocities);
    }
  };
  std::optional<TrajectoryOutput> trajectory;
  if (!control.trajectory.empty()) {
    io::TrajectoryMetadata metadata{{"program", "granlayer-hard"}, {"version", version_string()}};
    for (const SceneEntry& entry : scene_entries(scene)) {
      std::string key = entry.key;
      std::replace(key.begin(), key.end(), '-', '_');  // metadata keys are identifiers
      if (key == "time") key = "time_measured";         // "Time" is the frame's own
      metadata.emplace_back(key, entry.value);
    }
    trajectory.emplace(control.trajectory, control.every > 0 ? control.every : std::int64_t(n),
                       std::move(metadata), m.trajectory);
  }
  // A frame: positions, velocities and |psi8_i| of every sphere, now.
  auto write_frame = [&]() {
    const std::int64_t collisions = engine->counts().collisions;
    io::TrajectoryFrame frame{.time = engine->time(), .step = collisions,
                              .positions = engine->positions()};
    measure_psi8(frame.positions);
    frame.set_box(geometry)
        .add_vector("velocity", engine->velocities());
    if constexpr (mixed) {
      // The radius column OVITO and ASE read.
      const ArrayX<double> radii = 0.5 * sizes.diameters;
      frame.add_scalar("radius", std::vector<double>(radii.begin(), radii.end()));
    }
    if constexpr (Engine::spins) frame.add_vector("angular_velocity", engine->angular_velocities());
    frame.add_scalar("psi8", magnitudes(psi8.per_particle()));
    // The plates' offset z_b, in σ (vibrated scenes), as granlayer-soft's frames give it.
    if constexpr (vibrated) frame.add_metadata("bottom_plate", engine->plate_offset());
    trajectory->write(frame, collisions);
  };
  auto save = [&](const std::string& path) {
    if (trajectory) m.trajectory = trajectory->progress();
    write_run_checkpoint(path, kind, scene_toml(scene), scene, *engine, m);
  };
  // Between chunks: the progress line, a checkpoint when due, and an interrupt. True: stop.
  auto serve = [&]() {
    const std::int64_t collisions = engine->counts().collisions;
    if (control.progress != nullptr) {
      if (scene.time && m.measuring) {
        control.progress->update("measure", engine->time() - m.start_time, *scene.time,
                                 "simulated s");
      } else if (scene.settle && !m.measuring) {
        control.progress->update("settle", engine->time(), *scene.settle, "simulated s");
      } else if (m.measuring) {
        control.progress->update("measure", double(collisions - m.c0), double(production));
      } else {
        control.progress->update("equilibrate", double(collisions), double(scene.equilibrate));
      }
    }
    return serve_checkpoints(control, out.ending, "granlayer-hard", collisions, save);
  };
  control.schedule.start(engine->counts().collisions);

  // The engine runs in pieces of at most this many events (a few milliseconds to a tenth of a
  // second): between them the run serves signals, checkpoints and the progress line, and looks
  // for a stalled clock, however long a sample interval or a chunk is.
  constexpr std::int64_t events_per_piece = std::int64_t(1) << 16;
  StalledClock clock_watch(n);
  // Why a run whose clock stood still over `count` of `what` stops.
  auto stalled = [&](std::int64_t count, const char* what) {
    char why[400];
    std::snprintf(why, sizeof why,
                  "the clock stalled at t = %.10g: %lld %s without time advancing "
                  "(inelastic collapse: with e < 1 and --tc %g collisions come ever faster; "
                  "the TC model, --tc > 0 as inelastic scenes have by default, avoids it)",
                  engine->time(), static_cast<long long>(count), what, scene.tc);
    return std::string(why);
  };
  // Runs to simulated time `t` or the collision count `limit`, whichever comes first (or until no
  // event is left). True: the run must stop (a signal, or the clock stalled: out.shortfall).
  auto advance = [&](double t, std::int64_t limit) {
    while (true) {
      const bool reached = engine->run_until(t, limit, events_per_piece);
      if (clock_watch.stalled(engine->time(), engine->counts().events())) {
        out.shortfall = stalled(clock_watch.allowance(), "events");
        return true;
      }
      if (reached) return false;
      if (serve()) return true;
    }
  };

  // Equilibration in chunks of N collisions, so that interrupts and checkpoints are served.
  bool stop = false;
  while (!m.measuring) {
    // Settling in simulated seconds, or equilibrating in collisions.
    const bool settling = scene.settle ? engine->time() < *scene.settle
                                       : engine->counts().collisions < scene.equilibrate;
    if (settling) {
      const std::int64_t before = engine->counts().events();
      std::int64_t chunk = std::max<Index>(n, 1);
      if (!scene.settle) chunk = std::min<std::int64_t>(chunk, scene.equilibrate - engine->counts().collisions);
      if (trajectory) {
        if (trajectory->due(engine->counts().collisions)) write_frame();
        chunk = std::min(chunk, trajectory->next_frame() - engine->counts().collisions);
      }
      const double until = scene.settle ? *scene.settle : std::numeric_limits<double>::infinity();
      stop = advance(until, engine->counts().collisions + chunk);
      if (stop) break;
      const bool moved = engine->counts().events() != before;
      stop = serve();
      if (stop) break;
      if (moved) continue;  // else nothing moves any more: measure what there is
    }
    const std::int64_t done = engine->counts().collisions;
    m.measuring = true;
    // The first interval is counted in collisions (sample_every × N) and its length in time
    // sets the others: the rate where the measurement starts, whatever came before (a heating
    // or cooling equilibration, or none: free cooling from the first collision).
    m.sample_interval = 0;
    if constexpr (vibrated) {
      m.sample_interval = 1 / (samples_per_period * engine->plates().frequency);
      const XYBins<double>& bins = engine->probe().bins();
      m.fields.emplace(bins);
      m.map_work.assign(std::size_t(bins.count()), 0.0);
    }
    m.e0 = engine->kinetic_energy() + engine->rotational_energy();
    m.c0 = done;
    m.start_time = engine->time();
  }

  const std::int64_t process_c0 = engine->counts().collisions;
  const auto clock_start = std::chrono::steady_clock::now();
  auto measured_enough = [&] {
    // A whole number of sample intervals: the last sample ends the window.
    if (scene.time) return engine->time() - m.start_time >= *scene.time * (1 - 1e-12);
    return engine->counts().collisions - m.c0 >= production;
  };
  // The collision target is checked at every event (run_until's limit): a run stops at it.
  // Samples end whole intervals only; an interval the target (or a checkpoint at the end) leaves
  // open is continued by a resumed run, not restarted, so a run in parts is the run in one.
  const std::int64_t target =
      scene.time ? std::numeric_limits<std::int64_t>::max() : m.c0 + production;
  while (!stop && !measured_enough()) {
    if (m.next_sample < 0) {
      engine->start_measurement();
      m.interval_start = engine->time();
      if (m.sample_interval > 0) {
        m.next_sample = engine->time() + m.sample_interval;
        if (scene.time) m.next_sample = std::min(m.next_sample, m.start_time + *scene.time);
      } else {
        m.next_sample = std::numeric_limits<double>::infinity();
        m.first_interval_end =
            engine->counts().collisions + std::max<std::int64_t>(1, std::llround(scene.sample_every.value_or(default_sample_every) * double(n)));
      }
    }
    const bool counted = m.sample_interval <= 0;  // the first interval, in collisions
    const std::int64_t limit = counted ? std::min(target, m.first_interval_end) : target;
    const std::int64_t before = engine->counts().events();
    // Frames at exact collision counts: stopping at one and going on changes nothing.
    while (true) {
      if (trajectory && trajectory->due(engine->counts().collisions)) write_frame();
      const auto events_start = std::chrono::steady_clock::now();
      stop = advance(m.next_sample, trajectory ? std::min(limit, trajectory->next_frame()) : limit);
      out.wall_seconds_events +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - events_start).count();
      if (stop || !trajectory || !trajectory->due(engine->counts().collisions)) break;
    }
    if (stop) break;  // mid-interval: a resumed run continues it
    if (engine->counts().events() == before) {
      out.shortfall = "no event is left: the spheres are at rest, or cannot reach one another "
                      "or a plate";
      break;
    }
    // Stopped by a count: the first counted interval is complete; the target leaves an interval
    // open, with no partial sample.
    if (engine->counts().collisions >= limit) {
      if (!counted || engine->counts().collisions < m.first_interval_end) continue;
      m.sample_interval = engine->time() - m.interval_start;
      if (!(m.sample_interval > 0)) {
        // Collisions at one instant measure no rate: count as many again (a stalled clock
        // ends the run above).
        m.sample_interval = 0;
        m.first_interval_end =
            engine->counts().collisions +
            std::max<std::int64_t>(1, std::llround(scene.sample_every.value_or(default_sample_every) * double(n)));
        continue;
      }
    }
    m.next_sample = -1;
    const PressureReading p = engine->observer().reading(engine->time(), geometry.lengths(),
                                                         geometry.diameter, PlateGeometry<G>);
    const Matrix3X<double> velocities = engine->velocities();
    const Temperature temperature = temperature_of(velocities);
    const double t = temperature.total;
    const VelocityKurtosis kurtosis = velocity_kurtosis(velocities);
    m.kurtosis_h.add(kurtosis.horizontal);
    m.kurtosis_v.add(kurtosis.vertical);
    m.lateral.add(p.lateral / t);
    if constexpr (PlateGeometry<G>) {
      m.normal.add(p.normal_from_virial / t);
      m.normal_plate.add(p.normal_from_plates / t);
    } else {
      m.normal.add(p.tensor.z() / t);
      m.normal_plate.add(p.tensor.z() / t);
    }
    const Matrix3X<double> positions = engine->positions();
    m.psi8.add(measure_psi8(positions).global);
    m.injected += engine->energy_accounts().injected;
    m.dissipated += engine->energy_accounts().dissipated;
    if constexpr (vibrated) {
      m.temperature_h.add(temperature.horizontal);
      m.temperature_v.add(temperature.vertical);
      if constexpr (Engine::spins) m.temperature_rot.add(rotational_temperature_of(*engine));
      m.lifted += engine->energy_accounts().lifted;
      const auto& probe = engine->probe();
      m.plate_work += probe.totals().work(0) + probe.totals().work(1);
      m.fields->sample(positions, velocities, psi8.per_particle());  // ψ8_i of the sample above
      for (Index bin = 0; bin < probe.bins().count(); ++bin) {
        m.map_work[std::size_t(bin)] += probe.power_per_area(bin) * probe.totals().elapsed();
      }
    }
    stop = serve();
  }
  // A measurement without a sample has nothing to report: say why rather than print zeros.
  if (!stop && m.measuring && m.psi8.count() == 0 && out.shortfall.empty()) {
    const std::int64_t measured = engine->counts().collisions - m.c0;
    out.shortfall = engine->time() == m.start_time && measured > 0
                        ? stalled(measured, "measured collisions")
                        : std::string("no sample was taken");
  }
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  if (control.progress != nullptr) control.progress->finish();
  if (trajectory && !stop && trajectory->due(engine->counts().collisions)) write_frame();
  if (!stop && !control.checkpoint.empty()) {
    try {
      save(control.checkpoint);
      out.ending.checkpoint_written = control.checkpoint;
    } catch (const std::exception& error) {
      out.ending.checkpoint_failed = error.what();
    }
  }
  if (trajectory) trajectory->close();

  out.n = n;
  // A mixture's geometry has the largest diameter, not the unit: its density is N / V.
  out.density = mixed ? double(n) / geometry.volume() : density_of(geometry, n);
  // One size: η = π ρ / 6 (a mixture's is set below, from its spheres).
  out.packing_fraction = packing_fraction(out.density);
  const double span = engine->time() - m.start_time;
  if (m.measuring && span > 0) {
    out.power_in = m.injected / span;
    out.power_out = m.dissipated / span;
  }
  out.momentum = engine->momentum();
  out.kurtosis_horizontal = m.kurtosis_h.mean();
  out.kurtosis_vertical = m.kurtosis_v.mean();
  out.kick = std::is_same_v<Forcing, NoForcing> ? 0.0 : kick_size(scene);
  out.equilibration_collisions = m.measuring ? m.c0 : engine->counts().collisions;
  out.collisions_target = production;
  out.production_collisions = m.measuring ? engine->counts().collisions - m.c0 : 0;
  out.process_collisions = engine->counts().collisions - process_c0;
  out.counts = engine->counts();
  out.sim_time = engine->time();
  out.energy_drift =
      m.measuring ? (engine->kinetic_energy() + engine->rotational_energy()) / m.e0 - 1 : 0;
  if constexpr (Engine::spins) {
    out.temperature_rotational = rotational_temperature_of(*engine);
    out.energy_rotational = engine->rotational_energy();
  }
  out.max_overlap = engine->largest_overlap();
  out.temperature = temperature_of(engine->velocities());
  if constexpr (mixed) {
    out.packing_fraction = packing_fraction(sizes.diameters, geometry.volume());
    measure_psi8(out.final_positions = engine->positions());
    out.species = species_results(engine->velocities(), psi8.per_particle(), sizes);
  }
  out.pressure_lateral = m.lateral.mean();
  out.pressure_lateral_error = m.lateral.standard_error();
  out.pressure_normal = m.normal_plate.mean();
  out.pressure_normal_virial = m.normal.mean();
  out.psi8 = m.psi8.mean();
  out.psi8_error = m.psi8.standard_error();
  out.samples = Index(m.psi8.count());
  out.final_positions = engine->positions();
  out.side = geometry.lengths().x();
  out.height = geometry.lengths().z();
  out.scene = scene;
  if constexpr (vibrated) {
    const double d = scene.diameter.value_or(default_diameter);
    out.sphere_mass = steel_density * std::numbers::pi * d * d * d / 6;
    out.amplitude = engine->plates().amplitude * d;
    out.temperature_horizontal_si = m.temperature_h.mean() * d * d;
    out.temperature_vertical_si = m.temperature_v.mean() * d * d;
    if constexpr (Engine::spins) out.temperature_rotational_si = m.temperature_rot.mean() * d * d;
    out.measured_time = span;
    if (m.measuring && span > 0) {
      out.power_in_per_mass = m.plate_work / span * d * d;
      out.power_drive_per_mass = m.injected / span * d * d;
      out.power_dissipated_per_mass = m.dissipated / span * d * d;
      out.power_lifted_per_mass = m.lifted / span * d * d;
    }
    // power_in and power_out as granlayer-soft's: watts.
    out.power_in = out.power_in_per_mass * out.sphere_mass;
    out.power_out = out.power_dissipated_per_mass * out.sphere_mass;
    if (m.fields) {
      const XYBins<double>& bins = m.fields->bins();
      out.bins_x = bins.nx();
      out.bins_y = bins.ny();
      // σ → m: lengths × d, areas × d², speeds² × d²; work per mass and area keeps its number.
      for (Index bin = 0; bin < bins.count(); ++bin) {
        const Vec2<double> c = bins.center(bin);
        const double power = span > 0 ? m.map_work[std::size_t(bin)] / span : 0.0;
        out.fields.push_back({c.x() * d, c.y() * d, m.fields->number_density(bin) / (d * d),
                              m.fields->temperature_horizontal(bin) * d * d, m.fields->order(bin),
                              power * out.sphere_mass});
      }
    }
  }
  return out;
}

template <class Neighbors, class Dissipation, class Collision, class Sizes, class G>
HardResults dispatch_forcing(const G& geometry, Index n, const HardScene& scene, RunControl& control,
                             const CheckpointContents* resumed) {
  if (scene.forcing == "global-kick") return run<Measured<Neighbors, GlobalKick, Dissipation, Collision, Sizes>>(geometry, n, scene, control, resumed);
  if (scene.forcing == "local-kick") return run<Measured<Neighbors, LocalKick, Dissipation, Collision, Sizes>>(geometry, n, scene, control, resumed);
  if constexpr (PlateGeometry<G>) {
    if (scene.forcing == "hot-wall") return run<Measured<Neighbors, HotWall, Dissipation, Collision, Sizes>>(geometry, n, scene, control, resumed);
  }
  throw ParameterError("forcing", "unsupported --forcing " + scene.forcing);
}

template <class Neighbors, class Collision, class Sizes, class G>
HardResults dispatch_neighbors(const G& geometry, Index n, const HardScene& scene, RunControl& control,
                               const CheckpointContents* resumed) {
  // Vibrated mixtures are refused (check_mixture): only one size is built for them.
  if constexpr (PlateGeometry<G> && !Sizes::mixed) {
    if (scene.vibrated()) return run<Vibrated<Neighbors, Collision>>(geometry, n, scene, control, resumed);
  }
  if (scene.forcing == "none") return run<Measured<Neighbors, NoForcing, InelasticCollisions, Collision, Sizes>>(geometry, n, scene, control, resumed);
  // A global sink keeps collisions elastic and smooth: rough scenes are refused with it
  // (check_combination), and the engine refuses the pair at compile time.
  if constexpr (std::is_same_v<Collision, HardSphereCollision<>>) {
    if (scene.dissipation == "global-sink") return dispatch_forcing<Neighbors, GlobalSink, Collision, Sizes>(geometry, n, scene, control, resumed);
  }
  return dispatch_forcing<Neighbors, InelasticCollisions, Collision, Sizes>(geometry, n, scene, control, resumed);
}

template <class Collision, class G>
HardResults dispatch_collision(const G& geometry, Index n, const HardScene& scene, RunControl& control,
                               const CheckpointContents* resumed) {
  // Mixtures run with shell lists only (check_mixture), which keeps the programs' build short.
  if (scene.mixture.active()) {
    return dispatch_neighbors<ShellLists, Collision, MixedSpheres>(geometry, n, scene, control, resumed);
  }
  return scene.neighbors == "list"
             ? dispatch_neighbors<ShellLists, Collision, EqualSpheres>(geometry, n, scene, control, resumed)
             : dispatch_neighbors<CellCrossing, Collision, EqualSpheres>(geometry, n, scene, control, resumed);
}

template <class G>
HardResults dispatch(const G& geometry, Index n, const HardScene& scene, RunControl& control,
                     const CheckpointContents* resumed) {
  return scene.rough()
             ? dispatch_collision<RoughHardSphereCollision<>>(geometry, n, scene, control, resumed)
             : dispatch_collision<HardSphereCollision<>>(geometry, n, scene, control, resumed);
}

}  // namespace scene_detail

/// Contradictory settings are refused before anything runs.
inline void check_combination(const HardScene& scene) {
  const double e_wall = scene.wall_restitution();
  if (!scene.n && !scene.side) throw ParameterError("n", "give --n or --l");
  const bool slab = scene.geometry == "slab";
  check_mixture(scene.mixture, slab, scene.height, scene.vibrated(), scene.neighbors);
  if (scene.mixture.packing_fraction) {
    if (scene.density != 0) {
      throw ParameterError("packing-fraction", "give --density or --packing-fraction, not both");
    }
  } else if (scene.density == 0) {
    throw ParameterError("density", scene.mixture.active()
                                        ? "give --density (rho = N / V) or --packing-fraction"
                                        : "give --density, rho = N sigma^3 / V > 0");
  } else if (scene.mixture.active()) {
    const double eta = std::numbers::pi / 6 * scene.density * expected_mean_cube(scene.mixture);
    if (!(scene.density > 0 && eta < 0.7405)) {
      throw ParameterError("density", "--density " + detail::format_value(scene.density) +
                                          ": the mixture would pack at " +
                                          detail::format_value(eta) +
                                          "; allowed: a packing fraction below 0.7405");
    }
  }
  if (!scene.mixture.active()) {
    check_close_packing("--density", "value", scene.density, slab, scene.height, "--height");
  }
  if (scene.dissipation == "global-sink") {
    if (scene.forcing == "none") {
      throw ParameterError("dissipation", "--dissipation global-sink needs a --forcing (it "
                                          "removes what the kicks put in)");
    }
    if (scene.e != 1 || e_wall != 1) {
      throw ParameterError("e", "--e " + detail::format_value(scene.e) + ", --e-wall " +
                                    detail::format_value(e_wall) +
                                    ": the global sink keeps collisions elastic; allowed: --e 1 "
                                    "and --e-wall 1 with --dissipation global-sink");
    }
    if (scene.rough()) {
      throw ParameterError("beta", "--beta " + detail::format_value(scene.beta) + ", --beta-wall " +
                                       detail::format_value(scene.wall_tangential_restitution()) +
                                       ": the global sink keeps collisions elastic and smooth, so "
                                       "spins could never change; allowed: --beta -1 and "
                                       "--beta-wall -1 with --dissipation global-sink");
    }
  } else if (scene.vibrated() && !scene.dissipates(true)) {
    throw ParameterError("forcing", "--forcing vibrated with elastic collisions heats without "
                                    "bound; give --e < 1 or --e-wall < 1 (the soft contacts of "
                                    "the paper's layer restitute 0.869 and 0.905)");
  } else if (scene.forcing != "none" && !scene.dissipates(slab)) {
    // Without plates --e-wall takes nothing away.
    throw ParameterError("forcing", "--forcing " + scene.forcing +
                                        " with elastic collisions and no sink heats without "
                                        "bound; give --e < 1" + (slab ? " (or --e-wall < 1)" : "") +
                                        " or --dissipation global-sink");
  }
  if (!scene.rough() && (scene.mu || scene.mu_wall || scene.inertia)) {
    const char* flag = scene.mu ? "mu" : scene.mu_wall ? "mu-wall" : "inertia";
    throw ParameterError(flag, std::string("--") + flag +
                                   " describes rough spheres; allowed only with --beta or "
                                   "--beta-wall above -1 (at -1 the spheres are smooth and "
                                   "never spin)");
  }
  // Resolved, a periodic scene's wall values are its pair values, as e_wall is e.
  const bool beta_wall_apart = scene.wall_tangential_restitution() != scene.beta;
  const bool mu_wall_apart = scene.mu_wall && scene.mu_wall != scene.mu;
  if (!slab && (beta_wall_apart || mu_wall_apart)) {
    const char* flag = beta_wall_apart ? "beta-wall" : "mu-wall";
    throw ParameterError(flag, std::string("--") + flag +
                                   " needs plates: the periodic box has none; allowed only with "
                                   "--geometry slab");
  }
  if (!slab && e_wall != scene.e) {
    throw ParameterError("e-wall", "--e-wall " + detail::format_value(e_wall) +
                                       " needs plates: the periodic box has none; allowed only "
                                       "with --geometry slab");
  }
  if (scene.forcing == "hot-wall" && scene.geometry != "slab") {
    throw ParameterError("forcing", "--forcing hot-wall needs plates; allowed only with "
                                    "--geometry slab");
  }
  if (!(scene.kicks_per_collision > 0 && scene.kicks_per_collision <= most_kicks_per_collision)) {
    throw ParameterError("kicks-per-collision",
                         "--kicks-per-collision " + detail::format_value(scene.kicks_per_collision) +
                             ": allowed (0, 100]; a collision's kicks are all given before the "
                             "next event, so more would make each collision cost as much as "
                             "hundreds (for stronger driving, a larger --kick)");
  }
  if (scene.kicks_per_collision != 1 && scene.forcing != "global-kick" &&
      scene.forcing != "local-kick") {
    throw ParameterError("kicks-per-collision",
                         "--kicks-per-collision " + detail::format_value(scene.kicks_per_collision) +
                             " with --forcing " + scene.forcing +
                             ": pair kicks come only with --forcing global-kick or local-kick");
  }
  const bool vibrated_only_given = scene.frequency || scene.gamma_accel || scene.gravity ||
                                  scene.diameter || scene.settle || scene.time || scene.bin;
  if (vibrated_only_given && !scene.vibrated()) {
    throw ParameterError("forcing", "--frequency, --gamma-accel, --gravity, --diameter, --settle, "
                                    "--time and --bin describe vibrated plates; allowed only with "
                                    "--forcing vibrated (given: --forcing " + scene.forcing + ")");
  }
  if (scene.vibrated()) {
    if (!slab) {
      throw ParameterError("forcing", "--forcing vibrated needs plates; allowed only with "
                                      "--geometry slab");
    }
    if (scene.dissipation != "inelastic") {
      throw ParameterError("dissipation", "--forcing vibrated loses energy in its collisions; "
                                          "allowed only with --dissipation inelastic");
    }
    if (scene.kick) {
      throw ParameterError("kick", "--kick " + detail::format_value(*scene.kick) +
                                       " with --forcing vibrated: the plates are the drive; "
                                       "allowed only with --forcing global-kick, local-kick or "
                                       "hot-wall");
    }
    if (scene.sample_every) {
      throw ParameterError("sample-every", "--sample-every with --forcing vibrated: vibrated "
                                           "scenes sample ten times per period");
    }
    if (scene.settle && scene.equilibrate >= 0) {
      throw ParameterError("settle", "give --settle (seconds) or --equilibrate (collisions), "
                                     "not both");
    }
    if (scene.time && scene.collisions >= 0) {
      throw ParameterError("time", "give --time (seconds) or --collisions, not both");
    }
  }
  if (scene.kick && scene.forcing == "none") {
    throw ParameterError("kick", "--kick " + detail::format_value(*scene.kick) +
                                     " given without a --forcing; allowed only with --forcing "
                                     "global-kick, local-kick or hot-wall");
  }
}

/// The box side that `scene.n` spheres fill at `scene.density` (a square slab of the scene's
/// height, or a cube). `scene.n` must be set.
inline double side_for_n(const HardScene& scene) {
  return scene.geometry == "slab"
             ? square_slab_for_density<double>(*scene.n, scene.density, scene.height).lx
             : cubic_box_for_density<double>(*scene.n, scene.density).lx;
}

/// The scene with everything a run derives from it made explicit: both N and L, the collision
/// counts, the wall restitution, the TC duration and the kick. Two scenes that resolve alike run
/// alike (granlayer-sweep keys its rows on this).
inline HardScene resolve(HardScene scene) {
  check_combination(scene);
  // A mixture's packing fraction sets its number density: with N, from the spheres as drawn
  // (so that the fraction is the one asked for); with L, from the distribution's ⟨d³⟩.
  if (scene.mixture.packing_fraction) {
    const double mean_cube = scene.n ? mixture_sizes(scene.mixture, Index(*scene.n), scene.seed).mean_cube()
                                     : expected_mean_cube(scene.mixture);
    scene.density = *scene.mixture.packing_fraction / (std::numbers::pi / 6 * mean_cube);
    scene.mixture.packing_fraction.reset();
  }
  // Given N, the side follows from the density; given L, N does (rounded). Given both (a
  // resolved scene), both stay.
  const bool slab = scene.geometry == "slab";
  if (!scene.side) scene.side = side_for_n(scene);
  const double side = *scene.side;
  // The side from --n and --density, or N from --l and --density, within what the run takes.
  const double given_n = scene.n ? double(*scene.n)
                                 : scene.density * side * side * (slab ? scene.height : side);
  if (!(given_n <= 1e8)) {
    throw ParameterError("l", "--l " + detail::format_value(side) + " with --density " +
                                  detail::format_value(scene.density) + " makes " +
                                  detail::format_value(given_n) +
                                  " spheres, outside --n's range [1, 1e8]");
  }
  const double smallest = (scene.neighbors == "list" ? 3 * (1 + 2 * scene.skin) : 3) *
                          largest_possible_diameter(scene.mixture);
  if (!(side >= smallest * (1 + 1e-9))) {
    const std::string what = scene.n ? "--n " + std::to_string(*scene.n) + " with --density " +
                                           detail::format_value(scene.density) + ": box side "
                                     : std::string("--l: value ");
    throw ParameterError("l", what + detail::format_value(side) + " is outside (" +
                                  detail::format_value(smallest) + ", inf) (sigma): " +
                                  (scene.neighbors == "list"
                                       ? "the neighbour lists need 3 (1 + 2 --skin) sigma"
                                       : "the cells need 3 sigma") +
                                  "; give more spheres or a lower density");
  }
  const Index n = scene.n ? Index(*scene.n)
                  : slab  ? number_for_density(Slab<>{.lx = side, .ly = side, .height = scene.height},
                                               scene.density)
                          : number_for_density(PeriodicBox<>{.lx = side, .ly = side, .lz = side},
                                               scene.density);
  scene.n = long(n);
  scene.equilibrate = scene_detail::collision_count(scene.equilibrate, scene.equilibrate_per_sphere, n);
  scene.collisions = scene_detail::collision_count(scene.collisions, scene.collisions_per_sphere, n);
  scene.e_wall = scene.wall_restitution();
  // Vibrated scenes count in seconds: 1 µs makes 0.6 % of the paper layer's collisions elastic
  // and costs 2 % more events in resting-rule hops (docs/crosscheck.md).
  if (scene.tc < 0 && scene.vibrated()) scene.tc = 1e-6;
  if (scene.tc < 0) scene.tc = scene.dissipates(slab) ? 1e-5 : 0.0;
  if (scene.rough()) {
    scene.beta_wall = scene.wall_tangential_restitution();
    if (scene.mu) scene.mu_wall = scene.mu_wall.value_or(*scene.mu);
    scene.inertia = scene.inertia.value_or(0.4);
  }
  if (scene.vibrated()) {
    scene.frequency = scene.frequency.value_or(default_frequency);
    scene.gamma_accel = scene.gamma_accel.value_or(default_gamma_accel);
    scene.gravity = scene.gravity.value_or(default_gravity);
    scene.diameter = scene.diameter.value_or(default_diameter);
    scene.bin = scene.bin.value_or(0.25);
    check_bin_size(*scene.bin, side);
    if (scene.tc == 0) {
      throw ParameterError("tc", "--tc 0 with --forcing vibrated; allowed: (0, inf) seconds "
                                 "(it is the resting rule's hop; default 1e-5)");
    }
  }
  if (scene.forcing != "none" && !scene.vibrated()) scene.kick = scene.kick.value_or(default_kick);
  // Samples come every sample_every × N collisions: a measurement shorter than one has none.
  // Left out, the interval is the default, or the whole measurement when that is shorter.
  if (!scene.vibrated() && !scene.sample_every) {
    double every = default_sample_every;
    if (scene.collisions > 0) every = std::min(every, double(scene.collisions) / double(n));
    scene.sample_every = every;
  }
  const double per_sample = scene.sample_every.value_or(0) * double(n);
  if (!scene.vibrated() && scene.collisions > 0 && double(scene.collisions) < per_sample) {
    throw ParameterError("sample-every",
                         "--sample-every " + detail::format_value(*scene.sample_every) +
                             ": a sample every " + detail::format_value(per_sample) +
                             " collisions (x N = " + std::to_string(n) + "), more than the " +
                             std::to_string(scene.collisions) +
                             " measured (--collisions): no sample would be taken; allowed: up "
                             "to --collisions / N = " +
                             detail::format_value(double(scene.collisions) / double(n)));
  }
  return scene;
}

/// Throws ParameterError, naming --density and the most spheres it holds, unless the layered
/// start holds the `resolved` scene's N spheres in its box. granlayer-hard checks this before it
/// runs; granlayer-sweep lets such a point fail when it runs, reported among the others.
inline void check_layered_start_of(const HardScene& resolved) {
  if (resolved.mixture.active()) return;  // compressed, not layered (hard_mixture.hpp)
  const double side = *resolved.side;
  const Index n = Index(*resolved.n);
  if (resolved.geometry == "slab") {
    check_layered_start("--density", Slab<>{.lx = side, .ly = side, .height = resolved.height}, n);
  } else {
    check_layered_start("--density", PeriodicBox<>{.lx = side, .ly = side, .lz = side}, n);
  }
}

/// Builds the scene's geometry (a square slab or a cubic box, from N or L and the density),
/// places and melts the spheres, and measures. With `control.resume`, the scene and the state
/// come from that checkpoint instead (`given` is not used).
inline HardResults run_scene(const HardScene& given, RunControl& control) {
  std::optional<CheckpointContents> resumed;
  HardScene scene;
  if (!control.resume.empty()) {
    resumed = read_checkpoint_file(control.resume);
    if (resumed->kind.rfind(scene_detail::checkpoint_kind_prefix, 0) != 0) {
      throw RuntimeError("checkpoint " + control.resume + " was not written by granlayer-hard");
    }
    StateReader reader(resumed->state);
    reader(scene);
    // Held to a fresh scene's checks before anything is sized from it: the flags' own
    // validators, and the side its n and density give (the engine checks its own state).
    if (control.check_stored_scene) {
      StoredValues values;
      for (const auto& entry : scene_detail::scene_entries(scene)) {
        values.emplace_back(entry.key, entry.value);
      }
      control.check_stored_scene(values);
    }
    if (!(scene.n && scene.side && side_for_n(scene) == *scene.side)) {
      throw RuntimeError("checkpoint " + control.resume + " refused: its box side is not the one "
                         "its n and density give");
    }
  } else {
    scene = resolve(given);
  }
  const double side = *scene.side;
  const Index n = Index(*scene.n);
  const CheckpointContents* from = resumed ? &*resumed : nullptr;
  // A mixture's geometry has the largest diameter: it sizes the neighbour lists.
  const double diameter =
      scene.mixture.active() ? mixture_sizes(scene.mixture, n, scene.seed).largest() : 1.0;
  if (scene.geometry == "slab") {
    return scene_detail::dispatch(
        Slab<>{.lx = side, .ly = side, .height = scene.height, .diameter = diameter}, n, scene,
        control, from);
  }
  return scene_detail::dispatch(
      PeriodicBox<>{.lx = side, .ly = side, .lz = side, .diameter = diameter}, n, scene, control,
      from);
}

/// One run to its end, with no checkpoint, progress line or resumption.
inline HardResults run_scene(const HardScene& given) {
  RunControl control;
  return run_scene(given, control);
}

}  // namespace granlayer::programs

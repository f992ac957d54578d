// granlayer-soft: runs the soft-sphere (spring-dashpot, DEM) vibrated layer and reports what it
// measured.
//
//   granlayer-soft --n 2000 --l 44 --gamma-accel 3 --time 1 --json
//
// Units: SI, as in the reference paper (lengths in metres, times in seconds). Box side and plate
// gap are given in sphere diameters σ (--l, --gap) and converted. The contact parameters are per
// unit sphere mass (Y in 1/s², γ in 1/s); the sphere mass m = ρ_material π σ³ / 6 only converts
// the engine's powers per unit mass into watts.
//
// The spheres start on the layered lattice (lattice_placement), at rest in spin, with thermal
// velocities of T/m = 1e-4 m²/s². The run settles for --settle seconds, then the energy accounts
// restart and the averages cover the next --time seconds. Every --sample-every seconds a
// snapshot gives the horizontal and vertical temperatures (centre-of-mass velocity removed) and
// Ψ8; with --fields, the snapshots are also binned into x–y maps and the plates' work is
// recorded per bin (PlateWorkMap), otherwise only in total (PlateWorkTotals). --positions keeps
// the sphere centres of the snapshot nearest the middle of the window (the paper's figure marks
// them on its map of the energy input).
//
// Reported powers, over the averaging window:
//   power_in           the work the plates' contact forces do on the spheres, (F·v + τ·ω), per
//                      second, both plates, in W: the energy the layer receives. With still
//                      plates this is ≤ 0 (the plates' dashpots only take energy away);
//   power_in_per_mass  power_in / m (W per kg of one sphere's mass: the engine's own number);
//   power_drive        the work of the plates' motion, F·v_plate, per second (W): power_in plus
//                      what the plate contacts dissipate and store; exactly 0 for still plates;
//   power_dissipated_pairs, power_dissipated_plates
//                      what the dashpots dissipate in sphere–sphere and in sphere–plate
//                      contacts (W). In a steady state power_in balances the first and
//                      power_drive both; both balances close to O(dt);
//   power_kicks        with a kick forcing, what the kicks put in per second (W); in a steady
//                      state power_kicks + power_in balances power_dissipated_pairs.
// Also reported: max_overlap, the deepest contact (sphere–sphere or sphere–plate) of the whole
// run, settling included, in σ. A contact deeper than --overlap-limit (σ, default 0.15) stops
// the run with the spheres, the overlap and the time named; one deeper than 0.1 σ is reported
// on stderr as a warning (the linear spring law is stretched there).
// The plates' work changes sign within a period, so choose --time a whole number of periods
// (the defaults are 60 and 12 periods at 60 Hz) and --settle past the start's transient.
//
// Gravity 0 instantiates the NoGravity policy and an amplitude of 0 the StillPlates policy, so a
// scene without them computes neither. Γ is relative to g, so --gravity 0 needs --amplitude.
//
// --forcing global-kick or local-kick drives the layer by random pair kicks instead of the
// plates, which then stand still (their motion flags are refused): --kick-rate pair kicks per
// second per sphere (N × that in all), each giving two spheres equal and opposite velocity
// changes with components from N(0, kick²), kick = --kick (m/s). Local kicks draw the partner
// among the sphere's Verlet-list neighbours, within (1 + skin) σ. On average the kicks put in
// 3 kick² × rate per sphere per second (W/kg): power_kicks below. Gravity stays as given
// (--gravity 0 for a kicked gas between the plates, as in the paper's event-driven runs).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <granlayer/checkpoint/checkpoint_file.hpp>
#include <granlayer/checkpoint/state_archive.hpp>
#include <granlayer/collision/frictional_spring_dashpot.hpp>
#include <granlayer/collision/restitution.hpp>
#include <granlayer/collision/spring_dashpot.hpp>
#include <granlayer/core/random.hpp>
#include <granlayer/engine/time_stepped.hpp>
#include <granlayer/forcing/gravity.hpp>
#include <granlayer/forcing/make_forcing.hpp>
#include <granlayer/forcing/random_kicks.hpp>
#include <granlayer/forcing/timed_kicks.hpp>
#include <granlayer/forcing/vibrated_plates.hpp>
#include <granlayer/geometry/density.hpp>
#include <granlayer/init/lattice_placement.hpp>
#include <granlayer/init/velocities.hpp>
#include <granlayer/neighbor/verlet_list.hpp>
#include <granlayer/observe/energy_input.hpp>
#include <granlayer/observe/layer_fields.hpp>
#include <granlayer/observe/psi8.hpp>
#include <granlayer/observe/temperature.hpp>
#include <granlayer/observe/xy_bins.hpp>

#include "common/bin_size.hpp"
#include "common/cli_checks.hpp"
#include "common/command_line.hpp"
#include "common/interrupts.hpp"
#include "common/json_output.hpp"
#include "common/output_paths.hpp"
#include "common/run_checkpoint.hpp"
#include "common/run_control.hpp"
#include "common/run_control_options.hpp"
#include "common/trajectory_output.hpp"
#include "common/scene_file.hpp"
#include "common/shared_flags.hpp"
#include "common/stored_scene_checks.hpp"
#include "common/start_checks.hpp"
#include "common/table_file.hpp"

using namespace granlayer;
using programs::above_zero_up_to;
using programs::within;

namespace {

/// The paper's vibrated layer (rough spheres, spring-dashpot contacts: `Contact`, the paper's
/// SpringDashpot or, with --mu, FrictionalSpringDashpot) with the parts the command line
/// chooses.
template <class BodyForce, class Plates, class Probe, class Contact>
struct Layer : SoftSpherePolicies<> {
  using body_force = BodyForce;
  using plates = Plates;
  using probe = Probe;
  using collision = Contact;
};
/// The same layer between still plates, driven by pair kicks drawn by `Rule` (GlobalKick or
/// LocalKick).
template <class BodyForce, class Probe, class Rule, class Contact>
struct KickedLayer : Layer<BodyForce, StillPlates<>, Probe, Contact> {
  using forcing = TimedKicks<Rule>;
};

/// --forcing's choices: the plates' vibration, or pair kicks between still plates.
const std::vector<std::string> soft_forcing_names = {"vibrated", "global-kick", "local-kick"};
/// The kick's standard deviation per component (m/s) and the pair kicks per second per sphere
/// when none are given: 0.5 W/kg per sphere, which holds the paper's layer near the horizontal
/// temperature its vibrated plates give it (about 2e-3 m²/s²).
constexpr double default_kick = 0.04;
constexpr double default_kick_rate = 100;

/// T/m of the starting velocities (m²/s²): a slow gas the plates heat within a few periods.
constexpr double initial_temperature = 1e-4;
// Contacts deeper than this (σ) are reported on stderr, even below --overlap-limit.
constexpr double deep_overlap_warning = 0.1;

struct Scene {
  long n = 2000;
  double l = 44;                   // box side (σ)
  double gap = 1.75;               // plate gap H (σ)
  // The paper's plates (common/paper_layer.hpp), as granlayer-hard's with --forcing vibrated.
  double diameter = programs::default_diameter;        // σ (m)
  double frequency = programs::default_frequency;      // ν (Hz)
  double gamma_accel = programs::default_gamma_accel;  // Γ = A (2πν)² / g
  std::optional<double> amplitude;  // A (m); excludes --gamma-accel
  double gravity = programs::default_gravity;  // g (m/s²); 0: no gravity at all
  std::string forcing = "vibrated";  // or "global-kick", "local-kick" (still plates)
  std::optional<double> kick;        // m/s; default default_kick (kick forcings only)
  std::optional<double> kick_rate;   // pair kicks per second per sphere; default default_kick_rate
  std::optional<double> young, gamma_n;  // default: the paper's 1e7 s⁻², 200 s⁻¹
  double gamma_s = 200;
  std::optional<double> wall_young, wall_gamma_n, wall_gamma_s;  // default: the sphere values
  std::optional<double> restitution, contact_time;  // sphere–sphere e and t_c (s)
  // Coulomb friction, with --mu only: μ_w defaults to μ, k_t and k_tw (1/s²) to 2/7 Y, 2/7 Y_w.
  std::optional<double> mu, mu_wall, tangential_stiffness, wall_tangential_stiffness;
  double steps_per_contact = TimeStepOptions<>{}.steps_per_contact;
  double skin = TimeStepOptions<>{}.skin;
  double overlap_limit = TimeStepOptions<>{}.overlap_limit;  // σ
  double time = 1.0;               // averaging (s)
  double settle = 0.5;             // before averaging (s)
  double sample_every = 0.01;      // between snapshots (s)
  std::uint64_t seed = 1;
  int threads = 1;
  std::string thread_shares = "equal";  // or "by-speed" (ThreadShares)
  double material_density = 7800;  // kg/m³
  double bin = 0.25;               // map bin size (σ)
  std::optional<std::string> fields;
  std::optional<std::string> positions;  // sphere centres at the middle of the averaging window
  bool json = false;

  // Checkpoints start with the scene: a resumed run knows what it runs. Of --fields only
  // whether the map is kept: where it goes is an output, given again on resume, and equal
  // states give equal files.
  template <class Archive>
  void visit_state(Archive& archive) {
    bool mapped = fields.has_value();
    archive(n, l, gap, diameter, frequency, gamma_accel, amplitude, gravity, forcing, kick,
            kick_rate, young, gamma_n, gamma_s, wall_young, wall_gamma_n, wall_gamma_s,
            restitution, contact_time,
            steps_per_contact, skin, overlap_limit, time, settle, sample_every, seed, threads,
            thread_shares, material_density, bin, mapped, mu, mu_wall, tangential_stiffness,
            wall_tangential_stiffness);
    if constexpr (Archive::reading) {
      fields = mapped ? std::optional<std::string>(std::string()) : std::nullopt;
    }
  }
};

// The scene's values as their flags take them, for the checks of a resumed run's stored scene.
programs::StoredValues stored_values(const Scene& s) {
  using programs::number_text;
  programs::StoredValues values = {
      {"n", std::to_string(s.n)},
      {"l", number_text(s.l)},
      {"gap", number_text(s.gap)},
      {"diameter", number_text(s.diameter)},
      {"frequency", number_text(s.frequency)},
      {"gamma-accel", number_text(s.gamma_accel)},
      {"gravity", number_text(s.gravity)},
      {"forcing", s.forcing},
      {"gamma-s", number_text(s.gamma_s)},
      {"steps-per-contact", number_text(s.steps_per_contact)},
      {"skin", number_text(s.skin)},
      {"overlap-limit", number_text(s.overlap_limit)},
      {"time", number_text(s.time)},
      {"settle", number_text(s.settle)},
      {"sample-every", number_text(s.sample_every)},
      {"seed", std::to_string(s.seed)},
      {"threads", std::to_string(s.threads)},
      {"thread-shares", s.thread_shares},
      {"material-density", number_text(s.material_density)},
      {"bin", number_text(s.bin)}};
  const std::pair<const char*, const std::optional<double>*> optional[] = {
      {"amplitude", &s.amplitude},
      {"kick", &s.kick},
      {"kick-rate", &s.kick_rate},
      {"young", &s.young},
      {"gamma-n", &s.gamma_n},
      {"wall-young", &s.wall_young},
      {"wall-gamma-n", &s.wall_gamma_n},
      {"wall-gamma-s", &s.wall_gamma_s},
      {"restitution", &s.restitution},
      {"contact-time", &s.contact_time},
      {"mu", &s.mu},
      {"mu-wall", &s.mu_wall},
      {"tangential-stiffness", &s.tangential_stiffness},
      {"wall-tangential-stiffness", &s.wall_tangential_stiffness}};
  for (const auto& [flag, value] : optional) {
    if (value->has_value()) values.emplace_back(flag, number_text(**value));
  }
  return values;
}

// granlayer-soft's checkpoints: this, then the engine's type.
const std::string soft_checkpoint_kind = "granlayer-soft/";

/// What the command line leads to, before anything runs.
struct Setup {
  Slab<> slab;
  SpringDashpot<> contacts;  // the normal law and the shear, with friction or without
  std::optional<FrictionalSpringDashpot<>> friction;  // with --mu
  double amplitude = 0;  // m
  double mass = 0;       // kg
  TimedKickOptions kicks;  // with a kick forcing: m/s, pair kicks per second per sphere
};

bool kicking(const Scene& scene) { return scene.forcing != "vibrated"; }

/// One bin of the --fields maps.
struct FieldRow {
  double x, y, number_density, temperature_horizontal, psi8, power_in;
};

struct Results {
  Index n = 0;
  Index settle_steps = 0, steps = 0;
  double dt = 0, sim_time = 0;
  double wall_seconds = 0, wall_seconds_stepping = 0, wall_seconds_total = 0;
  int threads = 1;
  std::vector<Index> thread_spheres;  // each thread's band at the end
  double max_overlap = 0;  // σ, settling included
  Index samples = 0;
  double temperature_horizontal = 0, temperature_vertical = 0;
  double power_in = 0, power_in_bottom = 0, power_in_lid = 0, power_drive = 0,
         power_dissipated_pairs = 0, power_dissipated_plates = 0;  // W
  double power_kicks = 0;  // W, with a kick forcing
  Index kicks = 0;         // pair kicks in the averaging window
  double psi8 = 0, psi8_local = 0;
  Index bins_x = 0, bins_y = 0;
  std::vector<FieldRow> fields;
  Matrix3X<double> middle_positions;  // at the snapshot nearest the window's middle (m)
  double middle_time = 0;             // when (s)
  Scene scene;                        // what ran (from the checkpoint if resumed)
  programs::RunEnding ending;
};

// The contact law the flags describe: (Y, γ_n) directly or from (e, t_c), either one missing
// taken from the paper's sphere–sphere contact; the wall values default to the sphere's.
SpringDashpot<> contacts_of(const Scene& scene) {
  const SpringDashpot<> paper = SpringDashpot<>::paper();
  NormalContact<> sphere{.young = scene.young.value_or(paper.sphere.young),
                         .damping = scene.gamma_n.value_or(paper.sphere.damping)};
  if (scene.restitution || scene.contact_time) {
    sphere = contact_from_restitution(
        scene.restitution.value_or(restitution(paper.sphere, ContactPartner::sphere)),
        scene.contact_time.value_or(granlayer::contact_time(paper.sphere, ContactPartner::sphere)),
        ContactPartner::sphere);
  }
  SpringDashpot<> law{.sphere = sphere, .shear = scene.gamma_s,
                      .plate = {.young = scene.wall_young.value_or(sphere.young),
                                .damping = scene.wall_gamma_n.value_or(sphere.damping)},
                      .plate_shear = scene.wall_gamma_s.value_or(scene.gamma_s)};
  law.validate();
  return law;
}

// With --mu, the contact law with Coulomb friction on top of `viscous`.
std::optional<FrictionalSpringDashpot<>> friction_of(const Scene& scene,
                                                     const SpringDashpot<>& viscous) {
  if (!scene.mu) return std::nullopt;
  FrictionalSpringDashpot<> law = FrictionalSpringDashpot<>::with_friction(
      viscous, *scene.mu, scene.mu_wall.value_or(*scene.mu));
  law.tangential_stiffness = scene.tangential_stiffness.value_or(law.tangential_stiffness);
  law.plate_tangential_stiffness =
      scene.wall_tangential_stiffness.value_or(law.plate_tangential_stiffness);
  law.validate();
  return law;
}

// The contact law of a scene run with `Contact`.
template <class Contact>
Contact law_of(const Setup& setup) {
  if constexpr (std::is_same_v<Contact, FrictionalSpringDashpot<>>) {
    return *setup.friction;
  } else {
    return setup.contacts;
  }
}

// The flags that mean nothing with the forcing chosen: the kick flags without kicks, the plates'
// motion with them (the plates stand still). --gamma-accel and --frequency are refused when
// they differ from their defaults, which every written scene holds.
void check_forcing_flags(const Scene& scene) {
  if (!kicking(scene)) {
    for (const auto& [flag, value] : {std::pair{"kick", scene.kick},
                                      std::pair{"kick-rate", scene.kick_rate}}) {
      if (value) {
        throw ParameterError("forcing", "granlayer-soft: --" + std::string(flag) + " " +
                                            detail::format_value(*value) +
                                            " given with --forcing vibrated; allowed only with "
                                            "--forcing global-kick or local-kick");
      }
    }
    return;
  }
  const Scene defaults;
  const auto still = [&](const char* flag, const std::string& value) {
    throw ParameterError("forcing", "granlayer-soft: --" + std::string(flag) + " " + value +
                                        " with --forcing " + scene.forcing +
                                        ": the kicks drive the layer and the plates stand "
                                        "still; allowed only with --forcing vibrated");
  };
  if (scene.amplitude) still("amplitude", detail::format_value(*scene.amplitude));
  if (scene.gamma_accel != defaults.gamma_accel) {
    still("gamma-accel", detail::format_value(scene.gamma_accel));
  }
  if (scene.frequency != defaults.frequency) {
    still("frequency", detail::format_value(scene.frequency));
  }
}

// Contradictory settings are refused before anything runs.
Setup setup_of(const Scene& scene) {
  check_forcing_flags(scene);
  if (!kicking(scene) && !scene.amplitude && scene.gravity == 0 && scene.gamma_accel != 0) {
    throw ParameterError("gamma-accel", "granlayer-soft: --gamma-accel " +
                                            detail::format_value(scene.gamma_accel) +
                                            " is the plate acceleration in units of g and means "
                                            "nothing with --gravity 0; give the plates' "
                                            "--amplitude (m) instead, or --gamma-accel 0");
  }
  programs::check_bin_size(scene.bin, scene.l);
  Setup setup;
  const double sigma = scene.diameter;
  setup.slab = {.lx = scene.l * sigma, .ly = scene.l * sigma, .height = scene.gap * sigma,
                .diameter = sigma};
  setup.slab.validate();
  programs::check_close_packing("--n, --l", "density", density_of(setup.slab, Index(scene.n)),
                                true, scene.gap, "--gap");
  programs::check_layered_start("--n, --l", setup.slab, Index(scene.n));
  setup.contacts = contacts_of(scene);
  setup.friction = friction_of(scene, setup.contacts);
  if (setup.friction) {
    // Before anything is written: the tangential springs can set a tighter limit than the
    // normal ones (the spheres here always spin).
    detail::require_stable_step(*setup.friction, /*rotates=*/true,
                                setup.friction->contact_time() / scene.steps_per_contact,
                                scene.steps_per_contact);
  }
  if (setup.friction && scene.threads > 1) {
    throw ParameterError("threads", "value " + std::to_string(scene.threads) +
                                        " with --mu is outside [1, 1]: friction keeps each "
                                        "contact's history, on one thread");
  }
  // Accepted, but said: threads beyond the cores, or with few spheres each, mostly wait for one
  // another, and the run can be many times slower than on one thread.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (scene.threads > 1 && (unsigned(scene.threads) > cores || scene.n < 64 * scene.threads)) {
    std::fprintf(stderr,
                 "granlayer-soft: warning: --threads %d for %ld spheres on %u cores: %s; the "
                 "threads will mostly wait for one another (one thread per core and 64 spheres "
                 "or more per thread run well)\n",
                 scene.threads, static_cast<long>(scene.n), cores,
                 unsigned(scene.threads) > cores ? "more threads than cores"
                                                 : "fewer than 64 spheres per thread");
  }
  if (kicking(scene)) {
    setup.kicks = {.kick = scene.kick.value_or(default_kick),
                   .rate = scene.kick_rate.value_or(default_kick_rate)};
    setup.kicks.validate();
    // The engine's own dt: at most one pair kick per sphere and step.
    setup.kicks.validate_step(setup.contacts.contact_time() / scene.steps_per_contact);
    if (scene.n < 2) {
      throw ParameterError("forcing", "granlayer-soft: --n " + std::to_string(scene.n) +
                                          " with --forcing " + scene.forcing +
                                          ": pair kicks need at least 2 spheres");
    }
  } else if (scene.amplitude) {
    setup.amplitude = *scene.amplitude;
  } else if (scene.gamma_accel > 0) {
    setup.amplitude =
        VibratedPlates<>::from_acceleration(scene.gamma_accel, scene.frequency, scene.gravity)
            .amplitude;
  }
  setup.mass = scene.material_density * std::numbers::pi * sigma * sigma * sigma / 6;
  return setup;
}

// Local kicks draw partners from the Verlet list, within (1 + skin) σ: a layered start spaced
// wider than that lists none, and the first kick would find no sphere with a partner. Refused
// here, before anything runs, with the skin that would do.
void check_local_kick_start(const Scene& scene, const Setup& setup) {
  if (scene.forcing != "local-kick") return;
  const double sigma = setup.slab.diameter;
  Random random(scene.seed);
  const Matrix3X<double> start = lattice_placement(setup.slab, Index(scene.n), random);
  // Far enough to name the nearest pair, within what a cell grid of the box allows.
  const double reach = std::min(3 * sigma, 0.5 * std::min(setup.slab.lx, setup.slab.ly));
  VerletList<> list(setup.slab, sigma, reach - sigma);
  list.rebuild(start);
  double nearest = std::numeric_limits<double>::infinity();
  list.for_each_pair(start, [&](Index, Index, const Vec3<double>& d) {
    nearest = std::min(nearest, d.norm());
  });
  if (nearest < (1 + scene.skin) * sigma) return;
  const double skin_needed = std::ceil((nearest / sigma - 1) * 100 + 1e-9) / 100;
  const std::string remedy =
      std::isfinite(nearest) && skin_needed <= 2
          ? "allowed: --skin " + detail::format_value(skin_needed) +
                " or more (the nearest are " + detail::format_value(nearest / sigma) +
                " sigma apart), or more spheres"
          : "allowed: more spheres";
  throw ParameterError("forcing",
                       "granlayer-soft: --forcing local-kick: no two spheres of the layered start "
                       "(--n " + std::to_string(scene.n) + " in --l " +
                           detail::format_value(scene.l) + ") are within (1 + --skin) sigma = " +
                           detail::format_value(1 + scene.skin) +
                           " sigma, so no sphere has a neighbour to kick; " + remedy);
}

template <class BodyForce>
BodyForce make_gravity(const Scene& scene) {
  if constexpr (std::is_same_v<BodyForce, NoGravity>) {
    return {};
  } else {
    return {.acceleration = scene.gravity};
  }
}

template <class Plates>
Plates make_plates(const Scene& scene, const Setup& setup) {
  if constexpr (std::is_same_v<Plates, StillPlates<>>) {
    return {};
  } else {
    return {.amplitude = setup.amplitude, .frequency = scene.frequency};
  }
}

template <class Probe>
Probe make_probe(const Scene& scene, const Setup& setup) {
  if constexpr (std::is_same_v<Probe, PlateWorkMap<>>) {
    return PlateWorkMap<>(XYBins<>(setup.slab.lx, setup.slab.ly, scene.bin * setup.slab.diameter));
  } else {
    return {};
  }
}

template <class Probe>
const PlateWorkTotals<>& totals_of(const Probe& probe) {
  if constexpr (std::is_same_v<Probe, PlateWorkMap<>>) {
    return probe.totals();
  } else {
    return probe;
  }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// What the runner accumulates besides the engine's state: kept in checkpoints after it.
struct Averages {
  bool averaging = false;    // settling done
  Index settle_steps = 0;
  double settle_overlap = 0;  // the deepest contact while settling (the reset forgets it)
  // The window's steps, split evenly into snapshots: snapshot k ends at step
  // base_done + (total - base_done)(k - base_k)/(snapshots - base_k) of the window. A resumed
  // run that extends the window starts a new even split from where it stood.
  Index total = 0, snapshots = 0, done = 0, k = 0, base_done = 0, base_k = 0;
  double sum_th = 0, sum_tv = 0, sum_psi8 = 0, sum_psi8_local = 0;
  Index samples = 0;
  Index kicks_before = 0;  // pair kicks given while settling
  Matrix3X<double> middle_positions;
  double middle_time = 0;
  std::optional<LayerFields<>> fields;
  std::optional<programs::TrajectoryProgress> trajectory;  // when the run writes one

  template <class Archive>
  void visit_state(Archive& archive) {
    archive(averaging, settle_steps, settle_overlap, total, snapshots, done, k, base_done, base_k,
            sum_th, sum_tv, sum_psi8, sum_psi8_local, samples, kicks_before, middle_positions,
            middle_time, fields, trajectory);
  }
};

// The snapshots of the averaging window: `steps` more, about --sample-every apart.
void plan_window(Averages& a, Index steps, double duration, double sample_every) {
  a.base_done = a.done;
  a.base_k = a.k;
  a.total = a.done + steps;
  a.snapshots =
      a.k + std::max<Index>(1, Index(std::llround(std::min(duration / sample_every, double(steps)))));
}

template <class Policies>
Results run(Scene scene, const Setup& setup, programs::RunControl& control,
            const CheckpointContents* resumed) {
  using Probe = typename Policies::probe;
  using Engine = TimeSteppedEngine<Policies>;
  constexpr bool mapping = std::is_same_v<Probe, PlateWorkMap<>>;
  const auto clock_start = std::chrono::steady_clock::now();
  const std::string kind = soft_checkpoint_kind + state_kind<Engine>();

  const Index n = Index(scene.n);
  std::optional<Engine> engine;
  Averages a;
  Results out;
  if (resumed != nullptr) {
    programs::read_run_checkpoint<Scene>(*resumed, kind, control.resume, engine, a);
    programs::require_state_size(control.resume, n, engine->particles().size());
  } else {
    Random random(scene.seed);
    RoughSphereStore<> store(n);
    store.positions() = lattice_placement(setup.slab, n, random);
    thermal_velocities(store.velocities(), initial_temperature, random);
    engine.emplace(typename Engine::Setup{
        .geometry = setup.slab,
        .particles = std::move(store),
        .collision = law_of<typename Policies::collision>(setup),
        .options = {.steps_per_contact = scene.steps_per_contact,
                    .skin = scene.skin,
                    .threads = scene.threads,
                    .thread_shares = scene.thread_shares == "by-speed" ? ThreadShares::by_speed
                                                                       : ThreadShares::equal,
                    .overlap_limit = scene.overlap_limit},
        .forcing = make_forcing<typename Policies::forcing>(setup.kicks),
        .plates = make_plates<typename Policies::plates>(scene, setup),
        .body_force = make_gravity<typename Policies::body_force>(scene),
        .probe = make_probe<Probe>(scene, setup),
        .seed = scene.seed});
  }
  // Settling and averaging go in chunks of one snapshot interval, whether a checkpoint is
  // written or not: a run that writes checkpoints ends as one that does not.
  const Index chunk = std::max<Index>(1, engine->steps_for(scene.sample_every));
  const Index settle_target = engine->steps_for(scene.settle);
  if (resumed != nullptr && control.further_time > 0) {
    if (a.averaging) {
      plan_window(a, engine->steps_for(control.further_time), control.further_time,
                  scene.sample_every);
    }
    // The stored scene's --time becomes the whole window's.
    scene.time = a.averaging ? double(a.total) * engine->dt() : control.further_time;
  }

  Psi8Meter<Slab<>> psi8(setup.slab);
  std::optional<programs::TrajectoryOutput> trajectory;
  if (!control.trajectory.empty()) {
    trajectory.emplace(control.trajectory, control.every > 0 ? control.every : 1,
                       io::TrajectoryMetadata{{"program", "granlayer-soft"},
                                              {"version", version_string()},
                                              {"seed", std::to_string(scene.seed)}},
                       a.trajectory);
  }
  // A frame: positions, velocities, spins and |psi8_i| of every sphere, and where the bottom
  // plate is (the lid is a gap above it).
  auto write_frame = [&]() {
    const auto& particles = engine->particles();
    io::TrajectoryFrame frame{.time = engine->time(), .step = engine->steps(),
                              .positions = particles.positions()};
    psi8.measure(frame.positions);
    frame.set_box(setup.slab)
        .add_vector("velocity", particles.velocities())
        .add_vector("angular_velocity", particles.angular_velocities())
        .add_scalar("psi8", programs::magnitudes(psi8.per_particle()))
        .add_metadata("bottom_plate", engine->plates().offset(engine->time()));
    trajectory->write(frame, engine->steps());
  };
  // Frames fall on the ends of chunks (one snapshot interval): splitting a chunk would change
  // the run (see the chunks above).
  auto frame_if_due = [&]() {
    if (trajectory && trajectory->due(engine->steps())) write_frame();
  };
  auto save = [&](const std::string& path) {
    if (trajectory) a.trajectory = trajectory->progress();
    programs::write_run_checkpoint(path, kind, control.scene_record, scene, *engine, a);
  };
  // Between chunks: the progress line, a checkpoint when due, and an interrupt. True: stop.
  auto serve = [&]() {
    if (control.progress != nullptr) {
      if (a.averaging) {
        control.progress->update("average", double(a.done), double(a.total));
      } else {
        control.progress->update("settle", double(engine->steps()), double(settle_target));
      }
    }
    return programs::serve_checkpoints(control, out.ending, "granlayer-soft", engine->steps(),
                                       save);
  };
  control.schedule.start(engine->steps());

  // Steps go in pieces that end at whole multiples of `piece` steps (about 4·10⁶ particle-steps,
  // tens of milliseconds), at the same steps in every run: between pieces a signal is seen
  // within a fraction of a second however long a snapshot interval is, and a run stopped by
  // one and resumed splits its steps as the run that was not (a split changes the rounding of
  // the leapfrog's joined half kicks).
  const Index piece = std::max<Index>(1, (Index(1) << 22) / std::max<Index>(1, n));
  // Runs to step `until` (engine->steps()); false when a signal came first.
  auto run_to = [&](Index until) {
    while (engine->steps() < until) {
      if (programs::interrupt_signal() != 0) return false;
      engine->run(std::min(until, (engine->steps() / piece + 1) * piece) - engine->steps());
    }
    return true;
  };

  bool stop = false;
  if (resumed == nullptr) frame_if_due();
  while (!a.averaging && !stop) {
    if (engine->steps() < settle_target) {
      // Chunks end at whole multiples of `chunk`, resumed or not.
      if (!run_to(std::min(settle_target, (engine->steps() / chunk + 1) * chunk))) {
        stop = serve();  // the signal: a checkpoint mid-chunk
        break;
      }
      frame_if_due();
      stop = serve();
      continue;
    }
    a.averaging = true;
    a.settle_steps = engine->steps();
    a.settle_overlap = engine->largest_overlap().depth;
    if constexpr (Engine::driven) a.kicks_before = engine->forcing().kicks();
    engine->start_measurement();
    const Index window = Index(std::ceil(scene.time / engine->dt() - 1e-9));
    plan_window(a, window, scene.time, scene.sample_every);
    if constexpr (mapping) a.fields.emplace(engine->probe().bins());
  }

  double stepping = 0;
  const auto averaging_start = std::chrono::steady_clock::now();
  while (!stop && a.k < a.snapshots) {
    const Index next =
        a.base_done + (a.total - a.base_done) * (a.k + 1 - a.base_k) / (a.snapshots - a.base_k);
    const auto chunk_start = std::chrono::steady_clock::now();
    // From where the engine is: a run stopped inside an interval goes on from there.
    const bool whole = run_to(a.settle_steps + next);
    stepping += seconds_since(chunk_start);
    if (!whole) {
      stop = serve();  // the signal: a checkpoint inside the interval, whose snapshot is owed
      break;
    }
    a.done = next;
    ++a.k;
    const auto& particles = engine->particles();
    const Temperature t = granular_temperature(particles.velocities());
    const Psi8 order = psi8.measure(particles.positions());
    a.sum_th += t.horizontal;
    a.sum_tv += t.vertical;
    a.sum_psi8 += order.global;
    a.sum_psi8_local += order.mean_magnitude;
    if (a.fields) a.fields->sample(particles.positions(), particles.velocities(), psi8.per_particle());
    if (a.k == (a.snapshots + 1) / 2) {
      a.middle_positions = particles.positions();
      a.middle_time = engine->time();
    }
    ++a.samples;
    frame_if_due();
    stop = serve();
  }
  if (control.progress != nullptr) control.progress->finish();
  if (!stop && !control.checkpoint.empty()) {
    try {
      save(control.checkpoint);
      out.ending.checkpoint_written = control.checkpoint;
    } catch (const std::exception& error) {
      out.ending.checkpoint_failed = error.what();
    }
  }
  if (trajectory) trajectory->close();

  out.scene = scene;
  out.middle_positions = std::move(a.middle_positions);
  out.middle_time = a.middle_time;
  out.wall_seconds = seconds_since(averaging_start);
  out.wall_seconds_stepping = stepping;
  out.wall_seconds_total = seconds_since(clock_start);
  out.n = n;
  out.settle_steps = a.settle_steps;
  out.steps = engine->steps() - a.settle_steps;
  out.dt = engine->dt();
  out.sim_time = engine->time();
  out.threads = engine->threads();
  out.thread_spheres = engine->thread_spheres();
  out.max_overlap = std::max(a.settle_overlap, engine->largest_overlap().depth);
  out.samples = a.samples;
  if (a.samples > 0) {
    out.temperature_horizontal = a.sum_th / double(a.samples);
    out.temperature_vertical = a.sum_tv / double(a.samples);
    out.psi8 = a.sum_psi8 / double(a.samples);
    out.psi8_local = a.sum_psi8_local / double(a.samples);
  }
  const PlateWorkTotals<>& totals = totals_of(engine->probe());
  const double elapsed = totals.elapsed();
  if (elapsed > 0) {
    const auto& accounts = engine->energy_accounts();
    const double watts = setup.mass / elapsed;  // (work per unit mass) → W
    out.power_in_bottom = totals.work(0) * watts;
    out.power_in_lid = totals.work(1) * watts;
    out.power_in = out.power_in_bottom + out.power_in_lid;
    out.power_drive = accounts.drive_work * watts;
    out.power_dissipated_pairs =
        (accounts.dissipated_pair_normal + accounts.dissipated_pair_tangential) * watts;
    out.power_dissipated_plates =
        (accounts.dissipated_plate_normal + accounts.dissipated_plate_tangential) * watts;
    if constexpr (Engine::driven) out.power_kicks = accounts.injected_by_kicks * watts;
  }
  if constexpr (Engine::driven) out.kicks = engine->forcing().kicks() - a.kicks_before;
  if constexpr (mapping) {
    const XYBins<>& bins = engine->probe().bins();
    out.bins_x = bins.nx();
    out.bins_y = bins.ny();
    out.fields.reserve(std::size_t(bins.count()));
    for (Index bin = 0; bin < bins.count(); ++bin) {
      const Vec2<double> c = bins.center(bin);
      out.fields.push_back({c.x(), c.y(), a.fields->number_density(bin),
                            a.fields->temperature_horizontal(bin), a.fields->order(bin),
                            engine->probe().power_per_area(bin) * setup.mass});
    }
  }
  return out;
}

template <class BodyForce, class Plates, class Contact>
Results with_probe(const Scene& scene, const Setup& setup, programs::RunControl& control,
                   const CheckpointContents* resumed) {
  if (scene.fields) {
    return run<Layer<BodyForce, Plates, PlateWorkMap<>, Contact>>(scene, setup, control, resumed);
  }
  return run<Layer<BodyForce, Plates, PlateWorkTotals<>, Contact>>(scene, setup, control,
                                                                   resumed);
}

template <class BodyForce, class Rule, class Contact>
Results with_kicks(const Scene& scene, const Setup& setup, programs::RunControl& control,
                   const CheckpointContents* resumed) {
  if (scene.fields) {
    return run<KickedLayer<BodyForce, PlateWorkMap<>, Rule, Contact>>(scene, setup, control,
                                                                      resumed);
  }
  return run<KickedLayer<BodyForce, PlateWorkTotals<>, Rule, Contact>>(scene, setup, control,
                                                                       resumed);
}

// The plates vibrate, or stand still (amplitude 0, or a kick forcing, whose scenes are only
// instantiated with still plates).
template <class BodyForce, class Contact>
Results with_plates(const Scene& scene, const Setup& setup, programs::RunControl& control,
                    const CheckpointContents* resumed) {
  if (scene.forcing == "global-kick") {
    return with_kicks<BodyForce, GlobalKick, Contact>(scene, setup, control, resumed);
  }
  if (scene.forcing == "local-kick") {
    return with_kicks<BodyForce, LocalKick, Contact>(scene, setup, control, resumed);
  }
  if (setup.amplitude > 0) {
    return with_probe<BodyForce, VibratedPlates<>, Contact>(scene, setup, control, resumed);
  }
  return with_probe<BodyForce, StillPlates<>, Contact>(scene, setup, control, resumed);
}

template <class Contact>
Results with_gravity(const Scene& scene, const Setup& setup, programs::RunControl& control,
                     const CheckpointContents* resumed) {
  if (scene.gravity > 0) return with_plates<Gravity<>, Contact>(scene, setup, control, resumed);
  return with_plates<NoGravity, Contact>(scene, setup, control, resumed);
}

Results dispatch(const Scene& scene, const Setup& setup, programs::RunControl& control,
                 const CheckpointContents* resumed) {
  if (setup.friction) {
    return with_gravity<FrictionalSpringDashpot<>>(scene, setup, control, resumed);
  }
  return with_gravity<SpringDashpot<>>(scene, setup, control, resumed);
}

void write_fields(const std::string& path, const std::vector<FieldRow>& fields) {
  std::vector<std::vector<double>> rows;
  for (const FieldRow& f : fields) {
    rows.push_back({f.x, f.y, f.number_density, f.temperature_horizontal, f.psi8, f.power_in});
  }
  programs::write_table("fields", path, "x,y,number_density,temperature_horizontal,psi8,power_in", rows);
}

void write_positions(const std::string& path, const Results& results) {
  std::vector<std::vector<double>> rows;
  for (Index i = 0; i < results.middle_positions.cols(); ++i) {
    const auto r = results.middle_positions.col(i);
    rows.push_back({r.x(), r.y(), r.z(), results.middle_time});
  }
  programs::write_table("positions", path, "x,y,z,time", rows);
}


// `record`: the JSON fields naming the library version and the effective scene.
// The threads' band sizes, `separator` between them.
std::string joined(const std::vector<Index>& counts, const char* separator) {
  std::string text;
  for (const Index count : counts) text += (text.empty() ? "" : separator) + std::to_string(count);
  return text;
}

void print(const Results& r, const Scene& scene, const Setup& setup, bool json,
           const std::string& record) {
  const SpringDashpot<>& law = setup.contacts;
  const double e = restitution(law.sphere, ContactPartner::sphere);
  const double e_wall = restitution(law.plate, ContactPartner::plate);
  const double tc = contact_time(law.sphere, ContactPartner::sphere);
  const double tc_wall = contact_time(law.plate, ContactPartner::plate);
  const double rate =
      r.wall_seconds_stepping > 0 ? double(r.n) * double(r.steps) / r.wall_seconds_stepping : 0;
  const double density = density_of(setup.slab, r.n);
  const double omega = 2 * std::numbers::pi * scene.frequency;
  // Γ of the plates actually run; undefined without gravity.
  const std::string gamma_accel =
      scene.gravity > 0 ? detail::format_value(setup.amplitude * omega * omega / scene.gravity)
                        : std::string("null");
  // The kicks' settings and what they gave, with a kick forcing only.
  char kicks_json[256] = "";
  if (kicking(scene)) {
    std::snprintf(kicks_json, sizeof kicks_json,
                  ", \"kick\": %.10g, \"kick_rate\": %.10g, \"kicks\": %td, \"power_kicks\": %.10g",
                  setup.kicks.kick, setup.kicks.rate, r.kicks, r.power_kicks);
  }
  // The friction's coefficients and springs, with --mu only.
  char friction_json[256] = "";
  if (setup.friction) {
    const FrictionalSpringDashpot<>& f = *setup.friction;
    std::snprintf(friction_json, sizeof friction_json,
                  ", \"mu\": %.10g, \"mu_wall\": %.10g, \"tangential_stiffness\": %.10g, "
                  "\"wall_tangential_stiffness\": %.10g",
                  f.friction, f.plate_friction, f.tangential_stiffness,
                  f.plate_tangential_stiffness);
  }
  if (json) {
    programs::print_json_object(programs::formatted(
        "{\"n\": %td, \"l\": %.10g, \"gap\": %.10g, \"diameter\": %.10g, \"lx\": %.10g, "
        "\"height\": %.10g, \"density\": %.10g, \"frequency\": %.10g, \"amplitude\": %.10g, "
        "\"gamma_accel\": %s, \"gravity\": %.10g, \"forcing\": \"%s\"%s, \"young\": %.10g, "
        "\"gamma_n\": %.10g, "
        "\"gamma_s\": %.10g, \"wall_young\": %.10g, \"wall_gamma_n\": %.10g, "
        "\"wall_gamma_s\": %.10g%s, \"restitution\": %.10g, \"wall_restitution\": %.10g, "
        "\"contact_time\": %.10g, \"wall_contact_time\": %.10g, \"steps_per_contact\": %.10g, "
        "\"skin\": %.10g, \"overlap_limit\": %.10g, \"max_overlap\": %.10g, \"dt\": %.10g, "
        "\"settle\": %.10g, \"time\": %.10g, "
        "\"sample_every\": %.10g, \"samples\": %td, \"seed\": %llu, \"threads\": %d, "
        "\"thread_shares\": \"%s\", \"thread_spheres\": [%s], "
        "\"material_density\": %.10g, \"sphere_mass\": %.10g, \"settle_steps\": %td, "
        "\"steps\": %td, \"sim_time\": %.10g, \"wall_seconds\": %.6g, "
        "\"wall_seconds_stepping\": %.6g, \"wall_seconds_total\": %.6g, "
        "\"particle_steps_per_second\": %.6g, \"temperature_horizontal\": %.10g, "
        "\"temperature_vertical\": %.10g, \"power_in\": %.10g, \"power_in_per_mass\": %.10g, "
        "\"power_in_bottom\": %.10g, \"power_in_lid\": %.10g, \"power_drive\": %.10g, "
        "\"power_dissipated_pairs\": %.10g, \"power_dissipated_plates\": %.10g, "
        "\"psi8\": %.10g, \"psi8_local\": %.10g, "
        "\"fields\": %s, \"bin\": %.10g, \"bins\": [%td, %td], %s}",
        r.n, scene.l, scene.gap, scene.diameter, setup.slab.lx, setup.slab.height, density,
        scene.frequency, setup.amplitude, gamma_accel.c_str(), scene.gravity,
        scene.forcing.c_str(), kicks_json, law.sphere.young,
        law.sphere.damping, law.shear, law.plate.young, law.plate.damping, law.plate_shear,
        friction_json, e,
        e_wall, tc, tc_wall, scene.steps_per_contact, scene.skin, scene.overlap_limit,
        r.max_overlap, r.dt, scene.settle, scene.time,
        scene.sample_every, r.samples, static_cast<unsigned long long>(scene.seed), r.threads,
        scene.thread_shares.c_str(), joined(r.thread_spheres, ", ").c_str(),
        scene.material_density, setup.mass, r.settle_steps, r.steps, r.sim_time, r.wall_seconds,
        r.wall_seconds_stepping, r.wall_seconds_total, rate, r.temperature_horizontal,
        r.temperature_vertical, r.power_in, r.power_in / setup.mass, r.power_in_bottom,
        r.power_in_lid, r.power_drive, r.power_dissipated_pairs, r.power_dissipated_plates,
        r.psi8, r.psi8_local,
        scene.fields ? programs::scene_detail::quoted(*scene.fields).c_str() : "null", scene.bin, r.bins_x,
        r.bins_y, record.c_str()));
    return;
  }
  std::printf("N = %td spheres, L = %.4g sigma, H = %.4g sigma, sigma = %.6g m (rho = %.4f)\n",
              r.n, scene.l, scene.gap, scene.diameter, density);
  if (kicking(scene)) {
    std::printf("forcing: %s, kick = %.4g m/s, %.4g pair kicks/s per sphere (still plates), "
                "g = %.4g m/s^2\n",
                scene.forcing.c_str(), setup.kicks.kick, setup.kicks.rate, scene.gravity);
  } else {
    std::printf("plates: %.4g Hz, A = %.4g m (Gamma = %s), g = %.4g m/s^2\n", scene.frequency,
                setup.amplitude, gamma_accel.c_str(), scene.gravity);
  }
  std::printf("contacts: e = %.4f (wall %.4f), t_c = %.4g s (wall %.4g s); dt = %.4g s\n", e,
              e_wall, tc, tc_wall, r.dt);
  if (setup.friction) {
    std::printf("friction: mu = %.4g (wall %.4g), k_t = %.4g 1/s^2 (wall %.4g 1/s^2)\n",
                setup.friction->friction, setup.friction->plate_friction,
                setup.friction->tangential_stiffness, setup.friction->plate_tangential_stiffness);
  }
  std::printf("averaged %.4g s after %.4g s: %td steps in %.3f s (%.3f M particle-steps/s, "
              "%d thread%s), %.3f s in all\n",
              scene.time, scene.settle, r.steps, r.wall_seconds, rate / 1e6, r.threads,
              r.threads == 1 ? "" : "s", r.wall_seconds_total);
  if (r.thread_spheres.size() > 1) {
    std::printf("threads' bands at the end: %s spheres (%s)\n", joined(r.thread_spheres, "/").c_str(),
                scene.thread_shares == "by-speed" ? "shares by speed" : "equal shares");
  }
  std::printf("T horizontal = %.6g m^2/s^2, vertical = %.6g m^2/s^2 (%td snapshots)\n",
              r.temperature_horizontal, r.temperature_vertical, r.samples);
  std::printf("power in = %.6g W (%.6g W/kg; bottom %.6g, lid %.6g); dissipated in pairs "
              "%.6g W\n",
              r.power_in, r.power_in / setup.mass, r.power_in_bottom, r.power_in_lid,
              r.power_dissipated_pairs);
  std::printf("plate drive = %.6g W; dissipated at the plates %.6g W\n", r.power_drive,
              r.power_dissipated_plates);
  if (kicking(scene)) {
    std::printf("kicks: %td pair kicks put in %.6g W\n", r.kicks, r.power_kicks);
  }
  std::printf("Psi8 = %.4f, <|psi8_i|> = %.4f\n", r.psi8, r.psi8_local);
  std::printf("deepest overlap = %.4g sigma (limit %.4g sigma)\n", r.max_overlap,
              scene.overlap_limit);
  if (scene.fields) {
    std::printf("fields: %s (%td x %td bins)\n", scene.fields->c_str(), r.bins_x, r.bins_y);
  }
}

// The library names its parameters as its fields are named; the user knows the flags.
std::string flag_of(const std::string& parameter) {
  static const std::map<std::string, std::string> flags = {
      {"n", "--n"}, {"density", "--n, --l"}, {"lx", "--l"}, {"ly", "--l"}, {"height", "--gap"},
      {"diameter", "--diameter"}, {"frequency", "--frequency"}, {"amplitude", "--amplitude"},
      {"gamma_accel", "--gamma-accel"}, {"gravity", "--gravity"}, {"young", "--young"},
      {"gamma_n", "--gamma-n"}, {"gamma_s", "--gamma-s"}, {"wall_young", "--wall-young"},
      {"wall_gamma_n", "--wall-gamma-n"}, {"wall_gamma_s", "--wall-gamma-s"},
      {"restitution", "--restitution"}, {"contact_time", "--contact-time"},
      {"steps_per_contact", "--steps-per-contact"}, {"skin", "--skin"},
      {"overlap_limit", "--overlap-limit"}, {"kick", "--kick"}, {"kick_rate", "--kick-rate"},
      {"threads", "--threads"}, {"bin_size", "--bin"}, {"duration", "--time"},
      {"trajectory", "--trajectory"}, {"mu", "--mu"}, {"mu_wall", "--mu-wall"},
      {"tangential_stiffness", "--tangential-stiffness"},
      {"wall_tangential_stiffness", "--wall-tangential-stiffness"}};
  const auto found = flags.find(parameter);
  return found == flags.end() ? std::string() : found->second;
}

}  // namespace

int main(int argc, char** argv) {
  Scene scene;
  CLI::App app{"granlayer-soft: the soft-sphere vibrated layer (SI units; --l, --gap and --bin "
               "in sphere diameters)"};
  app.add_option("--n", scene.n, "number of spheres")->capture_default_str()
      ->transform(programs::whole_number<long>("[1, 1e7]", 1, 10000000));
  app.add_option("--l", scene.l, "box side L in sigma (L x L, periodic)")->capture_default_str()
      ->check(within(3, 1e4));
  app.add_option("--gap", scene.gap, "plate gap H in sigma")->capture_default_str()
      ->check(within(1, 10));
  programs::add_diameter_option(app, scene.diameter);
  programs::add_frequency_option(app, scene.frequency);
  auto* gamma_option = programs::add_gamma_accel_option(app, scene.gamma_accel);
  auto* amplitude_option =
      app.add_option("--amplitude", scene.amplitude, "plate amplitude A (m), instead of Gamma; "
                                                     "0: still plates")
          ->check(within(0, 1));
  amplitude_option->excludes(gamma_option);
  app.add_option("--gravity", scene.gravity, "g (m/s^2); 0: no gravity")->capture_default_str()
      ->check(within(0, 1e4));
  app.add_option("--forcing", scene.forcing,
                 "vibrated (the plates) or global-kick, local-kick (random pair kicks, still "
                 "plates)")
      ->capture_default_str()
      ->check(CLI::IsMember(soft_forcing_names));
  app.add_option("--kick", scene.kick,
                 "kick standard deviation per velocity component (m/s), kick forcings only; "
                 "default 0.04")
      ->check(above_zero_up_to(1e3));
  app.add_option("--kick-rate", scene.kick_rate,
                 "pair kicks per second per sphere (N times that in all), kick forcings only, at "
                 "most 1/dt; default 100")
      ->check(above_zero_up_to(1e12));
  auto* young_option = app.add_option("--young", scene.young,
                                      "sphere-sphere stiffness Y per unit mass (1/s^2); "
                                      "default 1e7")
                           ->check(above_zero_up_to(1e15));
  auto* gamma_n_option = app.add_option("--gamma-n", scene.gamma_n,
                                        "sphere-sphere normal damping (1/s); default 200")
                             ->check(within(0, 1e9));
  app.add_option("--gamma-s", scene.gamma_s, "sphere-sphere shear damping (1/s)")
      ->capture_default_str()
      ->check(within(0, 1e9));
  app.add_option("--wall-young", scene.wall_young, "sphere-plate stiffness (1/s^2); default: Y")
      ->check(above_zero_up_to(1e15));
  app.add_option("--wall-gamma-n", scene.wall_gamma_n,
                 "sphere-plate normal damping (1/s); default: gamma_n")
      ->check(within(0, 1e9));
  app.add_option("--wall-gamma-s", scene.wall_gamma_s,
                 "sphere-plate shear damping (1/s); default: gamma_s")
      ->check(within(0, 1e9));
  auto* e_option = app.add_option("--restitution", scene.restitution,
                                  "sphere-sphere restitution e, instead of Y and gamma_n "
                                  "(default with --contact-time: the paper's 0.8688)")
                       ->check(above_zero_up_to(1));
  auto* tc_option = app.add_option("--contact-time", scene.contact_time,
                                   "sphere-sphere contact time t_c (s), instead of Y and "
                                   "gamma_n (default with --restitution: the paper's)")
                        ->check(within(1e-7, 1));  // shorter: Y above the --young range
  for (auto* derived : {e_option, tc_option}) {
    derived->excludes(young_option);
    derived->excludes(gamma_n_option);
  }
  auto* mu_option = app.add_option("--mu", scene.mu,
                                   "sphere-sphere Coulomb friction coefficient: turns on friction "
                                   "with tangential springs (one thread only); default: none")
                        ->check(within(0, 1e3));
  app.add_option("--mu-wall", scene.mu_wall,
                 "sphere-plate friction coefficient, with --mu; default: mu")
      ->check(within(0, 1e3))
      ->needs(mu_option);
  app.add_option("--tangential-stiffness", scene.tangential_stiffness,
                 "sphere-sphere tangential spring k_t per unit mass (1/s^2), with --mu; "
                 "default: 2/7 Y")
      ->check(within(0, 1e15))
      ->needs(mu_option);
  app.add_option("--wall-tangential-stiffness", scene.wall_tangential_stiffness,
                 "sphere-plate tangential spring k_tw (1/s^2), with --mu; default: 2/7 of the "
                 "plate's Y")
      ->check(within(0, 1e15))
      ->needs(mu_option);
  app.add_option("--steps-per-contact", scene.steps_per_contact,
                 "time steps per (shorter) contact time")
      ->capture_default_str()
      ->check(within(2, 1e6));
  app.add_option("--skin", scene.skin, "Verlet skin in diameters")->capture_default_str()
      ->check(within(0, 2));
  app.add_option("--overlap-limit", scene.overlap_limit,
                 "deepest overlap allowed, in sigma: a deeper contact stops the run")
      ->capture_default_str()
      ->check(above_zero_up_to(1));
  app.add_option("--time", scene.time, "averaging time (s)")->capture_default_str()
      ->check(above_zero_up_to(1e6));
  app.add_option("--settle", scene.settle, "time before averaging (s)")->capture_default_str()
      ->check(within(0, 1e6));
  app.add_option("--sample-every", scene.sample_every,
                 "time between snapshots for temperature, Psi8 and the fields (s), rounded "
                 "to split --time evenly")
      ->capture_default_str()
      ->check(above_zero_up_to(1e6));
  programs::add_seed_option(app, scene.seed);
  app.add_option("--threads", scene.threads, "threads for the force loop (OpenMP builds)")
      ->capture_default_str()
      ->transform(programs::whole_number<int>("[1, 1024]"))
      ->check(within(1, 1024));
  app.add_option("--thread-shares", scene.thread_shares,
                 "how threads share the layer: equal (repeatable bit for bit) or by-speed "
                 "(bands sized by each thread's measured speed; equal to rounding only)")
      ->capture_default_str()
      ->check(CLI::IsMember({"equal", "by-speed"}));
  app.add_option("--material-density", scene.material_density,
                 "sphere material density (kg/m^3): converts powers per unit mass to W")
      ->capture_default_str()
      ->check(above_zero_up_to(1e5));
  app.add_option("--bin", scene.bin, "bin size of the --fields maps, in sigma, at most L")
      ->capture_default_str()
      ->check(above_zero_up_to(1e4));
  programs::add_fields_option(app, scene.fields);
  app.add_option("--positions", scene.positions,
                 "CSV of the sphere centres x, y, z (m) at the snapshot nearest the middle of the "
                 "averaging window, and its time (s)");
  programs::add_json_flag(app, scene.json);
  std::string scene_out;
  programs::accept_scene_file(app, scene_out, {"--json", "--fields", "--positions", "--checkpoint",
                                              "--checkpoint-every", "--resume", "--quiet", "--progress",
                                              "--trajectory", "--every"});
  programs::RunControl control;
  programs::RunControlFlags flags;
  programs::add_run_control_options(
      app, control, flags,
      {.counted = "time steps",
       .example_count = "1e5",
       .resume_length = "--time then gives the averaging time still to run",
       .frame_fields = "positions, velocities, spins, |psi8_i|; SI units; at the ends of "
                       "snapshot intervals",
       .every_default = "1 (every snapshot)"},
      {"--json", "--fields", "--positions", "--time"});
  if (const int code = programs::parse_command_line(app, argc, argv); code >= 0) return code;
  // The effective scene names what the forcing uses, defaults included: the kick and its rate
  // with kicks; the plates' motion without (with kicks it would be refused if it moved).
  if (kicking(scene)) {
    app.get_option("--kick")->default_str(programs::scene_detail::shortest(default_kick));
    app.get_option("--kick-rate")->default_str(programs::scene_detail::shortest(default_kick_rate));
    app.get_option("--gamma-accel")->default_str("");
    app.get_option("--frequency")->default_str("");
  }

  programs::InterruptCatcher interrupts;
  try {
    programs::check_output_paths(app, {{"checkpoint", control.checkpoint},
                                       {"trajectory", control.trajectory},
                                       {"fields", scene.fields.value_or("")},
                                       {"positions", scene.positions.value_or("")},
                                       {"write-scene", scene_out}});
    programs::finish_run_control(control, flags, "time steps");
    std::optional<CheckpointContents> resumed;
    if (!control.resume.empty()) {
      resumed = read_checkpoint_file(control.resume);
      if (resumed->kind.rfind(soft_checkpoint_kind, 0) != 0) {
        throw RuntimeError("checkpoint " + control.resume + " was not written by granlayer-soft");
      }
      Scene stored;
      StateReader(resumed->state)(stored);
      // Held to the checks of a scene given here before anything is sized from it; setup_of
      // below checks the combinations, the engine its own state.
      programs::check_stored_scene(app, stored_values(stored), control.resume);
      if (scene.fields.has_value() != stored.fields.has_value()) {
        throw ParameterError("fields", stored.fields ? "--fields: the stored run keeps an energy "
                                                       "map; give --fields FILE for it"
                                                     : "--fields: the stored run keeps no energy "
                                                       "map; resume it without --fields");
      }
      if (app.get_option("--time")->count() > 0) control.further_time = scene.time;
      stored.fields = scene.fields;
      stored.positions = scene.positions;
      stored.json = scene.json;
      scene = stored;
    }
    const Setup setup = setup_of(scene);
    if (!resumed) check_local_kick_start(scene, setup);
    if (scene.fields) programs::check_writable("fields", *scene.fields);
    if (scene.positions) programs::check_writable("positions", *scene.positions);
    if (!scene_out.empty()) programs::write_scene_file(app, scene_out);
    programs::ProgressMeter meter(stderr, programs::progress_mode(flags), "steps");
    control.progress = &meter;
    control.scene_record = resumed ? resumed->description : programs::effective_scene(app);
    const Results results = dispatch(scene, setup, control, resumed ? &*resumed : nullptr);
    if (results.threads < scene.threads) {
      std::fprintf(stderr, "granlayer-soft: built without OpenMP: running on %d thread(s), not "
                           "%d\n", results.threads, scene.threads);
    }
    // Below the limit the run is kept, but a contact this deep is outside the linear law's
    // comfort: say so rather than let the number pass unread in the JSON.
    if (results.max_overlap > deep_overlap_warning) {
      std::fprintf(stderr, "granlayer-soft: warning: the deepest contact reached %.3g sigma (above "
                           "%.2g): the linear spring law is stretched; raise --young or lower the "
                           "impact speeds (--gamma-accel, --amplitude)\n",
                   results.max_overlap, deep_overlap_warning);
    }
    if (scene.fields) write_fields(*scene.fields, results.fields);
    if (scene.positions) write_positions(*scene.positions, results);
    // A resumed run's scene is the checkpoint's (the scene it started with), not the command
    // line's.
    print(results, results.scene, setup, scene.json,
          resumed ? programs::scene_json_fields(resumed->description)
                  : programs::scene_json_fields(app));
    if (const int signal_number = results.ending.interrupted_by; signal_number != 0) {
      std::fprintf(stderr,
                   "granlayer-soft: stopped by %s at t = %.6g s; the state is in %s. Continue "
                   "with: granlayer-soft --resume %s\n",
                   programs::signal_name(signal_number), results.sim_time,
                   results.ending.checkpoint_written.c_str(),
                   results.ending.checkpoint_written.c_str());
      return 128 + signal_number;
    }
    if (!programs::stdout_written("granlayer-soft")) return 4;
    if (!results.ending.checkpoint_failed.empty()) {
      std::fprintf(stderr, "granlayer-soft: the final checkpoint was not written: %s\n",
                   results.ending.checkpoint_failed.c_str());
      return 4;
    }
  } catch (const ParameterError& error) {
    const std::string flag = flag_of(error.parameter());
    if (flag.empty()) {
      std::fprintf(stderr, "%s\n", error.what());
    } else {
      std::fprintf(stderr, "granlayer-soft: %s: %s\n", flag.c_str(), error.what());
    }
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  return 0;
}

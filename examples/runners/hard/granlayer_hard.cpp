// granlayer-hard: runs one event-driven hard-sphere scene and reports what it measured.
//
//   granlayer-hard --n 2048 --density 0.75 --collisions 2000000 --json
//
// Units: σ = m = 1, initial temperature kT = 1. Pressures are reported as P σ³ / (kT) with T the
// granular temperature. Driving (--forcing) and dissipation (--dissipation) are compile-time
// policies; hard_scene.hpp instantiates every combination offered and says what --kick means.
//
//   granlayer-hard --forcing vibrated --n 2000 --l 44 --e 0.869 --e-wall 0.905 --settle 0.5 --time 1
//
// runs the reference paper's vibrated layer with hard spheres: plates vibrated together under
// gravity (--frequency, --gamma-accel, --gravity), reported in granlayer-soft's SI units.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common/cli_checks.hpp"
#include "common/command_line.hpp"
#include "common/interrupts.hpp"
#include "common/json_output.hpp"
#include "common/output_paths.hpp"
#include "common/run_control.hpp"
#include "common/run_control_options.hpp"
#include "common/scene_file.hpp"
#include "common/shared_flags.hpp"
#include "common/stored_scene_checks.hpp"
#include "common/table_file.hpp"
#include "hard/hard_scene.hpp"

using namespace granlayer;
using programs::HardResults;
using programs::HardScene;
using programs::above_zero_up_to;

namespace {

// granlayer-soft's fields of a vibrated scene (SI units; see hard_scene.hpp), each followed by
// ", "; empty for other scenes.
std::string vibrated_fields(const HardResults& r, const HardScene& scene) {
  if (!scene.vibrated()) return "";
  char text[1024];
  std::snprintf(text, sizeof text,
                "\"frequency\": %.10g, \"gamma_accel\": %.10g, \"amplitude\": %.10g, "
                "\"gravity\": %.10g, \"diameter\": %.10g, \"tc\": %.10g, \"time\": %.10g, "
                "\"temperature_horizontal_si\": %.10g, \"temperature_vertical_si\": %.10g, "
                "\"power_in_per_mass\": %.10g, \"power_drive\": %.10g, "
                "\"power_dissipated\": %.10g, \"power_lifted\": %.10g, \"sphere_mass\": %.10g, "
                "\"lifted\": %lld, \"elastic_by_tc\": %lld, \"bin\": %.10g, "
                "\"bins\": [%td, %td], ",
                *scene.frequency, *scene.gamma_accel, r.amplitude, *scene.gravity,
                *scene.diameter, scene.tc, r.measured_time, r.temperature_horizontal_si,
                r.temperature_vertical_si, r.power_in_per_mass, r.power_drive_per_mass * r.sphere_mass,
                r.power_dissipated_per_mass * r.sphere_mass,
                r.power_lifted_per_mass * r.sphere_mass, r.sphere_mass,
                static_cast<long long>(r.counts.lifted),
                static_cast<long long>(r.counts.elastic_by_tc), *scene.bin, r.bins_x, r.bins_y);
  return text;
}

// A number as JSON, or null when there is none.
std::string number_or_null(const std::optional<double>& value) {
  if (!value) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", *value);
  return text;
}

// The rough spheres' parameters and spins (null for smooth scenes), each followed by ", ".
std::string rough_fields(const HardResults& r, const HardScene& scene) {
  const bool rough = scene.rough();
  const auto given = [&](const std::optional<double>& value) {
    return rough ? value : std::optional<double>();
  };
  return "\"beta\": " + number_or_null(scene.beta) + ", \"beta_wall\": " +
         number_or_null(scene.wall_tangential_restitution()) + ", \"mu\": " +
         number_or_null(given(scene.mu)) + ", \"mu_wall\": " + number_or_null(given(scene.mu_wall)) +
         ", \"inertia\": " + number_or_null(given(scene.inertia)) +
         ", \"temperature_rotational\": " + number_or_null(r.temperature_rotational) +
         ", \"energy_rotational\": " + number_or_null(r.energy_rotational) +
         (scene.vibrated() ? ", \"temperature_rotational_si\": " +
                                 number_or_null(r.temperature_rotational_si)
                           : std::string()) +
         ", ";
}

// The virial's P_zz as JSON: null under gravity, where the pressure observer takes v_z as
// constant between a sphere's events (the lateral pressure and the plates' one stay exact).
// A mixture's spheres reach the plates at their own radii, so the virial has no one width to
// divide by: null too.
std::string normal_virial(const HardResults& r, const HardScene& scene) {
  const bool defined = !scene.vibrated() && !scene.mixture.active();
  return number_or_null(defined ? std::optional(r.pressure_normal_virial) : std::nullopt);
}

// A mixture's sizes, packing fraction and species (null, and an empty list, for one size),
// followed by ", ".
std::string mixture_fields(const HardResults& r, const HardScene& scene) {
  const programs::MixtureScene& mix = scene.mixture;
  std::string text = "\"packing_fraction\": " + number_or_null(r.packing_fraction) +
                     ", \"polydispersity\": " + number_or_null(mix.polydispersity) +
                     ", \"size_distribution\": " +
                     (mix.polydispersity ? "\"" + mix.size_distribution + "\"" : "null") +
                     ", \"species\": [";
  for (std::size_t k = 0; k < r.species.size(); ++k) {
    const programs::SpeciesResult& s = r.species[k];
    text += programs::formatted(
        "%s{\"diameter\": %.10g, \"mass\": %.10g, \"count\": %td, \"temperature\": %.10g, "
        "\"temperature_horizontal\": %.10g, \"temperature_vertical\": %.10g, "
        "\"psi8_share\": %.10g}",
        k ? ", " : "", s.diameter, s.mass, s.count, s.temperature.total,
        s.temperature.horizontal, s.temperature.vertical, s.psi8_share);
  }
  return text + "], ";
}

// `record`: the JSON fields naming the library version and the effective scene.
void print(const HardResults& r, const HardScene& scene, bool json, const std::string& record) {
  const double cps = r.collisions_per_second();
  if (json) {
    programs::print_json_object(programs::formatted(
        "{\"n\": %td, \"density\": %.10g, \"geometry\": \"%s\", \"height\": %.10g, "
        "\"e\": %.10g, \"e_wall\": %.10g, \"seed\": %llu, \"neighbors\": \"%s\", \"skin\": %.6g, "
        "\"equilibration_collisions\": %lld, \"collisions_target\": %lld, \"collisions\": %lld, \"wall_collisions\": %lld, \"events\": %lld, "
        "\"sim_time\": %.10g, \"wall_seconds\": %.6g, \"collisions_per_second\": %.6g, "
        "\"wall_seconds_events\": %.6g, \"collisions_per_second_events\": %.6g, "
        "\"energy_relative_drift\": %.6g, \"max_overlap\": %.6g, "
        "\"temperature\": %.10g, \"temperature_horizontal\": %.10g, "
        "\"temperature_vertical\": %.10g, \"pressure_lateral\": %.10g, "
        "\"pressure_lateral_error\": %.6g, \"pressure_normal\": %.10g, "
        "\"pressure_normal_virial\": %s, \"psi8\": %.10g, \"psi8_error\": %.6g, "
        "\"samples\": %td, \"sample_every\": %s, "
        "\"forcing\": \"%s\", \"dissipation\": \"%s\", \"kick\": %.10g, "
        "\"kicks_per_collision\": %.10g, \"power_in\": %.10g, \"power_out\": %.10g, "
        "\"momentum\": [%.10g, %.10g, %.10g], \"velocity_kurtosis_horizontal\": %.6g, "
        "\"velocity_kurtosis_vertical\": %.6g, %s%s%s%s}",
        r.n, r.density, scene.geometry.c_str(), scene.height, scene.e,
        scene.e_wall.value_or(scene.e), static_cast<unsigned long long>(scene.seed),
        scene.neighbors.c_str(), scene.skin,
        static_cast<long long>(r.equilibration_collisions),
        static_cast<long long>(r.collisions_target),
        static_cast<long long>(r.production_collisions),
        static_cast<long long>(r.counts.wall_collisions), static_cast<long long>(r.counts.events()),
        r.sim_time, r.wall_seconds, cps, r.wall_seconds_events, r.collisions_per_second_events(),
        r.energy_drift, r.max_overlap, r.temperature.total,
        r.temperature.horizontal, r.temperature.vertical, r.pressure_lateral,
        r.pressure_lateral_error, r.pressure_normal, normal_virial(r, scene).c_str(), r.psi8,
        r.psi8_error, r.samples, number_or_null(scene.sample_every).c_str(), scene.forcing.c_str(),
        scene.dissipation.c_str(), r.kick,
        scene.kicks_per_collision, r.power_in, r.power_out, r.momentum.x(), r.momentum.y(),
        r.momentum.z(), r.kurtosis_horizontal, r.kurtosis_vertical, vibrated_fields(r, scene).c_str(),
        rough_fields(r, scene).c_str(), mixture_fields(r, scene).c_str(), record.c_str()));
    return;
  }
  std::printf("N = %td, rho = %.4f (%s), e = %.3g\n", r.n, r.density, scene.geometry.c_str(), scene.e);
  std::printf("%lld collisions in %.3f s: %.3f M collisions/s (%lld events in all)\n",
              static_cast<long long>(r.production_collisions), r.wall_seconds, cps / 1e6,
              static_cast<long long>(r.counts.events()));
  std::printf("the event loop alone: %.3f s, %.3f M collisions/s "
              "(the rest: samples, frames, checkpoints)\n",
              r.wall_seconds_events, r.collisions_per_second_events() / 1e6);
  std::printf("T = %.6g (horizontal %.6g, vertical %.6g), energy drift %.3g, max overlap %.3g\n",
              r.temperature.total, r.temperature.horizontal, r.temperature.vertical,
              r.energy_drift, r.max_overlap);
  std::printf("velocity kurtosis: horizontal %.4g, vertical %.4g (Maxwellian: 3)\n",
              r.kurtosis_horizontal, r.kurtosis_vertical);
  if (r.temperature_rotational) {
    std::printf("rough (beta %.3g, beta_wall %.3g): T_rot = %.6g, rotational energy %.6g\n",
                scene.beta, scene.wall_tangential_restitution(), *r.temperature_rotational,
                *r.energy_rotational);
  }
  std::printf("P_xy/T = %.5g +- %.2g, P_N/T = %.5g (virial %s), Psi8 = %.4f +- %.4f\n",
              r.pressure_lateral, r.pressure_lateral_error, r.pressure_normal,
              normal_virial(r, scene).c_str(), r.psi8, r.psi8_error);
  if (r.packing_fraction) {
    std::printf("mixture at packing fraction %.5g:\n", *r.packing_fraction);
    for (const programs::SpeciesResult& s : r.species) {
      std::printf("  diameter %.4g, mass %.4g: %td spheres, T = %.6g (horizontal %.6g), "
                  "share of Psi8 %.4f\n",
                  s.diameter, s.mass, s.count, s.temperature.total, s.temperature.horizontal,
                  s.psi8_share);
    }
  }
  if (scene.vibrated()) {
    std::printf("vibrated at %.4g Hz, Gamma %.3g (A = %.4g m), g = %.4g m/s^2: T_h = %.5g, "
                "T_z = %.5g m^2/s^2 over %.4g s\n",
                *scene.frequency, *scene.gamma_accel, r.amplitude, *scene.gravity,
                r.temperature_horizontal_si, r.temperature_vertical_si, r.measured_time);
    std::printf("power in %.5g W/kg (plates' work on the spheres), drive %.5g, dissipated %.5g, "
                "lifted %.3g; %lld resting-rule lifts\n",
                r.power_in_per_mass, r.power_drive_per_mass, r.power_dissipated_per_mass,
                r.power_lifted_per_mass, static_cast<long long>(r.counts.lifted));
  } else if (scene.forcing != "none") {
    std::printf("%s + %s, kick %.4g: power in %.6g, out %.6g; momentum (%.3g, %.3g, %.3g)\n",
                scene.forcing.c_str(), scene.dissipation.c_str(), r.kick, r.power_in,
                r.power_out, r.momentum.x(), r.momentum.y(), r.momentum.z());
  }
}

}  // namespace

int main(int argc, char** argv) {
  HardScene scene;
  bool json = false;
  std::string snapshot;
  std::string fields;
  CLI::App app{"granlayer-hard: one event-driven hard-sphere scene (units: sigma = m = 1, "
               "initial kT = 1)"};
  auto* n_option = app.add_option("--n", scene.n, "number of spheres")
                       ->transform(programs::whole_number<long>("[1, 1e8]", 1, 100000000));
  auto* l_option = app.add_option("--l", scene.side, "box side L (sigma); slab: L x L x H")
                       ->check(programs::positive());
  n_option->excludes(l_option);
  app.add_option("--density", scene.density, "rho = N sigma^3 / V (slab: V = L^2 H); required, "
                 "up to the close packing of the geometry")
      ->check(programs::positive());
  app.add_option("--height", scene.height, "plate gap H in sigma (slab)")->capture_default_str()
      ->check(programs::within(1.0, 10.0));
  app.add_option("--e", scene.e, "sphere-sphere restitution, (0, 1]")->capture_default_str()
      ->check(above_zero_up_to(1.0));
  app.add_option("--e-wall", scene.e_wall, "sphere-plate restitution, (0, 1]; default: e")
      ->check(above_zero_up_to(1.0));
  app.add_option("--beta", scene.beta,
                 "sphere-sphere tangential restitution, [-1, 1]: -1 smooth (no spin), 1 perfectly "
                 "rough; above -1 the spheres spin; default -1")
      ->check(programs::within(-1.0, 1.0));
  app.add_option("--beta-wall", scene.beta_wall,
                 "sphere-plate tangential restitution, [-1, 1]; default: beta")
      ->check(programs::within(-1.0, 1.0));
  app.add_option("--mu", scene.mu,
                 "sphere-sphere Coulomb friction, [0, 1e6]: given, Walton's model (sticking with "
                 "beta, sliding above mu times the normal impulse); default: none (constant beta)")
      ->check(programs::within(0.0, 1e6));
  app.add_option("--mu-wall", scene.mu_wall, "sphere-plate Coulomb friction, [0, 1e6]; default: mu")
      ->check(programs::within(0.0, 1e6));
  app.add_option("--inertia", scene.inertia,
                 "moment of inertia I = q m sigma^2 / 4 of rough spheres: q in (0, 2/3]; default "
                 "0.4 (solid sphere)")
      ->check(above_zero_up_to(2.0 / 3.0));
  // Mixtures (hard_mixture.hpp): the unit of length is the first species' diameter (or a
  // polydisperse layer's mean), the unit of mass a sphere of it.
  app.add_option("--diameters", scene.mixture.diameters,
                 "mixture: species diameters d1,d2,... in units of the first (with --fractions); "
                 "the largest below --height")
      ->delimiter(',')
      ->check(programs::positive());
  app.add_option("--fractions", scene.mixture.fractions,
                 "mixture: number fractions x1,x2,... of the --diameters, each in (0, 1], "
                 "summing to 1")
      ->delimiter(',')
      ->check(above_zero_up_to(1.0));
  app.add_option("--masses", scene.mixture.masses,
                 "mixture: species masses m1,m2,... in units of the first; default d^3 (same "
                 "material)")
      ->delimiter(',')
      ->check(programs::positive());
  app.add_option("--polydispersity", scene.mixture.polydispersity,
                 "polydisperse layer: relative standard deviation of the diameters, [0, 0.5) "
                 "uniform, [0, 0.43) normal (instead of --diameters)")
      ->check(programs::within(0.0, 0.5));
  app.add_option("--size-distribution", scene.mixture.size_distribution,
                 "shape of --polydispersity: uniform, or normal cut at +-2 standard deviations; "
                 "default uniform")
      ->check(CLI::IsMember(programs::size_distribution_names));
  app.add_option("--packing-fraction", scene.mixture.packing_fraction,
                 "mixture: packing fraction eta = sum pi d^3 / 6 / V, instead of --density "
                 "(reached by compression from random centres)")
      ->check(above_zero_up_to(0.7405));
  app.add_option("--equilibrate", scene.equilibrate,
                 "sphere-sphere collisions before measuring; default 20 N")
      ->transform(programs::whole_number<std::int64_t>("[0, 2^63)", 0));
  app.add_option("--collisions", scene.collisions,
                 "sphere-sphere collisions measured (2e6 and the like are fine); default 100 N")
      ->transform(programs::whole_number<std::int64_t>("[0, 2^63)", 0));
  programs::add_seed_option(app, scene.seed);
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
                 "TC-model duration (time units; vibrated: seconds, also the resting rule's "
                 "hop, > 0); default 0 if elastic, else 1e-5 (vibrated: 1e-6)")
      ->check(programs::non_negative());
  app.add_option("--forcing", scene.forcing,
                 "none, global-kick, local-kick, hot-wall or vibrated (plates vibrated together "
                 "under gravity; lengths in sigma, times in seconds)")
      ->capture_default_str()
      ->check(CLI::IsMember(programs::forcing_names));
  app.add_option("--dissipation", scene.dissipation,
                 "inelastic (collisions with --e, --e-wall) or global-sink (elastic collisions, "
                 "velocities rescaled after each kick to hold the kinetic energy)")
      ->capture_default_str()
      ->check(CLI::IsMember(programs::dissipation_names));
  app.add_option("--kick", scene.kick,
                 "kick standard deviation per component, > 0; default 0.1 (inelastic: in units "
                 "sigma = m = kT0 = 1; global-sink: in units of sqrt(2 T0))")
      ->check(above_zero_up_to(1e6));
  app.add_option("--kicks-per-collision", scene.kicks_per_collision,
                 "pair kicks per sphere-sphere collision, in (0, 100] (global-kick, local-kick)")
      ->capture_default_str()
      ->check(above_zero_up_to(programs::most_kicks_per_collision));
  app.add_option("--sample-every", scene.sample_every,
                 "sphere-sphere collisions per sphere (x N) between samples of Psi8 and the pressures, "
                 "in (0, 1e6]; default 4, or the whole measurement when shorter")
      ->check(above_zero_up_to(1e6));
  // The plates' flags, shared with granlayer-soft; here only with --forcing vibrated.
  const std::string vibrated_only = "vibrated: ";
  programs::add_frequency_option(app, scene.frequency, vibrated_only);
  programs::add_gamma_accel_option(app, scene.gamma_accel, vibrated_only);
  app.add_option("--gravity", scene.gravity, "vibrated: g (m/s^2), (0, 1e6]; default 9.80")
      ->check(above_zero_up_to(1e6));
  programs::add_diameter_option(app, scene.diameter, vibrated_only);
  app.add_option("--settle", scene.settle,
                 "vibrated: simulated seconds before measuring (instead of --equilibrate), "
                 "[0, 1e9]")
      ->check(programs::within(0.0, 1e9));
  app.add_option("--time", scene.time,
                 "vibrated: simulated seconds measured (instead of --collisions), (0, 1e9]")
      ->check(above_zero_up_to(1e9));
  app.add_option("--bin", scene.bin, "vibrated: bin size of the --fields maps, in sigma, (0, L]; "
                 "default 0.25")
      ->check(above_zero_up_to(1e9));
  programs::add_fields_option(app, fields, vibrated_only);
  programs::add_json_flag(app, json);
  app.add_option("--snapshot", snapshot,
                 "write the sphere centres at the end of the run to this CSV file (x, y, z in sigma)");
  std::string scene_out;
  programs::accept_scene_file(app, scene_out, {"--json", "--snapshot", "--fields", "--checkpoint",
                                              "--checkpoint-every", "--resume", "--quiet",
                                              "--progress", "--trajectory", "--every"});
  programs::RunControl control;
  programs::RunControlFlags flags;
  programs::add_run_control_options(
      app, control, flags,
      {.counted = "sphere-sphere collisions",
       .example_count = "5e6",
       .resume_length = "--collisions then counts the collisions still to measure",
       .frame_fields = "positions, velocities (rough: angular velocities), |psi8_i|",
       .every_default = "N"},
      {"--json", "--snapshot", "--fields", "--collisions"});
  if (const int code = programs::parse_command_line(app, argc, argv); code >= 0) return code;

  programs::InterruptCatcher interrupts;
  try {
    programs::check_output_paths(app, {{"checkpoint", control.checkpoint},
                                       {"trajectory", control.trajectory},
                                       {"snapshot", snapshot},
                                       {"fields", fields},
                                       {"write-scene", scene_out}});
    programs::finish_run_control(control, flags, "collisions");
    control.check_stored_scene = [&](const programs::StoredValues& values) {
      programs::check_stored_scene(app, values, control.resume);
    };
    if (!control.resume.empty() && scene.collisions >= 0) control.further = scene.collisions;
    if (!snapshot.empty()) programs::check_writable("snapshot", snapshot);
    if (!fields.empty()) {
      // A resumed run's scene is the checkpoint's: whether it is vibrated shows when it runs.
      if (control.resume.empty() && scene.forcing != "vibrated") {
        throw ParameterError("fields", "--fields: the maps come with --forcing vibrated");
      }
      programs::check_writable("fields", fields);
    }
    // Every refusal of the scene comes before anything is written.
    if (control.resume.empty()) programs::check_layered_start_of(programs::resolve(scene));
    // The scene file once the start stands: a mixture's compression may still refuse it.
    control.started = [&] {
      if (!scene_out.empty()) programs::write_scene_file(app, scene_out);
    };
    programs::ProgressMeter meter(stderr, programs::progress_mode(flags), "collisions");
    control.progress = &meter;
    const HardResults results = programs::run_scene(scene, control);
    if (!fields.empty() && results.fields.empty()) {
      throw ParameterError("fields", "--fields: the resumed run is not vibrated; it has no maps");
    }
    // The files after the results: a failed write must not cost what the run measured.
    std::string failed_write;
    try {
      if (!snapshot.empty()) programs::write_positions("snapshot", snapshot, results.final_positions);
      if (!fields.empty()) {
        std::vector<std::vector<double>> rows;
        for (const auto& f : results.fields) rows.emplace_back(f.begin(), f.end());
        programs::write_table("fields", fields,
                              "x,y,number_density,temperature_horizontal,psi8,power_in", rows);
      }
    } catch (const std::exception& error) {
      failed_write = error.what();
    }
    // A resumed run's scene is the checkpoint's, not the command line's.
    print(results, results.scene, json,
          control.resume.empty() ? programs::scene_json_fields(app)
                                 : programs::scene_json_fields(
                                       programs::scene_detail::scene_toml(results.scene)));
    if (const int signal_number = results.ending.interrupted_by; signal_number != 0) {
      std::fprintf(stderr,
                   "granlayer-hard: stopped by %s after %lld measured collisions; the state is in "
                   "%s. Continue with: granlayer-hard --resume %s\n",
                   programs::signal_name(signal_number),
                   static_cast<long long>(results.production_collisions),
                   results.ending.checkpoint_written.c_str(),
                   results.ending.checkpoint_written.c_str());
      return 128 + signal_number;
    }
    // The results are out; then what the run could not do, each with an exit code of its own.
    if (!programs::stdout_written("granlayer-hard")) return 4;
    if (!failed_write.empty()) {
      std::fprintf(stderr, "granlayer-hard: %s\n", failed_write.c_str());
      return 4;
    }
    if (!results.ending.checkpoint_failed.empty()) {
      std::fprintf(stderr, "granlayer-hard: the final checkpoint was not written: %s\n",
                   results.ending.checkpoint_failed.c_str());
      return 4;
    }
    if (!results.shortfall.empty()) {
      if (results.scene.time) {  // measured in simulated seconds
        std::fprintf(stderr, "granlayer-hard: measured %.6g of %.6g s: %s\n", results.measured_time,
                     *results.scene.time, results.shortfall.c_str());
      } else {
        std::fprintf(stderr, "granlayer-hard: measured %lld of %lld collisions: %s\n",
                     static_cast<long long>(results.production_collisions),
                     static_cast<long long>(results.collisions_target), results.shortfall.c_str());
      }
      return 3;
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "granlayer-hard: %s\n", error.what());
    return 2;
  }
  return 0;
}

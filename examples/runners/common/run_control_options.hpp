#pragma once
// The flags of RunControl, the same in both runners: --checkpoint, --checkpoint-every,
// --resume, --trajectory, --every, --quiet, --progress. What differs is the thing counted
// (collisions or time steps) and what a resumed run may still be told; RunnerWords says it.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>
#include <granlayer/io/trajectory.hpp>

#include "common/cli_checks.hpp"
#include "common/run_control.hpp"
#include "common/table_file.hpp"

namespace granlayer::programs {

struct RunnerWords {
  const char* counted;        // "sphere-sphere collisions", "time steps"
  const char* example_count;  // "5e6"
  const char* resume_length;  // what --collisions / --time means on resume
  const char* frame_fields;   // what a frame holds
  const char* every_default;  // --every's default
};

/// The flags' values before they are checked (finish_run_control).
struct RunControlFlags {
  std::string checkpoint_every;
  bool quiet = false, progress = false;
  CLI::Option* every_option = nullptr;
  CLI::Option* resume_option = nullptr;
};

/// Adds the flags to `app`. Every option already in `app` but `kept` (outputs, --help, and what
/// a resumed run may change) describes the scene: a resumed run takes it from its checkpoint, so
/// --resume excludes them.
inline void add_run_control_options(CLI::App& app, RunControl& control, RunControlFlags& flags,
                                    const RunnerWords& words, const std::vector<std::string>& kept) {
  std::vector<CLI::Option*> scene_options;
  for (CLI::Option* option : app.get_options()) {
    const std::string name = option->get_name();
    if (name != "--help" && std::find(kept.begin(), kept.end(), name) == kept.end()) {
      scene_options.push_back(option);
    }
  }
  app.add_option("--checkpoint", control.checkpoint,
                 "write the run's whole state to this file at the end (and see "
                 "--checkpoint-every); --resume continues from it");
  flags.every_option = app.add_option(
      "--checkpoint-every", flags.checkpoint_every,
      std::string("also write the checkpoint every so many ") + words.counted + " (e.g. " +
          words.example_count + ") or so much wall-clock time (90s, 10min, 2h)");
  flags.resume_option = app.add_option(
      "--resume", control.resume,
      std::string("continue the run stored in this checkpoint, with its scene; ") +
          words.resume_length + " (default: finish the stored run)");
  for (CLI::Option* option : scene_options) flags.resume_option->excludes(option);
  app.add_option("--trajectory", control.trajectory,
                 std::string("write frames (") + words.frame_fields +
                     ") to this file: .xyz/.extxyz (extended XYZ) or .dump/.lammpstrj (LAMMPS "
                     "dump), for OVITO, ASE, ParaView");
  app.add_option("--every", control.every,
                 std::string(words.counted) + " between trajectory frames; default " +
                     words.every_default)
      ->transform(whole_number<std::int64_t>("[1, 2^63)", 1));
  auto* quiet_option = app.add_flag("--quiet", flags.quiet, "no progress line");
  app.add_flag("--progress", flags.progress,
               "show the progress line on stderr even when it is not a terminal")
      ->excludes(quiet_option);
}

/// Checks the flags after parsing, before anything runs; throws ParameterError naming the flag.
inline void finish_run_control(RunControl& control, const RunControlFlags& flags,
                               const char* counted) {
  if (flags.every_option->count() > 0 && control.checkpoint.empty()) {
    throw ParameterError("checkpoint-every", "--checkpoint-every needs --checkpoint FILE");
  }
  control.schedule = CheckpointSchedule::parse(flags.checkpoint_every, counted);
  if (!control.checkpoint.empty()) check_writable("checkpoint", control.checkpoint);
  if (!control.trajectory.empty()) (void)io::format_from_path(control.trajectory);
}

/// The progress line --quiet and --progress ask for.
inline ProgressMeter::Mode progress_mode(const RunControlFlags& flags) {
  if (flags.quiet) return ProgressMeter::Mode::never;
  return flags.progress ? ProgressMeter::Mode::always : ProgressMeter::Mode::automatic;
}

}  // namespace granlayer::programs

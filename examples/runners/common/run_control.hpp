#pragma once
// What drives a runner's run besides its scene: where checkpoints go and when, the checkpoint
// it continues from, the progress line. Interrupts (SIGINT, SIGTERM) are always served: the run
// stops between pieces of its run, writes a checkpoint (to --checkpoint, or to interrupted_checkpoint in
// the working directory) and the results so far.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/checkpoint_schedule.hpp"
#include "common/interrupts.hpp"
#include "common/progress.hpp"

namespace granlayer::programs {

/// (flag without dashes, value as text) of each of a scene's values.
using StoredValues = std::vector<std::pair<std::string, std::string>>;

struct RunControl {
  std::string checkpoint;           // --checkpoint: written at the end and on schedule; "" none
  CheckpointSchedule schedule;      // --checkpoint-every
  std::string resume;               // --resume: the checkpoint to continue from; "" none
  std::int64_t further = -1;        // with --resume: collisions still to measure (granlayer-hard)
  double further_time = -1;         // with --resume: seconds still to average (granlayer-soft)
  ProgressMeter* progress = nullptr;
  std::string scene_record;         // the scene as TOML, kept in checkpoints (granlayer-soft)
  std::string trajectory;           // --trajectory: frames go to this file; "" none
  std::int64_t every = 0;           // --every: collisions (steps) between frames; 0: the default
  // With --resume: checks the stored scene's values as the command line's would be (throws);
  // empty: not checked (a program without flags).
  std::function<void(const StoredValues&)> check_stored_scene;
  // Called once the run's start is built (a mixture's compression can refuse the scene only
  // then): what a program writes about the scene before it runs waits for it. Empty: nothing.
  std::function<void()> started;
};

/// How a run ended, beyond its numbers.
struct RunEnding {
  int interrupted_by = 0;        // the signal that stopped it; 0: it ran to the end
  std::string checkpoint_written;  // the last checkpoint written, "" if none
  // Why the checkpoint at the end could not be written ("" if it was, or none was asked): the
  // results are still reported, then the failure.
  std::string checkpoint_failed;
};

/// Where an interrupted run writes its checkpoint when --checkpoint was not given.
inline std::string interrupted_checkpoint(const std::string& program) {
  return program + "-interrupted.ckpt";
}

/// Between two chunks of `program`'s run, at `count` collisions (steps): on an interrupt, the
/// checkpoint goes to --checkpoint or interrupted_checkpoint and the run must stop (true);
/// otherwise a checkpoint is written when the schedule says so. `save(path)` writes one.
template <class Save>
bool serve_checkpoints(RunControl& control, RunEnding& ending, const std::string& program,
                       std::int64_t count, Save&& save) {
  if (const int signal_number = interrupt_signal(); signal_number != 0) {
    const std::string path =
        control.checkpoint.empty() ? interrupted_checkpoint(program) : control.checkpoint;
    save(path);
    ending.checkpoint_written = path;
    ending.interrupted_by = signal_number;
    return true;
  }
  if (!control.checkpoint.empty() && control.schedule.due(count)) {
    save(control.checkpoint);
    ending.checkpoint_written = control.checkpoint;
  }
  return false;
}

}  // namespace granlayer::programs

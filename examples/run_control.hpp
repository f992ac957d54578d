#pragma once
// What drives a runner's run besides its scene: where checkpoints go and when, the checkpoint
// it continues from, the progress line. Interrupts (SIGINT, SIGTERM) are always served: the run
// stops between samples, writes a checkpoint (to --checkpoint, or to interrupted_checkpoint in
// the working directory) and the results so far.
#include <cstdint>
#include <string>

#include "checkpoint_schedule.hpp"
#include "progress.hpp"

namespace granlayer::programs {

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
};

/// How a run ended, beyond its numbers.
struct RunEnding {
  int interrupted_by = 0;        // the signal that stopped it; 0: it ran to the end
  std::string checkpoint_written;  // the last checkpoint written, "" if none
};

/// Where an interrupted run writes its checkpoint when --checkpoint was not given.
inline std::string interrupted_checkpoint(const std::string& program) {
  return program + "-interrupted.ckpt";
}

}  // namespace granlayer::programs

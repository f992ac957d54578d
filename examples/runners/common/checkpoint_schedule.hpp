#pragma once
// When a runner writes its checkpoint: every so many collisions (steps) of the run, or every so
// much wall-clock time (--checkpoint-every 1e6, 30s, 10min, 2h), always at the end and on an
// interrupt. Checkpoints are written between samples and change nothing in the run: a run that
// writes them ends as one that does not.
#include <chrono>
#include <cstdint>
#include <string>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

class CheckpointSchedule {
 public:
  CheckpointSchedule() = default;

  /// "" (only at the end), a count ("5e6") or a duration with a unit ("90s", "10min", "2h").
  /// Throws ParameterError naming --checkpoint-every otherwise.
  static CheckpointSchedule parse(const std::string& text, const char* unit) {
    CheckpointSchedule schedule;
    if (text.empty()) return schedule;
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const std::string suffix = text.substr(used);
    double scale = 0;
    if (suffix.empty()) {
      scale = 0;
    } else if (suffix == "s") {
      scale = 1;
    } else if (suffix == "min") {
      scale = 60;
    } else if (suffix == "h") {
      scale = 3600;
    } else {
      used = 0;
    }
    if (used == 0 || !(value > 0) || value > 1e15) {
      throw ParameterError("checkpoint-every",
                           "--checkpoint-every: '" + text + "' is neither a number of " + unit +
                               " in (0, 1e15] nor a duration such as 90s, 10min or 2h");
    }
    if (scale == 0) {
      schedule.count_ = std::int64_t(value);
      if (schedule.count_ < 1) schedule.count_ = 1;
    } else {
      schedule.seconds_ = value * scale;
    }
    return schedule;
  }

  /// Starts the clock and the count from `done`.
  void start(std::int64_t done) {
    last_done_ = done;
    last_time_ = std::chrono::steady_clock::now();
  }

  /// True when a checkpoint is due at `done`; the next one is then counted from here.
  bool due(std::int64_t done) {
    bool now_due = false;
    if (count_ > 0) now_due = done - last_done_ >= count_;
    if (seconds_ > 0) {
      now_due = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_time_).count() >=
                seconds_;
    }
    if (now_due) start(done);
    return now_due;
  }

 private:
  std::int64_t count_ = 0;  // 0: not by count
  double seconds_ = 0;      // 0: not by time
  std::int64_t last_done_ = 0;
  std::chrono::steady_clock::time_point last_time_{};
};

}  // namespace granlayer::programs

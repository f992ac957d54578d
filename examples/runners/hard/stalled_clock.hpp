#pragma once
// A stalled clock: events go on while simulated time stands still. Inelastic collapse without
// the TC model does this (a cluster, or a sphere pinched against a plate, collides ever faster
// until the intervals round to nothing): the run would count collisions at one instant for ever
// and measure nothing. Events at one instant are legitimate (a symmetric start), but a few per
// sphere, so a clock that stands still over far more events than that has stalled.

#include <cstdint>
#include <limits>

#include <granlayer/core/types.hpp>

namespace granlayer::programs {

class StalledClock {
 public:
  explicit StalledClock(Index spheres) : allowance_(16 * std::int64_t(spheres) + (1 << 20)) {}

  /// Looks at the clock after `events` events in all: true when it has shown `time` over more
  /// than the allowance of events.
  bool stalled(double time, std::int64_t events) {
    if (time != time_) {
      time_ = time;
      since_ = events;
      return false;
    }
    return events - since_ > allowance_;
  }

  [[nodiscard]] std::int64_t allowance() const { return allowance_; }

 private:
  std::int64_t allowance_;
  double time_ = std::numeric_limits<double>::quiet_NaN();  // never equal: the first look sets it
  std::int64_t since_ = 0;
};

}  // namespace granlayer::programs

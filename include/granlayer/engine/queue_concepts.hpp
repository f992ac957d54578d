#pragma once
/// \file
/// What the event-driven engine's event queue must provide.
///
/// The engine keeps *one* scheduled event per particle (its earliest predicted collision, wall
/// hit or cell crossing); what the event is and with whom lives in the engine. The queue only
/// orders particles by event time, so that every operation is an update of one key.
///
/// | expression         | result           | meaning                                              |
/// |--------------------|------------------|------------------------------------------------------|
/// | `Q q(n)`           | —                | particles 0 … n−1 (n ≥ 0), none scheduled (time +∞)  |
/// | `q.schedule(i, t)` | `void`           | particle i's event is now at t: insert, or move      |
/// |                    |                  | earlier or later; t = +∞ cancels; NaN or −∞ throws   |
/// |                    |                  | ParameterError naming "time"                         |
/// | `q.cancel(i)`      | `void`           | particle i has no event (time +∞); no-op if none     |
/// | `cq.next()`        | `ScheduledEvent` | the earliest event, not removed; `{no_particle, +∞}` |
/// |                    |                  | if none. Ties: the smaller particle index first      |
/// | `cq.time_of(i)`    | `double`         | particle i's event time, +∞ if not scheduled         |
/// | `cq.size()`        | `Index`          | number of particles with a finite event time         |
/// | `cq.empty()`       | `bool`           | `size() == 0`                                        |
/// | `q.clear()`        | `void`           | every particle back to +∞                            |
///
/// Semantics: times are doubles in the engine's time unit, any value but NaN and −∞. The queue
/// stores them as given, never computed, so `time_of(i)` and `next().time` return exactly the
/// double that was scheduled. `next()` is a pure function of the set of (particle, time) pairs:
/// the order of the calls that built that set does not matter, and equal times come out by
/// increasing particle index, so a run is reproducible. Particle indices must be in [0, n)
/// (checked by assertion in debug builds only: the engine makes them, not the user).

#include <concepts>
#include <cstdint>
#include <limits>
#include <string>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// The particle index `next()` reports when no event is scheduled.
inline constexpr Index no_particle = -1;

/// One particle's scheduled event as the queue sees it.
struct ScheduledEvent {
  Index particle = no_particle;                             ///< in [0, n), or no_particle
  double time = std::numeric_limits<double>::infinity();   ///< engine time unit; +∞: none

  /// Exact comparison is right here: queues copy times, they never compute them.
  friend bool operator==(const ScheduledEvent&, const ScheduledEvent&) = default;
};

template <class Q>
concept ParticleEventQueue =
    std::constructible_from<Q, Index> &&
    requires(Q q, const Q cq, Index particle, double time) {
      { q.schedule(particle, time) } -> std::same_as<void>;
      { q.cancel(particle) } -> std::same_as<void>;
      { cq.next() } -> std::same_as<ScheduledEvent>;
      { cq.time_of(particle) } -> std::same_as<double>;
      { cq.size() } -> std::convertible_to<Index>;
      { cq.empty() } -> std::convertible_to<bool>;
      { q.clear() } -> std::same_as<void>;
    };

namespace detail {

/// Out of line, so that the check at every `schedule` costs one compare and a not-taken branch.
[[noreturn, gnu::cold, gnu::noinline]] inline void throw_bad_event_time(Index particle,
                                                                       double time) {
  throw ParameterError("time", "granlayer: parameter 'time' = " + format_value(time) +
                                   " for particle " + std::to_string(particle) +
                                   " is out of range; allowed: any double except NaN and -inf "
                                   "(+inf cancels the event)");
}

/// Refuses NaN (which would break every comparison the queue relies on) and −∞ (which no
/// prediction produces, and whose differences with other times are NaN).
inline void require_event_time(Index particle, double time) {
  // One comparison catches both: NaN compares false, and −∞ is not greater than −∞.
  if (!(time > -std::numeric_limits<double>::infinity())) [[unlikely]] {
    throw_bad_event_time(particle, time);
  }
}

/// Throws ParameterError naming "n" unless 0 <= n fits the queues' 32-bit particle links.
inline void require_queue_particle_count(Index n) {
  if (n < 0 || n > Index{std::numeric_limits<std::int32_t>::max()}) {
    throw ParameterError("n", "granlayer: event queue: parameter 'n' = " + std::to_string(n) +
                                  " is out of range; allowed: [0, 2^31 - 1]");
  }
}

}  // namespace detail

}  // namespace granlayer

#pragma once
/// \file
/// What the event-driven engine keeps per sphere: its flight (position and velocity at its own
/// local time) and its one scheduled event.

#include <cstdint>

#include "granlayer/core/types.hpp"

namespace granlayer::detail {

enum class EventKind : std::uint8_t { none, collision, plate, cell_exit };

/// Everything a prediction reads of a neighbour, in one 64-byte cache line.
struct alignas(64) FlightRecord {
  Vec3<double> r = Vec3<double>::Zero();  // position at `time`
  double time = 0;                        // the sphere's local time (since the last rebase)
  Vec3<double> v = Vec3<double>::Zero();
  std::uint32_t counter = 0;              // bumped at every velocity change
  std::int32_t last_partner = -1;         // last collision partner, -1 after any other change
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(r, time, v, counter, last_partner);
  }
};
static_assert(sizeof(FlightRecord) == 64);

/// A sphere's scheduled event; its time is the queue's.
struct EventRecord {
  EventKind kind = EventKind::none;
  std::int32_t partner = -1;          // collision: the other sphere; plate: 0/1; cell: exit code
  std::uint32_t partner_counter = 0;  // collision: partner's counter when predicted
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(kind, partner, partner_counter);
  }
};

}  // namespace granlayer::detail

#pragma once
/// \file
/// What one thread of the soft-sphere engine finds in its share of a force pass
/// (engine/time_stepped.hpp): escapes, the lists' displacement triggers, the plates' work,
/// the energy lost, the deepest contacts, and the scratch of its two-pass searches; and how
/// the engine settles them after each pass, the threads' tallies combined in thread order.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/soft_lists.hpp"
#include "granlayer/engine/detail/soft_reports.hpp"
#include "granlayer/engine/time_stepped_setup.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// A plate's work on one sphere, kept for the probe when it cannot take a thread's calls.
template <class S>
struct PlateRecord {
  Vec3<S> position;
  int plate;
  S work;
};

template <class S>
struct SphereTally {
  bool escaped = false;
  bool moved_beyond_skin = false;
  bool moved_beyond_margin = false;
  S work[2] = {0, 0};
  S drive = 0;
  S lost_normal = 0;
  S lost_tangential = 0;
  S pair_lost_normal = 0;
  S pair_lost_tangential = 0;
  std::size_t touching_pairs = 0;      // listed pairs in contact found by this thread
  // The deepest contacts of this thread's share: the smallest |r_ij|² and its listed pair,
  // the largest plate overlap (length) and its sphere; -1: none.
  S pair_r2 = std::numeric_limits<S>::infinity();
  std::int32_t pair = -1;
  S plate_overlap = 0;
  std::int32_t plate_sphere = -1;
  int plate = -1;
  std::vector<PlateRecord<S>> records;  // plate work for the probe, in sphere order
  std::vector<std::int32_t> touching;   // scratch: spheres touching a plate
  std::vector<std::uint8_t> flags;      // scratch: the same, one flag per sphere
  std::vector<std::int32_t> pairs;      // scratch: this step's listed pairs in contact

  /// Forgets the pair findings of the last pass, before the pair kernel adds this one's.
  void clear_pair_findings() {
    pair_lost_normal = 0;
    pair_lost_tangential = 0;
    pair_r2 = std::numeric_limits<S>::infinity();
    pair = -1;
  }
};

/// Functions on an `Engine`, a TimeSteppedEngine, whose friend this is.
template <class Engine>
struct SoftTallies {
  using S = typename Engine::scalar_type;

  // The displacement flags of the threads' last drift, combined (on several threads by thread
  // 0, between barriers).
  static void combine_moved(Engine& e) {
    e.moved_beyond_skin_ = false;
    e.moved_beyond_margin_ = false;
    for (const SphereTally<S>& tally : e.tallies_) {
      e.moved_beyond_skin_ = e.moved_beyond_skin_ || tally.moved_beyond_skin;
      e.moved_beyond_margin_ = e.moved_beyond_margin_ || tally.moved_beyond_margin;
    }
  }

  // After a force pass: a sphere beyond a plate, or a contact beyond the overlap limit, stops
  // the run (`starting`: the state given to the constructor, refused as a parameter); the
  // threads' findings are combined in thread order (the probe hears the spheres in index
  // order, as with one thread).
  template <bool Record>
  static void settle(Engine& e, bool moved, bool starting = false) {
    for (const SphereTally<S>& tally : e.tallies_) {
      if (tally.escaped) {
        throw_escaped(e.particles_.positions(), e.plates_.offset(e.time_), e.slab_.height,
                      e.time_, [&](Index i) { return e.user_index(i); });
      }
    }
    note_deepest(e, starting);
    if (moved) combine_moved(e);
    if constexpr (Record) {
      for (SphereTally<S>& tally : e.tallies_) {
        for (const PlateRecord<S>& record : tally.records) {
          e.probe_.add_plate_work(record.position, record.plate, record.work);
        }
        tally.records.clear();
        e.accounts_.plate_work[0] += tally.work[0];
        e.accounts_.plate_work[1] += tally.work[1];
        e.accounts_.drive_work += tally.drive;
        e.accounts_.dissipated_plate_normal += tally.lost_normal;
        e.accounts_.dissipated_plate_tangential += tally.lost_tangential;
        e.accounts_.dissipated_pair_normal += tally.pair_lost_normal * e.dt_;
        e.accounts_.dissipated_pair_tangential += tally.pair_lost_tangential * e.dt_;
      }
      e.probe_.end_step(e.dt_);
      e.accounts_.elapsed += e.dt_;
    }
  }

  // The deepest contact of the force pass just done, from the threads' findings in thread
  // order (strict comparisons: the first of equals, as one thread finds it): kept if the
  // deepest so far, refused if deeper than the limit.
  static void note_deepest(Engine& e, bool starting) {
    S pair_r2 = std::numeric_limits<S>::infinity();
    std::int32_t pair = -1;
    int pair_owner = 0;
    S plate_overlap = 0;
    const SphereTally<S>* plate_owner = nullptr;
    for (const SphereTally<S>& tally : e.tallies_) {
      if (tally.pair_r2 < pair_r2) {
        pair_r2 = tally.pair_r2;
        pair = tally.pair;
        pair_owner = int(&tally - e.tallies_.data());
      }
      if (tally.plate_overlap > plate_overlap) {
        plate_overlap = tally.plate_overlap;
        plate_owner = &tally;
      }
    }
    const S sigma = e.slab_.diameter;
    const S pair_depth = pair >= 0 ? (sigma - std::sqrt(pair_r2)) / sigma : S(0);
    const S plate_depth = plate_overlap / sigma;
    const S depth = std::max(pair_depth, plate_depth);
    const S limit = e.options_.overlap_limit;
    if (!(depth > e.deepest_.depth) && !(depth > limit)) return;
    OverlapRecord<S> found{.depth = depth, .time = e.time_};
    if (pair_depth >= plate_depth) {
      // The list's pair indices are valid until the next refresh of the lists.
      const VerletList<S>& list = SoftLists<Engine>::candidates(e, pair_owner);
      const Index i = e.user_index(list.firsts()[std::size_t(pair)]);
      const Index j = e.user_index(list.seconds()[std::size_t(pair)]);
      found.sphere = std::min(i, j);
      found.other = std::max(i, j);
    } else {
      found.sphere = e.user_index(plate_owner->plate_sphere);
      found.plate = plate_owner->plate;
    }
    if (depth > e.deepest_.depth) e.deepest_ = found;
    if (depth > limit) throw_too_deep(found, starting, limit);
  }
};

}  // namespace granlayer::detail

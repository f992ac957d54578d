#pragma once
/// \file
/// IndexedHeap: an indexed d-ary min-heap of particle event times, a ParticleEventQueue.
///
/// Only particles with a finite time are in the heap; a position array maps each particle to
/// its slot, so that moving or cancelling one event is a sift from where it is (O(log_d N))
/// instead of the textbook lazy deletion, whose stale entries make the heap grow.

#include <cassert>
#include <cstdint>
#include <limits>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/engine/queue_concepts.hpp"

namespace granlayer {

/// Indexed `Arity`-ary min-heap over particles 0 … n−1, ordered by (time, particle index).
///
/// `next()` is O(1); `schedule` and `cancel` are O(log_Arity N) with N = `size()`; `clear()` is
/// O(N). Memory: 16 bytes per scheduled event plus 4 per particle.
///
/// Why 4 is the default: a 4-ary heap is half as deep as a binary one, and a node's four
/// children (16 bytes each) span one or two cache lines, so once the heap outgrows the cache
/// a level costs one or two misses for four comparisons. In the hold benchmark
/// (`benchmarks/event_queue_benchmark.cpp`, N = 512 … 1M) d = 4 was never clearly slower than
/// d = 2 and up to ~12 % faster, d = 8 was slower at every size. Aligning each group of four
/// children to a cache line made no measurable difference, so the heap uses a plain vector.
template <int Arity = 4>
class IndexedHeap {
  static_assert(Arity >= 2, "IndexedHeap: Arity must be at least 2");

 public:
  /// Number of children per node.
  static constexpr int arity = Arity;

  /// Queue for particles 0 … `particle_count`−1, none scheduled. Throws ParameterError naming
  /// "n" unless 0 <= particle_count <= 2^31 − 1.
  explicit IndexedHeap(Index particle_count) {
    detail::require_queue_particle_count(particle_count);
    slot_of_.assign(static_cast<std::size_t>(particle_count), not_in_heap);
  }

  /// Sets particle `particle`'s event to `time` (insert, or move earlier or later); +∞ cancels.
  /// Throws ParameterError naming "time" for NaN or −∞.
  void schedule(Index particle, double time) {
    detail::require_event_time(particle, time);
    assert(particle >= 0 && particle < particle_count());
    if (time == infinity) {
      cancel(particle);
      return;
    }
    const auto id = static_cast<std::int32_t>(particle);
    const std::int32_t slot = slot_of_[static_cast<std::size_t>(id)];
    if (slot == not_in_heap) {
      heap_.push_back(Entry{time, id});
      sift_up(static_cast<std::int32_t>(heap_.size() - 1), Entry{time, id});
      return;
    }
    // The particle index is the same, so its time alone decides which way the entry moves.
    const double old_time = entry_at(slot).time;
    if (time < old_time) {
      sift_up(slot, Entry{time, id});
    } else if (time > old_time) {
      sift_down(slot, Entry{time, id});
    }
  }

  /// Removes particle `particle`'s event (its time becomes +∞); no-op if it had none.
  void cancel(Index particle) {
    assert(particle >= 0 && particle < particle_count());
    const std::int32_t slot = slot_of_[static_cast<std::size_t>(particle)];
    if (slot != not_in_heap) erase(slot);
  }

  /// The earliest event, not removed; ties by smaller particle index. `{no_particle, +∞}` when
  /// empty.
  [[nodiscard]] ScheduledEvent next() const noexcept {
    if (heap_.empty()) return ScheduledEvent{};
    return ScheduledEvent{heap_.front().particle, heap_.front().time};
  }

  /// The particle of the second-earliest event (no_particle if fewer than two): a hint of what
  /// comes after next(), for prefetching, O(Arity).
  [[nodiscard]] Index likely_following() const noexcept {
    const auto count = static_cast<std::int32_t>(heap_.size());
    if (count < 2) return no_particle;
    const std::int32_t end = 1 + Arity < count ? 1 + Arity : count;
    std::int32_t best = 1;
    for (std::int32_t child = 2; child < end; ++child) {
      if (earlier(entry_at(child), entry_at(best))) best = child;
    }
    return entry_at(best).particle;
  }

  /// Particle `particle`'s event time, +∞ if none.
  [[nodiscard]] double time_of(Index particle) const noexcept {
    assert(particle >= 0 && particle < particle_count());
    const std::int32_t slot = slot_of_[static_cast<std::size_t>(particle)];
    return slot == not_in_heap ? infinity : entry_at(slot).time;
  }

  /// Number of particles with a finite event time.
  [[nodiscard]] Index size() const noexcept { return static_cast<Index>(heap_.size()); }

  /// True when no particle has a finite event time.
  [[nodiscard]] bool empty() const noexcept { return heap_.empty(); }

  /// The n the queue was built for.
  [[nodiscard]] Index particle_count() const noexcept {
    return static_cast<Index>(slot_of_.size());
  }

  /// Calls `visit(particle, time)` for every scheduled event, in no particular order.
  template <class Visit>
  void for_each_event(Visit&& visit) const {
    for (const Entry& entry : heap_) visit(static_cast<Index>(entry.particle), entry.time);
  }

  /// Every particle back to +∞, in O(size()).
  void clear() noexcept {
    for (const Entry& entry : heap_) {
      slot_of_[static_cast<std::size_t>(entry.particle)] = not_in_heap;
    }
    heap_.clear();
  }

 private:
  static constexpr double infinity = std::numeric_limits<double>::infinity();
  static constexpr std::int32_t not_in_heap = -1;

  // Time next to the particle id: a comparison reads one 16-byte entry, not two arrays.
  struct Entry {
    double time;
    std::int32_t particle;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(time, particle);
    }
  };

  static bool earlier(const Entry& a, const Entry& b) noexcept {
    return a.time < b.time || (a.time == b.time && a.particle < b.particle);
  }

  [[nodiscard]] const Entry& entry_at(std::int32_t slot) const noexcept {
    return heap_[static_cast<std::size_t>(slot)];
  }

  void place(std::int32_t slot, const Entry& entry) noexcept {
    heap_[static_cast<std::size_t>(slot)] = entry;
    slot_of_[static_cast<std::size_t>(entry.particle)] = slot;
  }

  // Both sifts move a hole rather than swapping: one write per level instead of three.
  void sift_up(std::int32_t slot, const Entry& moving) noexcept {
    while (slot > 0) {
      const std::int32_t parent = (slot - 1) / Arity;
      const Entry& above = entry_at(parent);
      if (!earlier(moving, above)) break;
      place(slot, above);
      slot = parent;
    }
    place(slot, moving);
  }

  void sift_down(std::int32_t slot, const Entry& moving) noexcept {
    const auto count = static_cast<std::int32_t>(heap_.size());
    for (;;) {
      const std::int32_t first = slot * Arity + 1;
      if (first >= count) break;
      const std::int32_t end = first + Arity < count ? first + Arity : count;
      std::int32_t best = first;
      for (std::int32_t child = first + 1; child < end; ++child) {
        if (earlier(entry_at(child), entry_at(best))) best = child;
      }
      const Entry& smallest = entry_at(best);
      if (!earlier(smallest, moving)) break;
      place(slot, smallest);
      slot = best;
    }
    place(slot, moving);
  }

  void erase(std::int32_t slot) noexcept {
    const Entry removed = entry_at(slot);
    const Entry last = heap_.back();
    heap_.pop_back();
    slot_of_[static_cast<std::size_t>(removed.particle)] = not_in_heap;
    if (slot == static_cast<std::int32_t>(heap_.size())) return;  // it was the last entry
    // The last entry fills the hole; it may belong above or below it.
    if (earlier(last, removed)) {
      sift_up(slot, last);
    } else {
      sift_down(slot, last);
    }
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(heap_, slot_of_);
  }

 private:
  std::vector<Entry> heap_;             // heap_[0] is the earliest event
  std::vector<std::int32_t> slot_of_;   // particle → slot in heap_, or not_in_heap
};

}  // namespace granlayer

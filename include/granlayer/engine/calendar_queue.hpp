#pragma once
/// \file
/// CalendarQueue: Paul's O(1) bounded priority queue for event-driven simulation, a
/// ParticleEventQueue.
///
/// After G. Paul, "A complexity O(1) priority queue for event driven molecular dynamics
/// simulations", J. Comput. Phys. 221 (2007) 615. Event times are split three ways:
///
///  - the *current* set: events in the current bucket or earlier, in a small IndexedHeap, so
///    the earliest is always at hand, and an event scheduled at the present time or even in
///    the past simply goes in there and comes out next;
///  - *buckets*: the window [base, window_end) cut into buckets of equal width, each an
///    unsorted doubly-linked list threaded through the particles, so that moving an event in,
///    out or between buckets is O(1);
///  - the *overflow*: an unsorted array of the events at or after window_end.
///
/// When the current set runs dry, the next non-empty bucket becomes current (its events go into
/// the heap); when the buckets run out, the window is rebuilt from the overflow. A window can
/// also go stale: when the engine shifts every time back to a new origin, all events fall
/// before the window and would pile up in the heap for good. So an oversized heap sends every
/// event back to the overflow for a rebuild (once enough operations have paid for it).
///
/// **Bucket width rule.** At a rebuild all m events are in the overflow. Let t_min be the
/// earliest, t_half the median (the ceil(m/2)-th) and t_far the 97th percentile. The bucket
/// width is the median spacing, w = (t_half − t_min) / ceil(m/2): about one event per bucket
/// over the earlier half. Buckets of that width then reach past t_far, but there are at most
/// 8 ceil(m/2) of them. Why these choices:
///
///  - The median, not the mean spacing (t_max − t_min)/m, so that outliers cannot spoil the
///    width: a few events at 1e300, or any minority of them, leave it right for the bulk.
///  - The far percentile sets how long the window lasts, hence how often the O(m) rebuild comes
///    round. In the engine's hold pattern (each event re-predicts two particles at now +
///    Exp(τ)) rebuilds then handle about 0.3 overflow entries per event, against 1.5 for a
///    window ending at the median (counted in the benchmark's set-up; 0.99 gains little more).
///    Outliers at the far percentile only stretch the window to the cap.
///  - The bucket count is tied to m, not n: a rebuild costs O(m) and scanning the window's
///    buckets O(8 ceil(m/2)), and before the window can run out again the ceil(m/2) events
///    inside it must each be moved or cancelled by an operation. So rebuilds cost O(1)
///    amortised per operation whatever the times, not only for well-behaved ones.
///  - If t_half = t_min (more than half the events tie at the earliest time), or the spread
///    is beyond what a double can divide (times near ±1.8e308, or a width that underflows),
///    the window is a single bucket up to t_half: the heap orders that half by itself.
///
/// Operations are O(1) expected when times are spread like the event-driven case (now + a
/// positive delay). Heavy clustering inside one bucket degrades to the heap's O(log k) for the
/// k events in it; never worse than O(log N) per operation, amortised, since every window,
/// the fallback included, holds at least half of the events of its rebuild, and a restart
/// waits until the operations since the last rebuild have paid for it.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "granlayer/core/config.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/indexed_heap.hpp"
#include "granlayer/engine/queue_concepts.hpp"

namespace granlayer {

/// Paul's bucketed event queue over particles 0 … n−1, ordered by (time, particle index).
///
/// `next()` is O(1); `schedule` and `cancel` are O(1) amortised and expected (see the file
/// comment for the bucket width rule and its guarantees); `clear()` is O(n). Memory per
/// particle: 24 bytes for its time and list links, 4 for the current heap's position array,
/// 16 while it is in the overflow, and 4 per bucket (about 2.6 buckets per particle in the
/// hold pattern, at most 4n + 9 buckets).
class CalendarQueue {
 public:
  /// Queue for particles 0 … `particle_count`−1, none scheduled. Throws ParameterError naming
  /// "n" unless 0 <= particle_count <= 2^31 − 1.
  explicit CalendarQueue(Index particle_count) : current_(particle_count) {
    nodes_.assign(static_cast<std::size_t>(particle_count), Node{});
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
    ++operations_since_rebuild_;
    const auto id = static_cast<std::int32_t>(particle);
    Node& n = node(id);
    const std::int32_t destination = locate(time);
    if (n.where == destination) {
      // Same place: a heap key update, or nothing to move in an unsorted bucket.
      n.time = time;
      if (destination == in_current) {
        current_.schedule(id, time);
      } else if (destination == in_overflow) {
        overflow_[static_cast<std::size_t>(n.next)].time = time;
      }
      return;
    }
    if (n.where == unscheduled) {
      ++size_;
    } else {
      take_out(id);
    }
    n.time = time;
    put_in(id, destination);
    if (current_.empty()) {
      refill();
    } else if (destination == in_current && current_is_oversized()) {
      restart_window();
    }
  }

  /// Removes particle `particle`'s event (its time becomes +∞); no-op if it had none.
  void cancel(Index particle) {
    assert(particle >= 0 && particle < particle_count());
    ++operations_since_rebuild_;
    const auto id = static_cast<std::int32_t>(particle);
    Node& n = node(id);
    if (n.where == unscheduled) return;
    take_out(id);
    n.where = unscheduled;
    n.time = infinity;
    --size_;
    if (current_.empty() && size_ > 0) refill();
  }

  /// The earliest event, not removed; ties by smaller particle index. `{no_particle, +∞}` when
  /// empty. The current heap is never empty while events remain (every operation that empties
  /// it refills it), so this is a read of its top.
  [[nodiscard]] ScheduledEvent next() const noexcept { return current_.next(); }

  /// The particle of an event soon after next() (no_particle if none is at hand): the second
  /// of the current set, or the first of the next bucket. A hint for prefetching, O(1).
  [[nodiscard]] Index likely_following() const noexcept {
    const Index second = current_.likely_following();
    if (second != no_particle) return second;
    const std::int32_t bucket = current_bucket_ + 1;
    if (bucket >= bucket_count_) return no_particle;
    const std::int32_t head = bucket_head_[static_cast<std::size_t>(bucket)];
    return head == end_of_list ? no_particle : Index{head};
  }

  /// Particle `particle`'s event time, +∞ if none.
  [[nodiscard]] double time_of(Index particle) const noexcept {
    assert(particle >= 0 && particle < particle_count());
    return nodes_[static_cast<std::size_t>(particle)].time;
  }

  /// Number of particles with a finite event time.
  [[nodiscard]] Index size() const noexcept { return size_; }

  /// True when no particle has a finite event time.
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }

  /// The n the queue was built for.
  [[nodiscard]] Index particle_count() const noexcept { return static_cast<Index>(nodes_.size()); }

  /// Number of buckets in the current window (0 before the first event): for tests and tuning.
  [[nodiscard]] Index bucket_count() const noexcept { return bucket_count_; }

  /// Number of events in the current set, the heap part: for tests and tuning. A handful in
  /// steady state; it grows only under exact ties or while a stale window is being replaced.
  [[nodiscard]] Index current_count() const noexcept { return current_.size(); }

  /// Every particle back to +∞, in O(n).
  void clear() noexcept {
    std::fill(nodes_.begin(), nodes_.end(), Node{});
    std::fill(bucket_head_.begin(), bucket_head_.end(), end_of_list);
    current_.clear();
    overflow_.clear();
    size_ = 0;
    operations_since_rebuild_ = 0;
    start_empty_window();
  }

 private:
  static constexpr double infinity = std::numeric_limits<double>::infinity();
  // Node::where: a bucket index (>= 0) or one of these.
  static constexpr std::int32_t unscheduled = -1;
  static constexpr std::int32_t in_current = -2;
  static constexpr std::int32_t in_overflow = -3;
  static constexpr std::int32_t end_of_list = -1;

  // Tuning of the width rule (file comment), chosen by benchmarks/event_queue_benchmark.cpp.
  static constexpr double buckets_per_event = 1.0;   // over the earlier half of the events
  static constexpr double far_quantile = 0.97;       // the window reaches this quantile ...
  static constexpr double max_window_stretch = 8.0;  // ... or this many times the median span
  static constexpr double max_bucket_count = double{std::numeric_limits<std::int32_t>::max() / 2};
  // A current heap larger than this plus size/16 may mean a stale window (current_is_oversized).
  static constexpr Index oversized_current_base = 64;

  // Everything the queue keeps per particle, together: moving an event touches one node.
  struct Node {
    double time = infinity;
    std::int32_t next = end_of_list;      // in a bucket: the next particle; in the overflow: slot
    std::int32_t previous = end_of_list;  // in a bucket: the previous particle
    std::int32_t where = unscheduled;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(time, next, previous, where);
    }
  };

  // The overflow is an array, not a list: a rebuild then reads it front to back, and the
  // processor can fetch many of the particles it moves at once instead of chasing links.
  struct OverflowEntry {
    double time;
    std::int32_t particle;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(time, particle);
    }
  };

  Node& node(std::int32_t id) noexcept { return nodes_[static_cast<std::size_t>(id)]; }

  // Where an event at `time` belongs in the current window. Only monotonicity matters for
  // correctness (a later time never lands in an earlier place), and (time - base) * 1/width
  // is monotone in time even when rounded.
  [[nodiscard]] std::int32_t locate(double time) const noexcept {
    if (time >= window_end_) return in_overflow;
    const double offset = (time - base_) * inverse_width_;
    // Negated so that a NaN offset, 0 × ±inf in the one-bucket fallback window of a spread
    // beyond the double range, lands in the current set, where every time in that window goes.
    if (!(offset >= static_cast<double>(current_bucket_ + 1))) return in_current;
    // Rounding can put a time just below window_end at offset == bucket_count_.
    const std::int32_t bucket =
        offset < static_cast<double>(bucket_count_) ? static_cast<std::int32_t>(offset)
                                                   : bucket_count_ - 1;
    return bucket > current_bucket_ ? bucket : in_current;
  }

  // Removes `id` from wherever it is (not from the count: callers decide).
  void take_out(std::int32_t id) noexcept {
    Node& n = node(id);
    if (n.where == in_current) {
      current_.cancel(id);
    } else if (n.where == in_overflow) {
      // Swap-remove: the last entry fills the slot.
      const OverflowEntry last = overflow_.back();
      overflow_[static_cast<std::size_t>(n.next)] = last;
      node(last.particle).next = n.next;
      overflow_.pop_back();
    } else {
      std::int32_t& head = bucket_head_[static_cast<std::size_t>(n.where)];
      if (n.previous == end_of_list) {
        head = n.next;
      } else {
        node(n.previous).next = n.next;
      }
      if (n.next != end_of_list) node(n.next).previous = n.previous;
    }
  }

  // Puts `id`, whose time is set, into `where`.
  void put_in(std::int32_t id, std::int32_t where) {
    Node& n = node(id);
    n.where = where;
    if (where == in_current) {
      current_.schedule(id, n.time);
    } else if (where == in_overflow) {
      n.next = static_cast<std::int32_t>(overflow_.size());
      overflow_.push_back(OverflowEntry{n.time, id});
    } else {
      std::int32_t& head = bucket_head_[static_cast<std::size_t>(where)];
      n.previous = end_of_list;
      n.next = head;
      if (head != end_of_list) node(head).previous = id;
      head = id;
    }
  }

  // Called when the current heap has just become empty while events remain: the next
  // non-empty bucket becomes current, or, when there is none, the window is rebuilt.
  void refill() {
    if (size_ == 0) return;
    for (std::int32_t bucket = current_bucket_ + 1; bucket < bucket_count_; ++bucket) {
      std::int32_t id = bucket_head_[static_cast<std::size_t>(bucket)];
      if (id == end_of_list) continue;
      current_bucket_ = bucket;
      bucket_head_[static_cast<std::size_t>(bucket)] = end_of_list;
      while (id != end_of_list) {
        Node& n = node(id);
        const std::int32_t following = n.next;
        n.where = in_current;
        current_.schedule(id, n.time);
        id = following;
      }
      // The next refill walks the next buckets' lists, one dependent load per event: in a
      // large queue each is a cache miss, so ask for their first nodes now.
      for (std::int32_t ahead = bucket + 1; ahead < bucket_count_ && ahead <= bucket + 2; ++ahead) {
        const std::int32_t first = bucket_head_[static_cast<std::size_t>(ahead)];
        if (first != end_of_list) detail::prefetch(&node(first));
      }
      return;
    }
    rebuild_window();
  }

  // A window can go stale: if every time is shifted back (the engine moving its time origin
  // to the present), all events land before the window and pile up in the heap, which then
  // never drains. An oversized heap is the sign; the operations since the last rebuild must
  // also cover the cost of a new one, so that a heap that is large for good reason (mass ties)
  // costs O(1) amortised per operation, not a rebuild each time.
  [[nodiscard]] bool current_is_oversized() const noexcept {
    return current_.size() > oversized_current_base + size_ / 16 &&
           operations_since_rebuild_ >= size_ + bucket_count_ / 8;
  }

  // Every event back to the overflow, then a rebuild as if the window had run out.
  void restart_window() {
    for (std::int32_t bucket = current_bucket_ + 1; bucket < bucket_count_; ++bucket) {
      std::int32_t& head = bucket_head_[static_cast<std::size_t>(bucket)];
      for (std::int32_t id = head; id != end_of_list;) {
        const std::int32_t following = node(id).next;
        put_in(id, in_overflow);
        id = following;
      }
      head = end_of_list;
    }
    current_.for_each_event([&](Index particle, double time) {
      const auto id = static_cast<std::int32_t>(particle);
      node(id).where = in_overflow;
      node(id).next = static_cast<std::int32_t>(overflow_.size());
      overflow_.push_back(OverflowEntry{time, id});
    });
    current_.clear();
    rebuild_window();
  }

  // All events are in the overflow: choose a new window by the width rule (file comment) and
  // move the events inside it to the buckets and the current heap.
  void rebuild_window() {
    operations_since_rebuild_ = 0;
    const std::size_t count = overflow_.size();
    scratch_.resize(count);
    double earliest = infinity;
    for (std::size_t k = 0; k < count; ++k) {
      scratch_[k] = overflow_[k].time;
      earliest = std::min(earliest, scratch_[k]);
    }
    const Window window = choose_window(scratch_, earliest);
    set_window(window);

    // Compact the overflow in place: the events that stay slide down, the others move out.
    std::size_t kept = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const OverflowEntry entry = overflow_[k];
      const std::int32_t destination = locate(entry.time);
      if (destination == in_overflow) {
        overflow_[kept] = entry;
        node(entry.particle).next = static_cast<std::int32_t>(kept);
        ++kept;
      } else {
        put_in(entry.particle, destination);
      }
    }
    overflow_.resize(kept);
  }

  struct Window {
    double base;
    double inverse_width;
    double end;
    std::int32_t buckets;
  };

  // The bucket width rule of the file comment. `times` (reordered here) are the m >= 1 event
  // times, `earliest` their minimum.
  static Window choose_window(std::vector<double>& times, double earliest) {
    const std::size_t count = times.size();
    const auto quantile = [&](std::size_t rank, std::size_t from) {  // rank-th smallest, 1-based
      const auto nth = times.begin() + static_cast<std::ptrdiff_t>(rank - 1);
      std::nth_element(times.begin() + static_cast<std::ptrdiff_t>(from), nth, times.end());
      return *nth;
    };
    const std::size_t half = (count + 1) / 2;
    const double median = quantile(half, 0);
    // nth_element left the larger half after the median: the far quantile is found there.
    const auto far_rank = static_cast<std::size_t>(
        std::ceil(far_quantile * static_cast<double>(count)));
    const double far = far_rank > half ? quantile(far_rank, half) : median;

    // Fallback, for no spread at all or one a double cannot divide into buckets: a single
    // bucket up to the median, i.e. the earlier half of the events go to the heap.
    const Window up_to_median{earliest, 0.0, std::nextafter(median, infinity), 1};
    if (!(median > earliest)) return up_to_median;

    const double buckets_to_median = std::ceil(buckets_per_event * static_cast<double>(half));
    const double width = (median - earliest) / buckets_to_median;
    const double inverse_width = 1.0 / width;
    // The spread may overflow to +inf, or the width underflow so that its inverse does.
    if (!(width < infinity && inverse_width < infinity)) return up_to_median;
    // Enough buckets to pass the far quantile (and the median, whatever the rounding), within
    // the cap.
    const double buckets = std::clamp(std::floor((far - earliest) * inverse_width) + 1.0,
                                      buckets_to_median + 1.0,
                                      max_window_stretch * buckets_to_median + 1.0);
    const double end = earliest + buckets * width;
    if (!(end > median && end < infinity && buckets <= max_bucket_count)) return up_to_median;
    return {earliest, inverse_width, end, static_cast<std::int32_t>(buckets)};
  }

  void set_window(const Window& window) {
    base_ = window.base;
    inverse_width_ = window.inverse_width;
    window_end_ = window.end;
    bucket_count_ = window.buckets;
    current_bucket_ = 0;
    // Buckets past the old count were never used; those before it are empty already.
    if (bucket_head_.size() < static_cast<std::size_t>(window.buckets)) {
      bucket_head_.resize(static_cast<std::size_t>(window.buckets), end_of_list);
    }
  }

  // No window yet: every event goes to the overflow, and the first refill builds a window.
  void start_empty_window() noexcept {
    base_ = 0.0;
    inverse_width_ = 1.0;
    window_end_ = -infinity;
    bucket_count_ = 0;
    current_bucket_ = 0;
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(nodes_, bucket_head_, overflow_, size_, operations_since_rebuild_, current_, base_,
            inverse_width_, window_end_, bucket_count_, current_bucket_);
  }

 private:
  std::vector<Node> nodes_;                 // one per particle
  std::vector<std::int32_t> bucket_head_;   // first particle of each bucket's list
  std::vector<OverflowEntry> overflow_;     // events at or after window_end_, unsorted
  Index size_ = 0;                          // particles with a finite time
  Index operations_since_rebuild_ = 0;      // schedule and cancel calls
  IndexedHeap<4> current_;                  // events at or before the current bucket
  double base_ = 0.0;                       // start of the window (time unit)
  double inverse_width_ = 1.0;              // 1 / bucket width
  double window_end_ = -infinity;           // events at or after this are in the overflow
  std::int32_t bucket_count_ = 0;
  std::int32_t current_bucket_ = 0;         // buckets up to this one are in current_
  std::vector<double> scratch_;             // times at a rebuild, kept to avoid reallocating
};

}  // namespace granlayer

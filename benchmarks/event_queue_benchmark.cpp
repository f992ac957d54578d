// Event queues in the "hold" loop of an event-driven run: N particles, each with one scheduled
// event; per event, take the earliest, advance the clock to it, give that particle a new event
// at clock + Exp(mean 1) and do the same for a random partner (as a collision re-predicts both
// spheres). One benchmark item is one event, i.e. one next() and two schedule() calls.
//
// Models: IndexedHeap<2>, IndexedHeap<4>, CalendarQueue, and the textbook baseline
// LazyPriorityQueue: a std::priority_queue of (time, particle, counter) whose superseded
// entries stay in the heap and are skipped when they reach the top, recognised by a
// per-particle counter.
//
// The delays and partners are drawn once, outside the timed loop, so the loop times the queue
// and not the random-number generator; the loop first runs 2N events so that the times have
// reached the steady state of the hold model (pending times ≈ clock + Exp(1)) and the baseline
// its steady share of stale entries. The time unit is arbitrary: the calendar queue chooses its
// bucket width from the times, so the mean delay only rescales them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/event_queue.hpp"

namespace {

using granlayer::Index;
using granlayer::ScheduledEvent;

// The textbook event queue: no position array, so a moved event is a fresh push and the old
// entry is left behind, to be discarded when it surfaces.
class LazyPriorityQueue {
 public:
  explicit LazyPriorityQueue(Index n) : version_(static_cast<std::size_t>(n), 0) {}

  void schedule(Index particle, double time) {
    const std::uint32_t version = ++version_[static_cast<std::size_t>(particle)];
    if (time < std::numeric_limits<double>::infinity()) {
      heap_.push(Entry{time, static_cast<std::uint32_t>(particle), version});
    }
  }

  // Not const: this is where the stale entries are paid for.
  ScheduledEvent next() {
    while (!heap_.empty() && heap_.top().version != version_[heap_.top().particle]) heap_.pop();
    if (heap_.empty()) return {};
    return {static_cast<Index>(heap_.top().particle), heap_.top().time};
  }

  // Live plus stale entries: the memory the lazy scheme costs.
  [[nodiscard]] std::size_t entries() const { return heap_.size(); }

 private:
  struct Entry {
    double time;
    std::uint32_t particle;
    std::uint32_t version;
  };
  // std::priority_queue keeps the *largest* on top: "later" gives a min-heap, same tie rule.
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      return a.time > b.time || (a.time == b.time && a.particle > b.particle);
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, Later> heap_;
  std::vector<std::uint32_t> version_;
};

// Pre-drawn randomness, cycled: long enough (2^20 events) that the cycle does not matter, and
// the same for every N and every model.
struct Workload {
  static constexpr std::size_t length = std::size_t{1} << 20;
  std::vector<double> delays;        // 2 per event, Exp(mean 1)
  std::vector<std::uint32_t> bits;   // 1 per event, uniform: the partner, see partner()

  // Partner in [0, n) by multiply-shift: one multiplication in the timed loop, and a bias of
  // at most n / 2^32 (2^-12 at the largest N), irrelevant here.
  [[nodiscard]] Index partner(std::size_t k, Index n) const {
    return static_cast<Index>((std::uint64_t{bits[k]} * static_cast<std::uint64_t>(n)) >> 32);
  }
};

const Workload& workload() {
  static const Workload w = [] {
    granlayer::Random random(1993);
    Workload drawn;
    drawn.delays.resize(2 * Workload::length);
    drawn.bits.resize(Workload::length);
    for (double& d : drawn.delays) d = -std::log1p(-random.uniform());
    for (std::uint32_t& b : drawn.bits) b = static_cast<std::uint32_t>(random() >> 32);
    return drawn;
  }();
  return w;
}

template <class Queue>
void BM_EventQueue_Hold(benchmark::State& state) {
  const Index n = state.range(0);
  const Workload& w = workload();
  Queue queue(n);
  for (Index i = 0; i < n; ++i) {
    queue.schedule(i, w.delays[static_cast<std::size_t>(i) % w.delays.size()]);
  }

  double clock = 0.0;
  std::size_t k = 0;
  bool in_order = true;
  auto one_event = [&] {
    const ScheduledEvent e = queue.next();
    in_order = in_order && e.time >= clock;
    clock = e.time;
    queue.schedule(e.particle, clock + w.delays[2 * k]);
    queue.schedule(w.partner(k, n), clock + w.delays[2 * k + 1]);
    k = (k + 1) % Workload::length;
  };

  for (Index event = 0; event < 2 * n; ++event) one_event();
  for (auto _ : state) {
    one_event();
  }
  benchmark::DoNotOptimize(clock);
  if (!in_order) state.SkipWithError("an event came out before the clock");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  if constexpr (requires { queue.entries(); }) {
    state.counters["entries_per_particle"] =
        static_cast<double>(queue.entries()) / static_cast<double>(n);
  }
}

void hold_ladder(benchmark::internal::Benchmark* b) { b->RangeMultiplier(4)->Range(512, 1 << 20); }

}  // namespace

BENCHMARK_TEMPLATE(BM_EventQueue_Hold, LazyPriorityQueue)->Apply(hold_ladder);
BENCHMARK_TEMPLATE(BM_EventQueue_Hold, granlayer::IndexedHeap<2>)->Apply(hold_ladder);
BENCHMARK_TEMPLATE(BM_EventQueue_Hold, granlayer::IndexedHeap<4>)->Apply(hold_ladder);
BENCHMARK_TEMPLATE(BM_EventQueue_Hold, granlayer::CalendarQueue)->Apply(hold_ladder);

BENCHMARK_MAIN();

// The event queues against a naive reference queue (a vector of times, earliest found by a
// linear scan, ties to the smaller index): long random operation sequences with fixed seeds, over
// a ladder of particle counts and several time distributions, comparing next(), size() and the
// stored times at every step. Then the fixed rules (ties, NaN refused, clear) and the cases a
// bucketed queue can get wrong (the present and the past, ties, +inf only, 1e300, a clock at 1e9
// with micro-spacings).
//
// Exact equality of times is the right check throughout: a queue copies the doubles it is given
// and never computes with them, so time_of and next().time must return the very same bits.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/engine/event_queue.hpp"

using namespace granlayer;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

static_assert(ParticleEventQueue<IndexedHeap<2>>);
static_assert(ParticleEventQueue<IndexedHeap<4>>);
static_assert(ParticleEventQueue<CalendarQueue>);

// A queue without cancel, and one whose next() is not a ScheduledEvent, are not queues.
struct NoCancel {
  explicit NoCancel(Index) {}
  void schedule(Index, double) {}
  ScheduledEvent next() const { return {}; }
  double time_of(Index) const { return inf; }
  Index size() const { return 0; }
  bool empty() const { return true; }
  void clear() {}
};
struct PairNext {
  explicit PairNext(Index) {}
  void schedule(Index, double) {}
  void cancel(Index) {}
  std::pair<Index, double> next() const { return {}; }
  double time_of(Index) const { return inf; }
  Index size() const { return 0; }
  bool empty() const { return true; }
  void clear() {}
};
static_assert(!ParticleEventQueue<NoCancel>);
static_assert(!ParticleEventQueue<PairNext>);

// The reference: obviously right, O(n) per next().
class ReferenceQueue {
 public:
  explicit ReferenceQueue(Index n) : times_(static_cast<std::size_t>(n), inf) {}
  void schedule(Index i, double t) {
    double& stored = times_[static_cast<std::size_t>(i)];
    size_ += Index{t < inf} - Index{stored < inf};
    stored = t;
  }
  void cancel(Index i) { schedule(i, inf); }
  ScheduledEvent next() const {
    ScheduledEvent best;
    for (std::size_t i = 0; i < times_.size(); ++i) {
      // Strictly earlier only: among equal times the first, i.e. smallest, index stays.
      if (times_[i] < best.time) best = {static_cast<Index>(i), times_[i]};
    }
    return best;
  }
  double time_of(Index i) const { return times_[static_cast<std::size_t>(i)]; }
  Index size() const { return size_; }
  Index particle_count() const { return static_cast<Index>(times_.size()); }
  void clear() {
    std::fill(times_.begin(), times_.end(), inf);
    size_ = 0;
  }

 private:
  std::vector<double> times_;
  Index size_ = 0;
};

std::string describe(const ScheduledEvent& e) {
  std::ostringstream out;
  out.precision(17);
  out << "{particle " << e.particle << ", time " << e.time << "}";
  return out.str();
}

// Empty when the queue agrees with the reference; otherwise what differs. Checks next(),
// size(), empty(), the touched particle's time, and every particle's time if `sweep`.
template <class Q>
std::string disagreement(const Q& q, const ReferenceQueue& reference, Index touched, bool sweep) {
  std::ostringstream out;
  out.precision(17);
  const ScheduledEvent got = q.next();
  const ScheduledEvent want = reference.next();
  if (!(got == want)) {
    out << "next() = " << describe(got) << ", reference " << describe(want) << "; ";
  }
  const Index size = reference.size();
  if (q.size() != size) out << "size() = " << q.size() << ", reference " << size << "; ";
  if (q.empty() != (size == 0)) out << "empty() = " << q.empty() << "; ";
  auto check_time = [&](Index i) {
    if (!(q.time_of(i) == reference.time_of(i))) {
      out << "time_of(" << i << ") = " << q.time_of(i) << ", reference " << reference.time_of(i)
          << "; ";
    }
  };
  if (touched >= 0) check_time(touched);
  if (sweep) {
    for (Index i = 0; i < reference.particle_count(); ++i) check_time(i);
  }
  return out.str();
}

enum class Times { uniform, exponential, ties, huge_spread, large_clock };

const char* name_of(Times times) {
  switch (times) {
    case Times::uniform: return "uniform";
    case Times::exponential: return "exponential";
    case Times::ties: return "ties";
    case Times::huge_spread: return "huge_spread";
    case Times::large_clock: return "large_clock";
  }
  return "?";
}

double start_clock(Times times) { return times == Times::large_clock ? 1e9 : 0.0; }

// A positive delay from now, in the distribution's style.
double delay(Times times, Random& random) {
  switch (times) {
    case Times::uniform: return random.uniform();
    case Times::exponential: return -std::log1p(-random.uniform());
    case Times::ties: return static_cast<double>(random.below(3));  // integers: exact ties
    case Times::huge_spread: return std::pow(10.0, random.uniform(-300.0, 300.0));
    case Times::large_clock: return random.uniform(0.0, 1e-6);  // a few ulps of 1e9 to ~8000
  }
  return 1.0;
}

// A new event time seen from `clock`; huge_spread also puts events at exactly 1e300.
double fresh_time(Times times, double clock, Random& random) {
  if (times == Times::huge_spread && random.below(8) == 0) return 1e300;
  if (times == Times::ties) return std::floor(clock) + delay(times, random);
  return clock + delay(times, random);
}

// One random operation sequence, checked against the reference at every step.
template <class Q>
void run_against_reference(Index n, Times times, std::uint64_t seed, int steps) {
  Random random(seed, static_cast<std::uint64_t>(n));
  Q queue(n);
  ReferenceQueue reference(n);
  double clock = start_clock(times);
  const bool sweep_every_step = n <= 100;
  const auto nn = static_cast<std::uint64_t>(n);

  auto apply = [&](Index i, double t, const char* what, int step) {
    queue.schedule(i, t);
    reference.schedule(i, t);
    if (step < 0 && !sweep_every_step) return;  // bulk fills of large n: checked once after
    const std::string why = disagreement(queue, reference, i, sweep_every_step || step % 97 == 0);
    if (!why.empty()) {
      FAIL("n " << n << ", times " << name_of(times) << ", seed " << seed << ", step " << step
                << ", " << what << "(" << i << ", " << t << "): " << why);
    }
  };

  auto fill = [&](const char* what) {
    for (Index k = 0; k < n; ++k) apply(k, fresh_time(times, clock, random), what, -1);
    const std::string why = disagreement(queue, reference, no_particle, true);
    if (!why.empty()) FAIL("seed " << seed << ", after " << what << ": " << why);
  };

  fill("fill");  // the engine's start: every particle gets an event

  for (int step = 0; step < steps; ++step) {
    const auto i = static_cast<Index>(random.below(nn));
    const double old = reference.time_of(i);
    const std::uint64_t op = random.below(100);
    if (op < 40) {
      // Pop-like, as the engine does: take the earliest, advance the clock to it, give that
      // particle and a random partner new events.
      const ScheduledEvent e = queue.next();
      if (e.particle == no_particle) {
        apply(i, fresh_time(times, clock, random), "refill", step);
        continue;
      }
      clock = e.time;
      apply(e.particle, fresh_time(times, clock, random), "pop", step);
      apply(i, fresh_time(times, clock, random), "partner", step);
    } else if (op < 52) {
      apply(i, fresh_time(times, clock, random), "fresh", step);
    } else if (op < 58) {
      apply(i, clock, "now", step);  // the present: must come out next, or tie by index
    } else if (op < 62) {
      apply(i, clock - delay(times, random), "past", step);
    } else if (op < 66) {
      apply(i, old, "same", step);
    } else if (op < 72) {
      const auto j = static_cast<Index>(random.below(nn));
      apply(i, reference.time_of(j), "as_other", step);  // exact tie with another particle
    } else if (op < 80) {
      const double t = old < inf && old > clock ? clock + (old - clock) * random.uniform() : clock;
      apply(i, t, "earlier", step);
    } else if (op < 88) {
      const double t = old < inf ? old + delay(times, random) : fresh_time(times, clock, random);
      apply(i, t, "later", step);
    } else if (op < 93) {
      apply(i, inf, "infinity", step);
    } else if (op < 99 || step % 5 != 0) {
      queue.cancel(i);
      reference.cancel(i);
      const std::string why = disagreement(queue, reference, i, sweep_every_step);
      if (!why.empty()) {
        FAIL("seed " << seed << ", step " << step << ", cancel(" << i << "): " << why);
      }
    } else {
      // Rarely, a clear and a fresh start (as after a checkpoint restore).
      queue.clear();
      reference.clear();
      const std::string why = disagreement(queue, reference, no_particle, true);
      if (!why.empty()) FAIL("seed " << seed << ", step " << step << ", clear: " << why);
      fill("refill_all");
    }
  }
  const std::string why = disagreement(queue, reference, no_particle, true);
  CHECK(why.empty());
}

constexpr Times all_times[] = {Times::uniform, Times::exponential, Times::ties,
                               Times::huge_spread, Times::large_clock};

}  // namespace

TEMPLATE_TEST_CASE("event queue agrees with the naive queue on random operation sequences",
                   "[engine][event_queue]", IndexedHeap<2>, IndexedHeap<4>, CalendarQueue) {
  for (const Times times : all_times) {
    for (const Index n : {1, 2, 7, 100}) {
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        run_against_reference<TestType>(n, times, seed, 6000);
      }
    }
    // Large n: the linear-scan reference is the cost, so one sequence per distribution (the
    // next test runs the calendar's window through many rebuilds at this size).
    run_against_reference<TestType>(5000, times, 1, 12000);
  }
}

TEMPLATE_TEST_CASE("event queue: the engine's hold loop agrees with the indexed heap",
                   "[engine][event_queue]", IndexedHeap<2>, CalendarQueue) {
  // Many more events than the naive queue allows, against IndexedHeap<4>, itself checked above:
  // repeatedly take the earliest, reschedule it and a random partner later.
  for (const Times times : all_times) {
    const Index n = 5000;
    Random random(2007, static_cast<std::uint64_t>(times));
    TestType queue(n);
    IndexedHeap<4> heap(n);
    double clock = start_clock(times);
    for (Index i = 0; i < n; ++i) {
      const double t = fresh_time(times, clock, random);
      queue.schedule(i, t);
      heap.schedule(i, t);
    }
    bool agree = true;
    for (int event = 0; event < 200000 && agree; ++event) {
      if (event == 100000) {
        // The engine's change of time origin: every time shifted back by the clock.
        for (Index i = 0; i < n; ++i) {
          queue.schedule(i, queue.time_of(i) - clock);
          heap.schedule(i, heap.time_of(i) - clock);
        }
        clock = 0;
      }
      const ScheduledEvent e = heap.next();
      agree = queue.next() == e;
      if (!agree) FAIL("times " << name_of(times) << ", event " << event << ": next() = "
                                << describe(queue.next()) << ", heap " << describe(e));
      clock = e.time;
      const double t = fresh_time(times, clock, random);
      queue.schedule(e.particle, t);
      heap.schedule(e.particle, t);
      const auto partner = static_cast<Index>(random.below(static_cast<std::uint64_t>(n)));
      const double u = fresh_time(times, clock, random);
      queue.schedule(partner, u);
      heap.schedule(partner, u);
    }
    CHECK(agree);
    CHECK(queue.size() == n);
    if constexpr (std::is_same_v<TestType, CalendarQueue>) {
      // After the shift the calendar has rebuilt its window instead of degenerating into one
      // big heap. Only exact ties keep many events there, and two distributions make them:
      // integer times, and huge_spread, where most delays are below the clock's ulp.
      INFO("times " << name_of(times));
      if (times != Times::ties && times != Times::huge_spread) CHECK(queue.current_count() < 64);
    }
  }
}

TEMPLATE_TEST_CASE("event queue: equal times come out by increasing particle index",
                   "[engine][event_queue]", IndexedHeap<2>, IndexedHeap<4>, CalendarQueue) {
  TestType queue(10);
  for (const Index i : {7, 3, 9, 5, 0}) queue.schedule(i, 2.5);
  queue.schedule(8, 3.0);
  for (const Index expected : {0, 3, 5, 7, 9, 8}) {
    CHECK(queue.next().particle == expected);
    queue.cancel(queue.next().particle);
  }
  CHECK(queue.empty());
  CHECK(queue.next() == ScheduledEvent{no_particle, inf});
}

TEMPLATE_TEST_CASE("event queue refuses NaN and -inf times, naming 'time'",
                   "[engine][event_queue]", IndexedHeap<2>, IndexedHeap<4>, CalendarQueue) {
  TestType queue(4);
  queue.schedule(1, 1.0);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), -inf}) {
    try {
      queue.schedule(2, bad);
      FAIL("schedule(2, " << bad << ") did not throw");
    } catch (const ParameterError& error) {
      CHECK(error.parameter() == "time");
      CHECK_THAT(error.what(), Catch::Matchers::Contains("particle 2"));
    }
  }
  // The refused call changed nothing.
  CHECK(queue.size() == 1);
  CHECK(queue.time_of(2) == inf);
  CHECK(queue.next() == ScheduledEvent{1, 1.0});
  CHECK_THROWS_AS(TestType(-1), ParameterError);
}

TEMPLATE_TEST_CASE("event queue: clear() leaves every particle unscheduled",
                   "[engine][event_queue]", IndexedHeap<2>, IndexedHeap<4>, CalendarQueue) {
  const Index n = 300;
  TestType queue(n);
  Random random(5);
  for (Index i = 0; i < n; ++i) queue.schedule(i, random.uniform());
  for (int k = 0; k < 100; ++k) queue.schedule(queue.next().particle, 1.0 + random.uniform());
  queue.clear();
  CHECK(queue.empty());
  CHECK(queue.size() == 0);
  CHECK(queue.next() == ScheduledEvent{});
  bool all_infinite = true;
  for (Index i = 0; i < n; ++i) all_infinite = all_infinite && queue.time_of(i) == inf;
  CHECK(all_infinite);
  // And it works as new afterwards, here with times far below the old window.
  queue.schedule(42, -5.0);
  queue.schedule(7, -5.0);
  CHECK(queue.next() == ScheduledEvent{7, -5.0});
  CHECK(queue.size() == 2);
}

TEMPLATE_TEST_CASE("event queue: the cases a bucketed queue can get wrong",
                   "[engine][event_queue]", IndexedHeap<2>, IndexedHeap<4>, CalendarQueue) {
  SECTION("no particles, and a single particle") {
    TestType none(0);
    CHECK(none.empty());
    CHECK(none.next() == ScheduledEvent{});
    TestType one(1);
    one.schedule(0, 3.0);
    CHECK(one.next() == ScheduledEvent{0, 3.0});
    one.schedule(0, 1.0);
    CHECK(one.next() == ScheduledEvent{0, 1.0});
    one.schedule(0, 1e300);
    CHECK(one.next() == ScheduledEvent{0, 1e300});
    one.schedule(0, inf);
    CHECK(one.empty());
    CHECK(one.next() == ScheduledEvent{});
    one.cancel(0);  // cancelling nothing is fine
    CHECK(one.empty());
  }
  SECTION("all events at +inf") {
    TestType queue(50);
    for (Index i = 0; i < 50; ++i) queue.schedule(i, inf);
    CHECK(queue.empty());
    CHECK(queue.next() == ScheduledEvent{});
    queue.schedule(17, 0.5);
    CHECK(queue.next() == ScheduledEvent{17, 0.5});
  }
  SECTION("an event at the current time or in the past comes out next") {
    const Index n = 1000;
    TestType queue(n);
    for (Index i = 0; i < n; ++i) queue.schedule(i, 1.0 + 0.001 * static_cast<double>(i));
    // Advance past a few hundred events, as the engine would.
    for (int k = 0; k < 400; ++k) {
      const ScheduledEvent e = queue.next();
      queue.schedule(e.particle, e.time + 2.0);
    }
    const ScheduledEvent now = queue.next();
    queue.schedule(999, now.time);  // the present, tied with `now`, larger index
    CHECK(queue.next() == now);
    queue.schedule(3, now.time);  // the present, tied, smaller index
    CHECK(queue.next() == ScheduledEvent{3, now.time});
    queue.schedule(998, now.time - 0.5);  // the past
    CHECK(queue.next() == ScheduledEvent{998, now.time - 0.5});
  }
  SECTION("many events at exactly the same time") {
    const Index n = 2000;
    TestType queue(n);
    for (Index i = n - 1; i >= 0; --i) queue.schedule(i, i % 4 == 0 ? 7.0 : 8.0);
    for (Index k = 0; k < n; ++k) {
      const ScheduledEvent e = queue.next();
      const Index expected = k < n / 4 ? 4 * k : (k - n / 4) + (k - n / 4) / 3 + 1;
      if (!(e == ScheduledEvent{expected, k < n / 4 ? 7.0 : 8.0})) {
        FAIL("pop " << k << ": " << describe(e) << ", expected particle " << expected);
      }
      queue.cancel(e.particle);
    }
    CHECK(queue.empty());
  }
  SECTION("times spanning the whole range of doubles") {
    // Differences of these overflow to inf: the calendar must fall back, not misfile them.
    const double big = std::numeric_limits<double>::max();
    const double values[] = {-big, -1e300, -1.0, 0.0, 1e-300, 1.0, 1e300, big};
    const Index n = 64;
    TestType queue(n);
    ReferenceQueue reference(n);
    Random random(11);
    for (int step = 0; step < 4000; ++step) {
      const auto i = static_cast<Index>(random.below(static_cast<std::uint64_t>(n)));
      const double t = values[random.below(8)];
      // Mostly pop-like: the earliest particle moves to a random one of the values.
      const Index earliest = queue.next().particle;
      const Index moved = earliest == no_particle || random.below(4) == 0 ? i : earliest;
      queue.schedule(moved, t);
      reference.schedule(moved, t);
      const std::string why = disagreement(queue, reference, moved, true);
      if (!why.empty()) FAIL("step " << step << ": " << why);
    }
    CHECK(queue.size() == reference.size());
  }
  SECTION("times far in the future and a clock at 1e9 with tiny spacings") {
    const Index n = 500;
    TestType queue(n);
    Random random(9);
    for (Index i = 0; i < n; ++i) {
      queue.schedule(i, i % 10 == 0 ? 1e300 : 1e9 + 1e-6 * random.uniform());
    }
    double clock = 0;
    for (int k = 0; k < 10 * n; ++k) {
      const ScheduledEvent e = queue.next();
      if (e.time < clock) FAIL("event " << k << " at " << e.time << " before the clock " << clock);
      clock = e.time;
      if (e.time < 1e300) queue.schedule(e.particle, e.time + 1e-6 * random.uniform());
      else queue.cancel(e.particle);
    }
    CHECK(clock > 1e9);
    CHECK(clock < 1e9 + 1.0);
  }
}

TEST_CASE("the heap's following-event hint is the second-earliest event", "[event_queue]") {
  // The hint feeds prefetching only, but for the heap it is exact: check it against a sort.
  const Index n = 300;
  IndexedHeap<4> queue(n);
  Random random(31);
  std::vector<double> times(std::size_t(n), inf);
  CHECK(queue.likely_following() == no_particle);
  for (int step = 0; step < 5000; ++step) {
    const Index p = Index(random.below(std::uint64_t(n)));
    const double t = random.below(10) == 0 ? inf : double(random.below(1000));
    queue.schedule(p, t);
    times[std::size_t(p)] = t;
    std::vector<std::pair<double, Index>> order;
    for (Index i = 0; i < n; ++i) {
      if (times[std::size_t(i)] < inf) order.emplace_back(times[std::size_t(i)], i);
    }
    std::sort(order.begin(), order.end());
    const Index expected = order.size() < 2 ? no_particle : order[1].second;
    if (queue.likely_following() != expected) FAIL("step " << step);
  }
}

TEST_CASE("the calendar queue's following-event hint names a scheduled particle",
          "[event_queue]") {
  // Only a hint: it must name a scheduled particle other than next(), or none, and in the
  // engine's hold pattern usually the true second (the rate is what makes prefetching pay).
  const Index n = 2000;
  CalendarQueue queue(n);
  Random random(37);
  CHECK(queue.likely_following() == no_particle);
  double clock = 0;
  for (Index i = 0; i < n; ++i) queue.schedule(i, random.uniform());
  int right = 0;
  const int steps = 20000;
  for (int step = 0; step < steps; ++step) {
    const ScheduledEvent e = queue.next();
    const Index hint = queue.likely_following();
    REQUIRE(hint != e.particle);
    if (hint != no_particle) REQUIRE(queue.time_of(hint) < inf);
    clock = e.time;
    queue.schedule(e.particle, clock - std::log(random.uniform()));
    if (queue.next().particle == hint) ++right;
  }
  CHECK(right > steps / 2);
}

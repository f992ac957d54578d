#pragma once
/// \file
/// The crews the soft-sphere engine's step sequence runs on (engine/time_stepped.hpp): the
/// calling thread alone (SoloCrew), or a team of threads that share the layer by space
/// (Team, engine/detail/spatial_shares.hpp) with what only a team needs: its barrier, the
/// capture of a serial part's exception, the clocks by which ThreadShares::by_speed sizes the
/// bands, and the spheres copied back into the user's order.

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/spatial_shares.hpp"
#include "granlayer/engine/detail/spin_barrier.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/verlet_list.hpp"
#include "granlayer/store/particle_store.hpp"

namespace granlayer::detail {

/// What a step renews before its forces: nothing, the Verlet list (and the near list from
/// it), or the near list alone.
enum class Refresh { none, rebuild, refilter };

/// What the step sequence asks of a crew. `together(body)` runs body(t) on each of its threads
/// t = 0, 1, …; thread t moves spheres [moved_begin(t), moved_end(t)); `leads(t)`: thread t
/// does the serial parts; `sync()` returns once every thread has called it; `serial(part)`
/// runs a serial part, and `stopped()` tells, after the next sync(), whether one failed;
/// `begin_run(t)` and `end_run(t)` frame thread t's part of a run; `refresh` carries the
/// step's Refresh from the leader to the others.
template <class C>
concept StepCrew = requires(C& crew, const C& view, int t, void (*part)()) {
  crew.together([](int) {});
  { view.leads(t) } -> std::convertible_to<bool>;
  crew.sync();
  crew.serial(part);
  { view.stopped() } -> std::convertible_to<bool>;
  crew.begin_run(t);
  crew.end_run(t);
  { view.moved_begin(t) } -> std::convertible_to<Index>;
  { view.moved_end(t) } -> std::convertible_to<Index>;
  { crew.refresh } -> std::convertible_to<Refresh>;
};

/// The crew of one thread, the caller's: nothing to wait for, nothing to stop (a serial
/// part's exception leaves at once), every sphere its own. Empty calls, so that the step
/// sequence compiled for it is the plain loop.
struct SoloCrew {
  Index spheres = 0;  ///< all of them
  Refresh refresh = Refresh::none;

  template <class Body>
  void together(Body&& body) {
    body(0);
  }
  [[nodiscard]] static constexpr bool leads(int) { return true; }
  static void sync() {}
  template <class Part>
  static void serial(Part&& part) {
    part();
  }
  [[nodiscard]] static constexpr bool stopped() { return false; }
  static void begin_run(int) {}
  static void end_run(int) {}
  [[nodiscard]] static Index moved_begin(int) { return 0; }
  [[nodiscard]] Index moved_end(int) const { return spheres; }
};

/// A probe that can take copies' work (observe/energy_input.hpp): each thread feeds its own.
template <class Probe>
inline constexpr bool merges_work = requires(Probe& p, const Probe& q) {
  p.add_work_from(q);
  p.reset();
};

/// What several threads share besides the spheres, `Store`s of scalar `S` with an energy
/// probe `Probe` (engine/detail/spatial_shares.hpp), and the crew interface on it. Thread 0
/// leads: it does the serial parts (the clock, the forcing, the tallies) while the others wait
/// at the next barrier.
template <class S, class Store, class Probe>
struct Team {
  /// For `threads` threads and `n` spheres, outer lists of cutoff + skin and near lists of
  /// cutoff + margin; `shares_by_speed`: ThreadShares::by_speed. Threads 1, 2, … get copies of
  /// `probe`, emptied, if it can take their work.
  Team(const Slab<S>& slab, S cutoff, S skin, S margin, int threads, Index n,
       bool shares_by_speed, const Probe& probe)
      : shares(slab, cutoff, skin, margin, threads, n),
        barrier(threads),
        scratch(n),
        scratch_order(std::size_t(n)),
        user_view(n),
        by_speed(shares_by_speed),
        busy(std::size_t(threads)),
        weights(std::size_t(threads), 1.0) {
    for (int t = 0; t < threads; ++t) {
      shares.foreign_force[std::size_t(t)].setZero(3, n);
      if constexpr (Store::template has<field::AngularVelocity>) {
        shares.foreign_spin[std::size_t(t)].setZero(3, n);
      }
    }
    if constexpr (merges_work<Probe>) {
      thread_probes.assign(std::size_t(threads - 1), probe);
      for (Probe& copy : thread_probes) copy.reset();
    }
  }

  [[nodiscard]] int size() const { return shares.threads(); }

  /// Runs body(t) on the team, t = 0 … size() − 1. body must not throw (serial parts that may
  /// run inside `serial`). A team smaller than asked for (a call from inside a parallel
  /// region, a thread limit) runs nothing and is refused: the work is split for size()
  /// threads, and fewer would leave some of it undone.
  template <class Body>
  void together(Body&& body) {
#if defined(_OPENMP)
    const int threads = size();
    int got = threads;
#pragma omp parallel num_threads(threads)
    {
      if (omp_get_num_threads() == threads) {
        body(omp_get_thread_num());
      } else {
#pragma omp single
        got = omp_get_num_threads();
      }
    }
    if (got != threads) {
      throw RuntimeError("granlayer: the soft-sphere engine asked OpenMP for " +
                         std::to_string(threads) + " threads and got " + std::to_string(got) +
                         " (a call from inside a parallel region, or OMP_THREAD_LIMIT?)");
    }
#else
    (void)body;
#endif
  }

  [[nodiscard]] static bool leads(int t) { return t == 0; }

  /// The barrier; with shares by speed, the wait is kept off the thread's working time.
  void sync() {
#if defined(_OPENMP)
    if (by_speed) {
      const auto start = std::chrono::steady_clock::now();
      barrier.arrive_and_wait();
      busy[std::size_t(omp_get_thread_num())].waited +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return;
    }
#endif
    barrier.arrive_and_wait();
  }

  /// A serial part, on thread 0: an exception stops the run at the team's next check of
  /// stopped() and is kept in `failure`, to be thrown once the team has ended.
  template <class Part>
  void serial(Part&& part) {
    try {
      part();
    } catch (...) {
      failure = std::current_exception();
      stop = true;
    }
  }
  [[nodiscard]] bool stopped() const { return stop; }

  void begin_run(int t) {
    if (by_speed) busy[std::size_t(t)].restart();
  }
  void end_run(int t) { settle_clock(t); }
  /// Thread t's working time so far into its clock (read by thread 0 at a rebuild).
  void settle_clock(int t) {
    if (by_speed) busy[std::size_t(t)].settle();
  }

  [[nodiscard]] Index moved_begin(int t) const { return shares.moved_begin(t); }
  [[nodiscard]] Index moved_end(int t) const { return shares.moved_end(t); }

  /// The spheres each thread owns now (its band), in thread order.
  [[nodiscard]] std::vector<Index> sphere_counts() const {
    std::vector<Index> counts;
    for (int t = 0; t < size(); ++t) counts.push_back(shares.end_of(t) - shares.begin_of(t));
    return counts;
  }

  /// The bands' weights from the threads' speeds since the last rebuild (thread 0, between
  /// barriers), and the working times counted afresh.
  void weigh_shares_by_speed() {
    std::vector<double> seconds;
    for (auto& clock : busy) {
      seconds.push_back(clock.seconds);
      clock.seconds = 0;
    }
    update_speed_weights(weights, seconds, sphere_counts());
  }

  /// The pairs of all threads' outer lists joined, for a forcing's partner table; renewed
  /// only after a rebuild.
  void join_pairs() {
    const Index build = shares.outer[0].builds();
    if (build == joined_build) return;
    joined_firsts.clear();
    joined_seconds.clear();
    for (const VerletList<S>& list : shares.outer) {
      joined_firsts.insert(joined_firsts.end(), list.firsts().begin(), list.firsts().end());
      joined_seconds.insert(joined_seconds.end(), list.seconds().begin(), list.seconds().end());
    }
    joined_build = build;
  }

  /// What threads 1, 2, … gave their probes' copies, added into `probe`, the copies emptied.
  void hand_work_to(Probe& probe)
    requires merges_work<Probe>
  {
    for (Probe& copy : thread_probes) {
      probe.add_work_from(copy);
      copy.reset();
    }
  }

  /// user_view from the engine's `particles`: the spheres in the user's order.
  void show_in_users_order(const Store& particles) {
    user_view.gather_from(particles, shares.rank, 0, particles.size());
  }

  /// Whether shares read from a checkpoint agree with each other and with `n` spheres.
  [[nodiscard]] bool fits(Index n) const {
    const auto t_count = std::size_t(size());
    const auto bounds_fit = [&](const std::vector<Index>& bounds) {
      return bounds.size() == t_count + 1 && bounds.front() == 0 && bounds.back() == n &&
             std::is_sorted(bounds.begin(), bounds.end());
    };
    bool ok = shares.order.size() == std::size_t(n) && shares.rank.size() == std::size_t(n) &&
                bounds_fit(shares.first) && bounds_fit(shares.first_moved) &&
                shares.first_cell.size() == t_count + 1 && shares.foreign.size() == t_count;
    for (std::size_t k = 0; ok && k < std::size_t(n); ++k) {
      const Index user = shares.order[k];
      ok = user >= 0 && user < n && shares.rank[std::size_t(user)] == Index(k);
    }
    for (std::size_t t = 0; ok && t < t_count; ++t) {
      ok = shares.outer[t].reference_positions().cols() == n;
    }
    return ok;
  }

  SpatialShares<S> shares;
  SpinBarrier barrier;
  Store scratch;  // the spheres in their new order, during a renumbering
  std::vector<Index> scratch_order;
  // What the engine's particles() shows: the spheres in the user's order.
  Store user_view;
  std::vector<std::int32_t> joined_firsts;  // the threads' pairs joined, for local kicks
  std::vector<std::int32_t> joined_seconds;
  Index joined_build = -1;
  // What thread 0 tells the team between barriers.
  bool stop = false;
  bool needs_sharing = false;  // restored from a one-thread state (the engine's visit_progress)
  bool by_speed = false;       // ThreadShares::by_speed
  Refresh refresh = Refresh::none;
  std::exception_ptr failure;
  // The probe's copies fed by threads 1, 2, …, added into the probe after each run.
  std::vector<Probe> thread_probes;
  // Shares by speed (ThreadShares::by_speed): each thread's clock, on a cache line of its
  // own since it is written at every barrier, and the bands' weights that came of it. A
  // thread's working time is its time in the team less its waits at barriers, so thread 0's
  // serial parts count as its work: it gets fewer spheres for them.
  struct alignas(64) Busy {
    double seconds = 0;  // worked since the last rebuild, up to `mark`
    std::chrono::steady_clock::time_point mark;  // since when `waited` counts
    double waited = 0;   // at barriers since `mark`
    // Counts from now, dropping what came since `mark` (the time between runs is no work).
    void restart() {
      mark = std::chrono::steady_clock::now();
      waited = 0;
    }
    // Adds the time since `mark`, less the waits, to `seconds`, and counts from now.
    void settle() {
      const auto now = std::chrono::steady_clock::now();
      seconds += std::chrono::duration<double>(now - mark).count() - waited;
      mark = now;
      waited = 0;
    }
  };
  std::vector<Busy> busy;
  std::vector<double> weights;
};

}  // namespace granlayer::detail

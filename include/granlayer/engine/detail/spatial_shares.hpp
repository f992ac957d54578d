#pragma once
/// \file
/// How the time-stepped engine shares a layer among threads: by space, so that each thread
/// works on spheres whose memory stays in its own core's cache.
///
/// At every rebuild of the Verlet list the spheres are renumbered in the order of their cells
/// (x fastest, then y), and thread t owns a run of cells, the spheres in them and the pairs
/// whose lower-numbered sphere is one of them: a band of the layer, all of x over a range of
/// y. A thread computes the contacts of its own pairs and moves its own spheres, so the cache
/// lines of a sphere's position, velocity and force pass between cores only for the spheres of
/// a band's edge (the cells next to another band), not every step for all (as when threads
/// take equal runs of one shared pair list: docs/notes/performance-log.md, "Two threads").
/// The partner of a pair at the edge may belong to a later thread; its force goes into a
/// buffer of the pair's thread (`foreign`), which the owner adds to its spheres after a
/// barrier, in thread order: the result is the same for any schedule.
///
/// The engine keeps its spheres in this order while it runs and `order` says whose each is:
/// what it shows its user (particles(), sphere numbers in messages and records) is in the
/// user's order.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// Weights for the threads' next shares, from the last: thread t worked `seconds[t]` on its
/// `spheres[t]` spheres, all over the same steps. Its new weight is its speed, spheres[t] /
/// seconds[t], over the threads' mean speed, averaged half and half with its old weight (the
/// timing of a few steps is noisy, and bands that follow every flicker would keep moving), and
/// kept within [1/4, 4]; the weights are scaled to a mean of 1. Nothing changes when a thread
/// has no time or no spheres to show.
inline void update_speed_weights(std::span<double> weights, std::span<const double> seconds,
                                 std::span<const Index> spheres) {
  const std::size_t count = weights.size();
  std::vector<double> speed(count);
  double mean = 0;
  for (std::size_t t = 0; t < count; ++t) {
    if (!(seconds[t] > 0) || spheres[t] <= 0) return;
    speed[t] = double(spheres[t]) / seconds[t];
    mean += speed[t] / double(count);
  }
  double total = 0;
  for (std::size_t t = 0; t < count; ++t) {
    weights[t] = std::clamp(0.5 * weights[t] + 0.5 * speed[t] / mean, 0.25, 4.0);
    total += weights[t];
  }
  for (double& w : weights) w *= double(count) / total;
}

template <class S>
class SpatialShares {
 public:
  /// For `threads` threads, `n` spheres, outer lists of cutoff + skin and near lists of
  /// cutoff + margin. The spheres start in the user's order, shared in equal runs.
  SpatialShares(const Slab<S>& slab, S cutoff, S skin, S margin, int threads, Index n)
      : grid(slab, cutoff + skin),
        cells(std::size_t(n)),
        order(std::size_t(n)),
        rank(std::size_t(n)),
        first(std::size_t(threads) + 1),
        first_cell(std::size_t(threads) + 1),
        first_moved(std::size_t(threads) + 1),
        foreign(std::size_t(threads)),
        foreign_force(std::size_t(threads)),
        foreign_spin(std::size_t(threads)) {
    for (Index k = 0; k < n; ++k) order[std::size_t(k)] = rank[std::size_t(k)] = k;
    for (int t = 0; t <= threads; ++t) first[std::size_t(t)] = n * t / threads;
    align_moved();
    for (int t = 0; t < threads; ++t) {
      outer.emplace_back(slab, cutoff, skin);
      near.emplace_back(slab, cutoff, margin);
    }
  }

  [[nodiscard]] int threads() const { return int(outer.size()); }
  /// Thread t's pairs are those whose lower-numbered sphere is in [begin_of(t), end_of(t)).
  [[nodiscard]] Index begin_of(int t) const { return first[std::size_t(t)]; }
  [[nodiscard]] Index end_of(int t) const { return first[std::size_t(t) + 1]; }
  /// Thread t moves spheres [moved_begin(t), moved_end(t)): its own run, its ends shifted to
  /// multiples of 8 spheres (of 64 bytes in the 3 × N arrays of doubles), so that no two threads
  /// write one cache line and the vector loads of a pass do not straddle lines.
  [[nodiscard]] Index moved_begin(int t) const { return first_moved[std::size_t(t)]; }
  [[nodiscard]] Index moved_end(int t) const { return first_moved[std::size_t(t) + 1]; }

  /// After `grid` was rebuilt on the present positions: the cell runs of the threads, each
  /// with about as many spheres as the others, or with `weights` (one per thread, > 0), shares
  /// in proportion to them (whole cells: a cell is never split).
  void choose_shares(std::span<const double> weights = {}) {
    const int t_count = threads();
    const Index n = Index(cells.size());
    const Index cell_total = grid.cell_count();
    first_cell[0] = 0;
    first_cell[std::size_t(t_count)] = cell_total;
    double total = 0;
    for (const double w : weights) total += w;
    double below = 0;  // the weights of the threads before t
    Index c = 0;
    for (int t = 1; t < t_count; ++t) {
      Index target = n * t / t_count;
      if (!weights.empty()) {
        below += weights[std::size_t(t - 1)];
        target = std::clamp(Index(std::llround(double(n) * below / total)), Index(0), n);
      }
      while (c < cell_total && grid.first_in(c) < target) ++c;
      first_cell[std::size_t(t)] = c;
    }
    for (int t = 0; t <= t_count; ++t) {
      const Index cell = first_cell[std::size_t(t)];
      first[std::size_t(t)] = cell < cell_total ? grid.first_in(cell) : n;
    }
    align_moved();
  }

  // first_moved from first: the inner ends rounded to the nearest multiple of 8.
  void align_moved() {
    const Index n = Index(cells.size());
    const std::size_t last = first.size() - 1;
    for (std::size_t t = 0; t <= last; ++t) {
      const Index rounded = (first[t] + 4) / 8 * 8;
      first_moved[t] = t == 0 ? 0 : t == last ? n : std::min(rounded, n);
    }
  }

  /// Thread t's foreign spheres from its outer list (call after building it): the partners
  /// beyond its own run, in increasing order, each once.
  void collect_foreign(int t, std::vector<std::uint8_t>& seen) {
    const Index end = end_of(t);
    std::vector<std::int32_t>& mine = foreign[std::size_t(t)];
    mine.clear();
    seen.assign(cells.size() - std::size_t(std::min<Index>(end, Index(cells.size()))), 0);
    for (const std::int32_t j : outer[std::size_t(t)].seconds()) {
      if (j >= end && !seen[std::size_t(j - end)]) {
        seen[std::size_t(j - end)] = 1;
        mine.push_back(j);
      }
    }
    std::sort(mine.begin(), mine.end());
  }

  /// The foreign spheres of thread `u` that thread `t` moves.
  [[nodiscard]] std::span<const std::int32_t> foreign_moved_by(int u, int t) const {
    const std::vector<std::int32_t>& list = foreign[std::size_t(u)];
    const auto low = std::lower_bound(list.begin(), list.end(), std::int32_t(moved_begin(t)));
    const auto high = std::lower_bound(low, list.end(), std::int32_t(moved_end(t)));
    return {list.data() + (low - list.begin()), std::size_t(high - low)};
  }

  /// What a checkpoint keeps: the order, the shares and the lists (the grid and the buffers
  /// are scratch, and the buffers are zero between steps).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(order, rank, first, first_cell, first_moved, foreign);
    for (VerletList<S>& list : outer) archive(list);
    for (VerletList<S>& list : near) archive(list);
  }

  CellGrid<S> grid;               // cells of the outer range, for the renumbering
  std::vector<Index> cells;       // scratch: the cell of each sphere
  std::vector<Index> order;       // the engine's sphere k is the user's sphere order[k]
  std::vector<Index> rank;        // and the user's sphere i is the engine's rank[i]
  std::vector<Index> first;       // thread t owns spheres [first[t], first[t + 1])
  std::vector<Index> first_cell;  // and cells [first_cell[t], first_cell[t + 1])
  std::vector<Index> first_moved;  // and moves spheres [first_moved[t], first_moved[t + 1])
  std::vector<VerletList<S>> outer;  // thread t's pairs within cutoff + skin
  std::vector<VerletList<S>> near;   // and within cutoff + margin
  std::vector<std::vector<std::int32_t>> foreign;  // thread t's partners beyond its run
  std::vector<Matrix3X<S>> foreign_force;  // their forces from thread t's pairs, else zero
  std::vector<Matrix3X<S>> foreign_spin;   // and spin-ups (rotating spheres only)
};

}  // namespace granlayer::detail

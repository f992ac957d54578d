#pragma once
/// \file
/// The soft-sphere engine's neighbour lists kept up (engine/time_stepped.hpp): the drift that
/// checks how far the spheres moved from where the lists were built, what that calls for (a
/// rebuild of the Verlet list from cells, or the near list refiltered from it), and doing it
/// on one thread or on a team, where a rebuild also renumbers the spheres by cell and shares
/// them out anew (engine/detail/spatial_shares.hpp).

#include <array>
#include <limits>
#include <span>
#include <utility>

#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/soft_passes.hpp"
#include "granlayer/engine/detail/spatial_shares.hpp"
#include "granlayer/engine/detail/thread_team.hpp"
#include "granlayer/geometry/periodic_axis.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// Functions on an `Engine`, a TimeSteppedEngine, whose friend this is.
template <class Engine>
struct SoftLists {
  using S = typename Engine::scalar_type;
  using Team = typename Engine::Team;

  // The lists of thread t: the engine's own on one thread.
  [[nodiscard]] static const VerletList<S>& outer_of(const Engine& e, int t) {
    return e.team_ ? e.team_->shares.outer[std::size_t(t)] : e.list_;
  }
  [[nodiscard]] static const VerletList<S>& near_of(const Engine& e, int t) {
    return e.team_ ? e.team_->shares.near[std::size_t(t)] : e.near_;
  }
  // The pairs thread t's contact search scans.
  [[nodiscard]] static const VerletList<S>& candidates(const Engine& e, int t = 0) {
    return e.use_near_ ? near_of(e, t) : outer_of(e, t);
  }

  // Which lists the last drift calls for, counted as done.
  static Refresh planned(Engine& e) {
    if (e.moved_beyond_skin_) {
      ++e.refreshes_.rebuilds;
      return Refresh::rebuild;
    }
    if (e.use_near_ && e.moved_beyond_margin_) {
      ++e.refreshes_.near_refreshes;
      return Refresh::refilter;
    }
    return Refresh::none;
  }

  // What the step's `crew.refresh` calls for: on one thread, the engine's lists; on a team,
  // thread t's part.
  static void renew(Engine& e, const SoloCrew& crew, int) {
    switch (crew.refresh) {
      case Refresh::rebuild:
        rebuild_alone(e);
        break;
      case Refresh::refilter:
        refilter_alone(e);
        break;
      case Refresh::none:
        break;
    }
  }
  static void renew(Engine& e, const Team& team, int t) {
    if (team.refresh == Refresh::rebuild) {
      rebuild_share(e, t);
    } else if (team.refresh == Refresh::refilter) {
      refilter_share(e, t);
    }
  }

  // Renews the lists the last drift called for, outside a run.
  static void refresh(Engine& e) {
    switch (planned(e)) {
      case Refresh::rebuild:
        rebuild(e);
        break;
      case Refresh::refilter:
        if (e.team_) {
          e.team_->together([&](int t) { refilter_share(e, t); });
        } else {
          refilter_alone(e);
        }
        break;
      case Refresh::none:
        break;
    }
  }

  static void rebuild(Engine& e) {
    if (e.team_) {
      e.team_->together([&](int t) { rebuild_share(e, t); });
      return;
    }
    rebuild_alone(e);
  }

  static void rebuild_alone(Engine& e) {
    keeping_history(e, [&] {
      fold(e, 0, e.particles_.size());
      const Matrix3X<S>& r = e.particles_.positions();
      e.list_.rebuild(r);
      if (e.use_near_) e.near_.rebuild_from(e.list_, r);
    });
  }

  static void refilter_alone(Engine& e) {
    keeping_history(e, [&] { e.near_.rebuild_from(e.list_, e.particles_.positions()); });
  }

  // `change` of the lists on one thread, a law's contact history carried from the list the
  // contact search scanned to the one it will scan (engine/detail/soft_contact_history.hpp).
  template <class Change>
  static void keeping_history(Engine& e, Change&& change) {
    if constexpr (Engine::remembers) {
      e.history_.stash(candidates(e));
      change();
      e.history_.carry_to(candidates(e), e.particles_.size());
    } else {
      change();
    }
  }

  // Thread t's part of a rebuild on a team: the spheres renumbered by cell, the threads' runs
  // of cells chosen anew, then each thread lists its own pairs.
  static void rebuild_share(Engine& e, int t) {
    Team& team = *e.team_;
    SpatialShares<S>& shares = team.shares;
    team.settle_clock(t);  // read by thread 0 below
    fold(e, shares.moved_begin(t), shares.moved_end(t));
    for (Index i = shares.moved_begin(t); i < shares.moved_end(t); ++i) {
      shares.cells[std::size_t(i)] = shares.grid.cell_of(e.particles_.positions().col(i));
    }
    team.sync();
    if (t == 0) {
      shares.grid.rebuild_from_cells(shares.cells);
      if (team.by_speed) {
        team.weigh_shares_by_speed();
        shares.choose_shares(team.weights);
      } else {
        shares.choose_shares();
      }
    }
    team.sync();
    const std::span<const Index> source = shares.grid.cell_order();
    const Index begin = shares.moved_begin(t);
    const Index end = shares.moved_end(t);
    team.scratch.gather_from(e.particles_, source, begin, end);
    for (Index k = begin; k < end; ++k) {
      team.scratch_order[std::size_t(k)] = shares.order[std::size_t(source[std::size_t(k)])];
    }
    team.sync();
    if (t == 0) {
      std::swap(e.particles_, team.scratch);
      std::swap(shares.order, team.scratch_order);
      for (std::size_t k = 0; k < shares.order.size(); ++k) {
        shares.rank[std::size_t(shares.order[k])] = Index(k);
      }
    }
    team.sync();
    VerletList<S>& outer = shares.outer[std::size_t(t)];
    outer.rebuild_by_rank(e.particles_.positions(), shares.grid,
                          shares.first_cell[std::size_t(t)],
                          shares.first_cell[std::size_t(t) + 1], begin, end);
    if (e.use_near_) refilter_share(e, t);
    shares.collect_foreign(t, e.tallies_[std::size_t(t)].flags);
  }

  static void refilter_share(Engine& e, int t) {
    SpatialShares<S>& shares = e.team_->shares;
    shares.near[std::size_t(t)].refilter_from(shares.outer[std::size_t(t)],
                                              e.particles_.positions(), shares.moved_begin(t),
                                              shares.moved_end(t));
  }

  // Periodic coordinates of spheres [begin, end) are folded only at rebuilds: between them the
  // lists' stored images assume the positions they were built on.
  static void fold(Engine& e, Index begin, Index end) {
    Matrix3X<S>& r = e.particles_.positions();
    for (Index i = begin; i < end; ++i) {
      r(0, i) = fold_into_box(r(0, i), e.slab_.lx);
      r(1, i) = fold_into_box(r(1, i), e.slab_.ly);
    }
  }

  // kick_drift_pass on spheres [begin, end) of thread t; returns whether one of them moved
  // beyond the outer list's trigger, and beyond the near list's.
  static std::array<bool, 2> kick_drift_range(Engine& e, Index begin, Index end, S h, int t) {
    S* w = nullptr;
    S* alpha = nullptr;
    if constexpr (Engine::rotates) {
      w = e.particles_.angular_velocities().data() + 3 * begin;
      alpha = e.particles_.torques().data() + 3 * begin;
    }
    S fall = S(0);
    if constexpr (Engine::has_gravity) fall = h * e.gravity_.acceleration;
    return kick_drift_pass<S, Engine::has_gravity, Engine::rotates>(
        end - begin, e.particles_.positions().data() + 3 * begin,
        e.particles_.velocities().data() + 3 * begin, e.particles_.forces().data() + 3 * begin,
        w, alpha, h, e.dt_, fall, outer_of(e, t).reference_positions().data() + 3 * begin,
        near_reference(e, t) + 3 * begin, outer_of(e, t).rebuild_trigger2(),
        near_trigger2(e, t));
  }

  // Sets the engine's moved_beyond_skin_ and moved_beyond_margin_ from the present positions.
  static void check_displacements(Engine& e) {
    e.moved_beyond_skin_ = false;
    e.moved_beyond_margin_ = false;
    for (int t = 0; t < e.threads_; ++t) {
      const Index begin = e.team_ ? e.team_->shares.moved_begin(t) : 0;
      const Index end = e.team_ ? e.team_->shares.moved_end(t) : e.particles_.size();
      const std::array<bool, 2> moved =
          moved_beyond(end - begin, e.particles_.positions().data() + 3 * begin,
                       outer_of(e, t).reference_positions().data() + 3 * begin,
                       near_reference(e, t) + 3 * begin, outer_of(e, t).rebuild_trigger2(),
                       near_trigger2(e, t));
      e.moved_beyond_skin_ = e.moved_beyond_skin_ || moved[0];
      e.moved_beyond_margin_ = e.moved_beyond_margin_ || moved[1];
    }
  }

  // What the near-list test compares with. Without a near list it runs against the outer
  // reference with no limit: never true.
  [[nodiscard]] static const S* near_reference(const Engine& e, int t) {
    return e.use_near_ ? near_of(e, t).reference_positions().data()
                       : outer_of(e, t).reference_positions().data();
  }
  [[nodiscard]] static S near_trigger2(const Engine& e, int t) {
    return e.use_near_ ? near_of(e, t).rebuild_trigger2() : std::numeric_limits<S>::infinity();
  }
};

}  // namespace granlayer::detail

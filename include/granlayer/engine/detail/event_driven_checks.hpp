#pragma once
/// \file
/// The event-driven engine's checks of its own state (as DynamO's checkSystem): no overlap, every
/// sphere between the plates and in its neighbour region, no event in the past, and a restored
/// state whose arrays agree. Written for the engine, which befriends it.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/pairs_within.hpp"

namespace granlayer::detail {

template <class E>
struct EventDrivenChecks {
  using G = typename E::Geometry;

  // EventDrivenEngine::largest_overlap().
  [[nodiscard]] static double largest_overlap(const E& e) {
    const Matrix3X<double> p = e.positions();
    CellGrid<double> grid(e.geometry_, e.geometry_.diameter);
    grid.rebuild(p);
    double worst = 0;
    for_each_pair_within(grid, e.geometry_, p, e.geometry_.diameter,
                         [&](Index, Index, const Vec3<double>&, double r2) {
                           worst = std::max(worst, e.geometry_.diameter - std::sqrt(r2));
                         });
    return worst;
  }

  // EventDrivenEngine::check_invariants().
  static void check_invariants(const E& e, double tolerance) {
    for (Index i = 0; i < e.size(); ++i) {
      const Vec3<double> p = e.position_now(i);
      if constexpr (PlateGeometry<G>) {
        const double offset = e.plate_offset();
        if (p.z() < e.geometry_.z_min() + offset - tolerance ||
            p.z() > e.geometry_.z_max() + offset + tolerance) {
          fail("sphere " + std::to_string(e.user_of_slot_[std::size_t(i)]) +
               " is outside the plates");
        }
      }
      e.neighbors_.check(i, p, tolerance);
      if (e.queue_.time_of(i) < e.clock_) {
        fail("sphere " + std::to_string(e.user_of_slot_[std::size_t(i)]) +
             " has an event in the past");
      }
    }
    const double overlap = largest_overlap(e);
    if (overlap > tolerance) fail("spheres overlap by " + format_value(overlap));
  }

  // The sizes a restored state must agree on, and the slot map a permutation: a checksum-valid
  // file of another program version could still break these.
  static void check_restored(const E& e) {
    const std::size_t n = e.spheres_.size();
    std::vector<bool> seen(n, false);
    bool fits = e.user_of_slot_.size() == n && e.last_collision_.size() == n &&
                e.events_.size() == n;
    if constexpr (E::keeps_sphere_states) fits = fits && e.states_.size() == n;
    for (std::size_t k = 0; fits && k < n; ++k) {
      const Index i = e.user_of_slot_[k];
      fits = i >= 0 && std::size_t(i) < n && !seen[std::size_t(i)];
      if (fits) seen[std::size_t(i)] = true;
    }
    if (!fits) fail("the restored state's arrays do not agree with each other");
    e.geometry_.validate();
    e.collision_.validate();
  }

  [[noreturn]] static void fail(const std::string& what) {
    throw RuntimeError("granlayer: event-driven engine invariant violated: " + what);
  }
};

}  // namespace granlayer::detail

#pragma once
/// \file
/// The event-driven engine's checks of its own state (as DynamO's checkSystem): no overlap, every
/// sphere between the plates and in its neighbour region, no event in the past, and a restored
/// state whose arrays agree and which holds to all of these. Written for the engine, which
/// befriends it.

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

  // The starting positions folded into the box; ParameterError for velocities of another size,
  // and for a sphere outside the box (between the plates at its own diameter, in a mixture:
  // `diameters`, checked before) or with a non-finite position or velocity.
  static Matrix3X<double> wrapped_start(const E& e, const Matrix3X<double>& positions,
                                        const Matrix3X<double>& velocities,
                                        const ArrayX<double>& diameters) {
    if (velocities.cols() != positions.cols()) {
      throw ParameterError("velocities", "granlayer: 'velocities' has " +
                                             std::to_string(velocities.cols()) +
                                             " columns; it must have one per sphere (" +
                                             std::to_string(positions.cols()) + ")");
    }
    const Index n = positions.cols();
    Matrix3X<double> start(3, n);
    for (Index i = 0; i < n; ++i) {
      start.col(i) = e.geometry_.wrap(positions.col(i).eval());
      bool inside = e.geometry_.contains_center(start.col(i));
      if constexpr (E::mixed && PlateGeometry<G>) {
        const double inset = 0.5 * (e.geometry_.diameter - diameters[i]);
        inside = start(2, i) >= e.geometry_.z_min() - inset &&
                 start(2, i) <= e.geometry_.z_max() + inset;
      }
      if (!inside || !start.col(i).allFinite() ||
          !velocities.col(i).allFinite()) {
        throw ParameterError("positions", "granlayer: sphere " + std::to_string(i) +
                                              " starts outside the box or with a non-finite "
                                              "position or velocity");
      }
    }
    return start;
  }

  // The starting rim velocities (σ_i/2) ω, 3 × n, from the set-up's angular velocities (none
  // given: no spin; `diameters`: a mixture's). ParameterError for spins given to a rule that
  // keeps none, of another size, or not finite.
  static Matrix3X<double> start_spins(const E& e, const Matrix3X<double>& angular_velocities,
                                      const ArrayX<double>& diameters, Index n) {
    if (angular_velocities.size() == 0) return Matrix3X<double>::Zero(3, n);
    if (!E::spins) {
      throw ParameterError("angular_velocities",
                           "granlayer: 'angular_velocities' given, but the collision rule keeps "
                           "no spin (use a rough rule such as RoughHardSphereCollision)");
    }
    if (angular_velocities.cols() != n || !angular_velocities.allFinite()) {
      throw ParameterError("angular_velocities",
                           "granlayer: 'angular_velocities' must have one finite column per "
                           "sphere (" + std::to_string(n) + "); it has " +
                               std::to_string(angular_velocities.cols()));
    }
    if constexpr (E::mixed) {
      return angular_velocities * (0.5 * diameters.matrix()).asDiagonal();
    } else {
      (void)diameters;
      return angular_velocities * (0.5 * e.geometry_.diameter);
    }
  }

  // Overlapping spheres have no hard-sphere dynamics: refuse them rather than run garbage.
  static void refuse_overlapping_start(const E& e) {
    const double overlap = largest_overlap(e);
    if (overlap > 1e-9 * e.geometry_.diameter) {
      throw ParameterError("positions", "granlayer: the starting positions overlap by " +
                                            format_value(overlap) +
                                            " diameters; allowed: at most 1e-9");
    }
  }

  // EventDrivenEngine::largest_overlap().
  [[nodiscard]] static double largest_overlap(const E& e) {
    const Matrix3X<double> p = e.positions();
    CellGrid<double> grid(e.geometry_, e.geometry_.diameter);
    grid.rebuild(p);
    double worst = 0;
    if constexpr (E::mixed) {
      const ArrayX<double> d = e.diameters();
      for_each_pair_within(grid, e.geometry_, p, e.geometry_.diameter,
                           [&](Index i, Index j, const Vec3<double>&, double r2) {
                             worst = std::max(worst, 0.5 * (d[i] + d[j]) - std::sqrt(r2));
                           });
    } else {
      for_each_pair_within(grid, e.geometry_, p, e.geometry_.diameter,
                           [&](Index, Index, const Vec3<double>&, double r2) {
                             worst = std::max(worst, e.geometry_.diameter - std::sqrt(r2));
                           });
    }
    return worst;
  }

  // EventDrivenEngine::check_invariants().
  static void check_invariants(const E& e, double tolerance) {
    for (Index i = 0; i < e.size(); ++i) {
      const Vec3<double> p = e.position_now(i);
      if constexpr (PlateGeometry<G>) {
        const double offset = e.plate_offset();
        if (p.z() < e.floor_of(i) + offset - tolerance ||
            p.z() > e.ceiling_of(i) + offset + tolerance) {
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
    if constexpr (E::mixed) {
      fits = fits && e.sizes_.radii.size() == n && e.sizes_.masses.size() == n;
      for (std::size_t k = 0; fits && k < n; ++k) {
        const double r = e.sizes_.radii[k], m = e.sizes_.masses[k];
        fits = r > 0 && r <= 0.5 * e.geometry_.diameter && m > 0 && std::isfinite(m);
      }
    }
    for (std::size_t k = 0; fits && k < n; ++k) {
      const Index i = e.user_of_slot_[k];
      fits = i >= 0 && std::size_t(i) < n && !seen[std::size_t(i)];
      if (fits) seen[std::size_t(i)] = true;
    }
    if (!fits) fail("the restored state's arrays do not agree with each other");
    if constexpr (E::spins) {
      for (const auto& state : e.states_) {
        if (!state.rim_velocity.allFinite()) fail("a restored sphere's spin is not finite");
      }
    }
    e.geometry_.validate();
    e.collision_.validate();
    // A file summed again after editing passes the checksum: hold the state to what a fresh
    // start must satisfy (finite, inside the box, no overlap), and to the engine's bookkeeping.
    if (!std::isfinite(e.clock_) || !std::isfinite(e.offset_)) fail("the restored clock is not finite");
    if (!e.positions().allFinite() || !e.velocities().allFinite()) {
      fail("a restored sphere's position or velocity is not finite");
    }
    check_invariants(e, 1e-9 * e.geometry_.diameter);
  }

  [[noreturn]] static void fail(const std::string& what) {
    throw RuntimeError("granlayer: event-driven engine invariant violated: " + what);
  }
};

}  // namespace granlayer::detail

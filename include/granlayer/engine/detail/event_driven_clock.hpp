#pragma once
/// \file
/// The event-driven engine's clock: rebasing the time origin, so a run's length does not erode
/// the precision of event times, and the global velocity scale's O(1) rescaling and its
/// occasional folding into the stored velocities (detail/velocity_scale.hpp). Written for the
/// engine, which befriends it.

#include <cmath>
#include <numbers>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/event_records.hpp"
#include "granlayer/engine/free_flight.hpp"

namespace granlayer::detail {

template <class E>
struct EventDrivenClock {
  using Sphere = FlightRecord;
  using Observer = typename E::Observer;

  // Every real velocity times `factor`, in O(1): only the scale and the real-time clock change.
  // Trajectories are straight lines in the engine's internal time, so every predicted event
  // stays valid; the real time still to wait for it is divided by the factor.
  static void scale_all(E& e, double factor)
    requires E::has_velocity_scale
  {
    if (!(factor > 0) || !std::isfinite(factor)) {
      throw RuntimeError("granlayer: velocity rescaling by " + detail::format_value(factor) +
                         "; it must be positive and finite (is the kinetic energy zero?)");
    }
    const double now_internal = e.offset_ + e.clock_;
    const double now_real = e.real_time_of(now_internal);
    if constexpr (E::keeps_energy_accounts) {
      const auto& scale = e.scale_;
      e.accounts_.dissipated +=
          0.5 * scale.factor * scale.factor * scale.squares * (1 - factor * factor);
    }
    if constexpr (Observer::active) e.observer_.velocities_scaled(now_real, factor);
    e.scale_.real_base = now_real;
    e.scale_.internal_base = now_internal;
    e.scale_.factor *= factor;
    // Kicks keep adding energy that the sink takes out, so the scale drifts without bound (by
    // about e^-20 over 10^6 kicks at the paper's kick size): stored velocities and internal
    // time then live at scales where an event's remaining time is a tiny fraction of the clock
    // and loses its digits. Folding the scale into the velocities when it leaves [1/2, 2]
    // costs O(N) once per many rescalings.
    if (e.scale_.factor < 0.5 || e.scale_.factor > 2) fold_scale_into_velocities(e);
    // The running Σ|u|² collects the rounding of every kick; summing afresh once per N
    // rescalings keeps it exact to rounding at O(1) per rescaling.
    if (++e.scale_.rescalings_since_sum >= e.size()) {
      e.scale_.rescalings_since_sum = 0;
      e.scale_.squares = e.squared_speed_sum();
    }
  }

  // Moves the time origin to now: positions advanced, local times and event times shifted.
  // With a `stretch` f ≠ 1 the stored velocities are also multiplied by f and the times still
  // to come divided by it, which changes no trajectory (fold_scale_into_velocities); f = 1 is
  // exact, so a plain rebase is unchanged by it.
  static void rebase_clock(E& e, double stretch = 1) {
    const double now = e.clock_;
    for (Index i = 0; i < e.size(); ++i) {
      e.bring_to_now(i);
      Sphere& s = e.sphere(i);
      s.time = 0;
      s.v *= stretch;
      e.last_collision_[std::size_t(i)] = (e.last_collision_[std::size_t(i)] - now) / stretch;
      const double t = e.queue_.time_of(i);
      if (t < free_flight::never) e.queue_.schedule(i, (t - now) / stretch);
    }
    e.offset_ += now;
    e.clock_ = 0;
    e.events_since_rebase_ = 0;
    if constexpr (E::plates_move) {
      // Reduced at every rebase: the phase never grows with the run's length.
      e.phase_base_ = std::remainder(e.phase_base_ + e.plates_.angular_frequency() * now,
                                   2 * std::numbers::pi);
    }
  }

  // Real velocities become the stored ones (scale 1) and internal time restarts at 0 now:
  // a common rescaling of every stored velocity and remaining event time, which changes no
  // trajectory, so no event needs predicting again.
  static void fold_scale_into_velocities(E& e)
    requires E::has_velocity_scale
  {
    e.scale_.real_base = e.time();
    rebase_clock(e, e.scale_.factor);
    e.offset_ = 0;  // the real clock keeps the origin: internal time restarts at 0
    e.scale_.internal_base = 0;
    e.scale_.squares = e.squared_speed_sum();
    e.scale_.factor = 1;
  }

};

}  // namespace granlayer::detail

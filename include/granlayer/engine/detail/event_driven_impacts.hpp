#pragma once
/// \file
/// The event-driven engine's impacts: a collision of two spheres, a sphere at a still or a
/// moving plate (with the resting rule of the engine's file comment), and a forcing's kick. The
/// collision rule decides the velocity changes; this is the engine's side: the TC model's
/// decision, the bookkeeping (counters, TC times, energy accounts, observer, probe), the
/// forcing's hooks and the new predictions. Written for the engine, which befriends it.
///
/// The resting rule: a sphere the plate would carry along (its rebound slower than the plate's
/// push can sustain) could collide ever more often and stall the clock, as a bouncing ball
/// does. It is instead sent off at the speed that makes its hop last `tc_duration` under the
/// acceleration pressing it on the plate, |a| tc / 2, so a resting sphere costs one event per
/// tc. The energy this adds is counted apart (EnergyAccounts::lifted, EventCounts::lifted); it
/// is of order (g tc)² per event.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "granlayer/collision/impact.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/event_records.hpp"
#include "granlayer/engine/queue_concepts.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/geometry/concepts.hpp"

namespace granlayer::detail {

template <class E>
struct EventDrivenImpacts {
  using G = typename E::Geometry;
  using Sphere = FlightRecord;
  using SphereState = typename E::SphereState;
  using Dissipation = typename E::Dissipation;
  using Observer = typename E::Observer;
  using Forcing = typename E::Forcing;
  using View = typename E::View;

  static void collide(E& e, Index i, Index j) {
    // j's list is needed once i's prediction is done: ask for it now.
    if constexpr (requires { e.neighbors_.prefetch(j); }) e.neighbors_.prefetch(j);
    e.bring_to_now(i);
    e.bring_to_now(j);
    // The image of j next to i: the pair is in contact and the box is at least three
    // diameters, so the minimum image is the right one.
    Sphere& a = e.sphere(i);
    Sphere& b = e.sphere(j);
    const Vec3<double> rij = e.geometry_.minimum_image((a.r - b.r).eval());
    const Vec3<double> n = rij.normalized();
    const Vec3<double> vij = a.v - b.v;
    const bool tc_elastic = e.within_tc(i) || e.within_tc(j);
    if (tc_elastic) ++e.counts_.elastic_by_tc;
    const double f = e.scale();
    const PairChange<double> change = e.collision_.pair(PairImpact<double, SphereState>{
        .normal = n,
        .velocity = vij,
        .normal_speed = n.dot(vij),
        .velocity_scale = f,
        .first = e.user_of_slot_[std::size_t(i)],
        .second = e.user_of_slot_[std::size_t(j)],
        .first_mass = e.mass_of(i),
        .second_mass = e.mass_of(j),
        .elastic = Dissipation::elastic_collisions || tc_elastic,
        .first_state = e.state_of(i),
        .second_state = e.state_of(j)});
    if constexpr (Observer::active) {
      const double now = e.time();
      e.observer_.velocity_changed(now, e.mass_of(i), a.v * f, (a.v + change.first) * f);
      e.observer_.velocity_changed(now, e.mass_of(j), b.v * f, (b.v + change.second) * f);
      e.observer_.pair_collided(rij, change.first * (f * e.mass_of(i)));
    }
    if constexpr (E::keeps_energy_accounts) e.accounts_.dissipated += f * f * change.lost;
    a.v += change.first;
    b.v += change.second;
    ++a.counter;
    ++b.counter;
    a.last_partner = std::int32_t(j);
    b.last_partner = std::int32_t(i);
    e.last_collision_[std::size_t(i)] = e.clock_;
    e.last_collision_[std::size_t(j)] = e.clock_;
    ++e.counts_.collisions;
    if constexpr (!std::is_same_v<Forcing, NoForcing>) {
      // i and j are predicted below in any case: a kick to them need not predict them first.
      e.deferred_ = {i, j};
      View view(e);
      e.forcing_.after_pair_collision(view, i, j);
      e.dissipation_.after_energy_input(view);
      e.deferred_ = {no_particle, no_particle};
    }
    e.predict_pair(i, j);
  }

  static void hit_plate(E& e, Index i, int plate) {
    if constexpr (PlateGeometry<G>) {
      if constexpr (E::curved_plate_times) {
        hit_moving_plate(e, i, plate);
      } else {
        hit_plate_now(e, i, plate);
      }
    }
  }

  // A plate collision under gravity or with moving plates: restitution in the plate's frame,
  // then the resting rule (file comment), then the energy records.
  static void hit_moving_plate(E& e, Index i, int plate)
    requires E::curved_plate_times
  {
    e.bring_to_now(i);
    Sphere& s = e.sphere(i);
    double offset = 0, plate_speed = 0, plate_acceleration = 0;
    if constexpr (E::plates_move) {
      const double phase = e.plate_phase_at(e.clock_);
      const double w = e.plates_.angular_frequency();
      offset = e.plates_.amplitude * std::sin(phase);
      plate_speed = e.plates_.amplitude * w * std::cos(phase);
      plate_acceleration = -e.plates_.amplitude * w * w * std::sin(phase);
    }
    double g = 0;
    if constexpr (E::has_gravity) g = e.gravity_.acceleration;
    s.r.z() = (plate == 0 ? e.floor_of(i) : e.ceiling_of(i)) + offset;
    const double normal = plate == 0 ? 1.0 : -1.0;
    const Vec3<double> before = s.v;
    const double spin_before = e.rotational_energy_of(i);
    // The acceleration pressing the sphere on the plate: gravity and the plate's own.
    const double pressing = (g + plate_acceleration) * normal;
    const double hop = 0.5 * pressing * e.options_.tc_duration;
    // The rule works in the plate's frame (its velocity change is the same in the box's).
    const Vec3<double> relative(before.x(), before.y(), before.z() - plate_speed);
    const PlateChange<double> change =
        ask_rule_at_plate(e, i, plate, relative, 1.0, std::max(hop, 0.0));
    // The relative normal speed after the collision, >= 0.
    const double restituted = std::max(normal * (relative.z() + change.velocity.z()), 0.0);
    double rebound = restituted;
    const bool lifted = rebound < hop;
    if (lifted) {
      rebound = hop;
      ++e.counts_.lifted;
    }
    s.v.x() += change.velocity.x();
    s.v.y() += change.velocity.y();
    s.v.z() = plate_speed + normal * rebound;
    // Kinetic energy change = plate's work on the moving plate − loss in its frame + lift.
    const double m = e.mass_of(i);
    e.accounts_.injected += m * (plate_speed * (s.v.z() - before.z()));
    e.accounts_.dissipated += m * change.lost;
    e.accounts_.lifted += m * (0.5 * (rebound * rebound - restituted * restituted));
    // A lifted sphere's hop already keeps it off the plate for about tc: its landing is not
    // made elastic by the TC model, so a resting sphere feels the plate's friction at every
    // hop (the hop lasts tc to rounding, which would otherwise make most of them elastic).
    finish_plate_collision(e, i, plate, before, e.rotational_energy_of(i) - spin_before,
                           /*opens_tc_window=*/!lifted);
  }

  static void hit_plate_now(E& e, Index i, int plate)
    requires PlateGeometry<G>
  {
    e.bring_to_now(i);
    // Put the centre exactly at the contact height: rounding cannot then carry it outside.
    Sphere& s = e.sphere(i);
    s.r.z() = plate == 0 ? e.floor_of(i) : e.ceiling_of(i);
    const Vec3<double> before = s.v;
    const double spin_before = e.rotational_energy_of(i);
    const double f = e.scale();
    const PlateChange<double> change = ask_rule_at_plate(e, i, plate, before, f, 0.0);
    s.v += change.velocity;
    if constexpr (E::keeps_energy_accounts) {
      e.accounts_.dissipated += e.mass_of(i) * (f * f * change.lost);
    }
    finish_plate_collision(e, i, plate, before, e.rotational_energy_of(i) - spin_before,
                           /*opens_tc_window=*/true);
  }

  // The collision rule's answer for sphere i at `plate`, moving at `velocity` relative to it
  // (stored units, `scale` the velocity scale), to be sent off at least at `least_rebound`
  // (the resting rule's hop). Plate collisions take part in the TC model:
  // without them a sphere pressed between a plate and its neighbours collapses, its collisions
  // crowding towards a time the clock never passes.
  GRANLAYER_INLINE static PlateChange<double> ask_rule_at_plate(E& e, Index i, int plate,
                                                                const Vec3<double>& velocity,
                                                                double scale,
                                                                double least_rebound) {
    const double normal = plate == 0 ? 1.0 : -1.0;
    return e.collision_.plate(PlateImpact<double, SphereState>{
        .normal = Vec3<double>(0, 0, normal),
        .velocity = velocity,
        .normal_speed = normal * velocity.z(),
        .velocity_scale = scale,
        .sphere = e.user_of_slot_[std::size_t(i)],
        .plate = plate,
        .elastic = Dissipation::elastic_collisions || e.within_tc(i),
        .least_rebound = least_rebound,
        .state = e.state_of(i)});
  }

  // What every plate collision ends with, still or moving plate alike, once sphere i's velocity
  // has changed from `before` (stored units) and its rotational energy by `spin_gain` (real
  // units; 0 without spins): the observer and the probe told, the sphere's bookkeeping (its TC
  // time, unless `opens_tc_window` is false), the forcing's hook, and its next event.
  static void finish_plate_collision(E& e, Index i, int plate, const Vec3<double>& before,
                                     double spin_gain, bool opens_tc_window) {
    Sphere& s = e.sphere(i);
    if (opens_tc_window) e.last_collision_[std::size_t(i)] = e.clock_;
    const double f = e.scale();
    if constexpr (Observer::active) {
      e.observer_.velocity_changed(e.time(), e.mass_of(i), before * f, s.v * f);
      e.observer_.plate_collided(plate, e.mass_of(i) * ((s.v.z() - before.z()) * f));
    }
    if constexpr (E::probing) {
      e.probe_.add_plate_work(
          s.r, plate,
          e.mass_of(i) * (0.5 * f * f * (s.v.squaredNorm() - before.squaredNorm())) + spin_gain);
    }
    ++s.counter;
    s.last_partner = -1;
    ++e.counts_.wall_collisions;
    if constexpr (!std::is_same_v<Forcing, NoForcing>) {
      e.deferred_ = {i, no_particle};  // predicted below
      View view(e);
      e.forcing_.after_wall_collision(view, i, plate);
      e.dissipation_.after_energy_input(view);
      e.deferred_ = {no_particle, no_particle};
    }
    e.predict(i);
  }

  static void kick(E& e, Index i, const Vec3<double>& dv_real) {
    e.bring_to_now(i);
    Sphere& s = e.sphere(i);
    const double f = e.scale();
    const Vec3<double> dv = dv_real / f;  // in stored units
    const Vec3<double> after = s.v + dv;
    if constexpr (Observer::active) {
      e.observer_.velocity_changed(e.time(), e.mass_of(i), s.v * f, after * f);
    }
    const double squares_added = e.mass_of(i) * (after.squaredNorm() - s.v.squaredNorm());
    if constexpr (E::keeps_energy_accounts) e.accounts_.injected += 0.5 * f * f * squares_added;
    if constexpr (E::has_velocity_scale) e.scale_.squares += squares_added;
    s.v = after;
    ++s.counter;
    s.last_partner = -1;
    if (i != e.deferred_[0] && i != e.deferred_[1]) e.predict(i);
  }
};

}  // namespace granlayer::detail

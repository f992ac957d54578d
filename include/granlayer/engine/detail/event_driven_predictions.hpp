#pragma once
/// \file
/// The event-driven engine's predictions: a sphere's earliest event from now (a collision with
/// one of its neighbour candidates, a plate, leaving its neighbour region) into the queue.
/// Written for the engine (EventDrivenEngine befriends it); the engine calls predict() and
/// predict_pair() after every velocity change.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "granlayer/core/types.hpp"
#include "granlayer/engine/contact_batch.hpp"
#include "granlayer/engine/detail/event_records.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/engine/plate_contact_time.hpp"
#include "granlayer/geometry/concepts.hpp"

namespace granlayer::detail {

template <class E>
struct EventDrivenPredictions {
  using G = typename E::Geometry;
  using Sphere = FlightRecord;
  using Event = EventRecord;

  // A prediction between gathering its candidates and scheduling its event.
  struct Prediction {
    Index sphere;
    Vec3<double> r, v;  // the sphere's position (now) and velocity
    double best;        // the earliest event found so far, from now
    Event event;
    std::int32_t partner;  // the candidate behind `best`, once the batch is emptied
  };

  // Finds sphere i's earliest event from now and schedules it. i must be at the current time.
  static void predict(E& e, Index i) {
    Prediction p = gather_candidates(e, i, e.batch_);
    take_earliest(e, e.batch_, p);
    schedule_prediction(e, p);
  }

  // Both spheres of a collision: the two batches' roots are independent, so the processor
  // overlaps their latencies when they are taken one after the other.
  static void predict_pair(E& e, Index i, Index j) {
    Prediction p = gather_candidates(e, i, e.batch_);
    Prediction q = gather_candidates(e, j, e.second_batch_);
    take_earliest(e, e.batch_, p);
    take_earliest(e, e.second_batch_, q);
    schedule_prediction(e, p);
    schedule_prediction(e, q);
  }

  // The first half of a prediction: still-plate times, and i's candidates into `batch` (a
  // full batch is emptied into the result on the way).
  static Prediction gather_candidates(E& e, Index i, ContactBatch& batch) {
    e.bring_to_now(i);
    Prediction p{i, e.sphere(i).r, e.sphere(i).v, free_flight::never, Event{}, -1};
    const Vec3<double>& ri = p.r;
    const Vec3<double>& vi = p.v;
    if constexpr (PlateGeometry<G> && !E::curved_plate_times) {
      int plate = -1;
      const double t = free_flight::plate_collision_time(ri.z(), vi.z(), e.floor_of(i),
                                                         e.ceiling_of(i), plate);
      if (t < p.best) {
        p.best = t;
        p.event = {EventKind::plate, plate, 0};
      }
    }
    // Spheres all alike touch at one distance, taken into locals before the loop: the batch's
    // stores could otherwise, for all the compiler knows, change the geometry's diameter.
    const double radius = e.radius_of(i);
    const double common_contact = e.geometry_.diameter;
    const double common_touching2 = common_contact * common_contact * (1 + 2e-9);
    const std::int32_t excluded = e.sphere(i).last_partner;
    e.neighbors_.for_each_candidate(i, [&](std::int32_t j, const Vec3<double>& shift) {
      const Sphere& other = e.spheres_[std::size_t(j)];
      const double dt = e.clock_ - other.time;
      Vec3<double> rj = other.r + other.v * dt + shift;
      Vec3<double> vj = other.v;
      if constexpr (E::has_gravity) {
        rj.z() -= 0.5 * e.gravity_.acceleration * dt * dt;
        vj.z() -= e.gravity_.acceleration * dt;
      }
      // The last partner, if it has not changed course either and still touches i, is entered
      // at rest relative to i: such a pair never collides (see the file comment).
      const double contact = E::mixed ? radius + e.radius_of(j) : common_contact;
      // Within 1e-9 σ of contact.
      const double touching2 = E::mixed ? contact * contact * (1 + 2e-9) : common_touching2;
      const Vec3<double> rij = ri - rj;
      const bool skip = j == excluded && other.last_partner == std::int32_t(i) &&
                        rij.squaredNorm() < touching2;
      const Vec3<double> vij = skip ? Vec3<double>::Zero().eval() : (vi - vj).eval();
      if constexpr (E::mixed) {
        batch.add(j, rij, vij, contact);
      } else {
        batch.add(j, rij, vij);
      }
      if (batch.full()) take_earliest(e, batch, p);
    });
    return p;
  }

  // The earliest contact of the candidates in `batch` into p (emptying it): at the geometry's
  // diameter for spheres all alike, at each pair's own distance in a mixture.
  [[gnu::always_inline]] static inline void take_earliest(const E& e, ContactBatch& batch,
                                                          Prediction& p) {
    if constexpr (E::mixed) {
      batch.take_earliest_each(p.best, p.partner);
    } else {
      batch.take_earliest(e.geometry_.diameter, p.best, p.partner);
    }
  }

  // The second half: the region exit and moving-plate times, then the event into the queue.
  static void schedule_prediction(E& e, Prediction& p) {
    const Index i = p.sphere;
    double& best = p.best;
    Event& event = p.event;
    if (p.partner >= 0) event = {EventKind::collision, p.partner, e.sphere(p.partner).counter};
    {
      // After the candidates, so that a region exit later than their earliest contact need
      // not be timed exactly (a shell exit's root is then skipped).
      int code = 0;
      const double t = e.neighbors_.exit_time(i, p.r, p.v, code, best);
      if (t < best) {
        best = t;
        event = {EventKind::cell_exit, code, 0};
      }
    }
    if constexpr (E::curved_plate_times) {
      // Last, so that the root search can stop at the earliest other event.
      int plate = -1;
      const double t = curved_plate_time(e, i, p.r.z(), p.v.z(), best, plate);
      if (t < best) {
        best = t;
        event = {EventKind::plate, plate, 0};
      }
    }
    e.events_[std::size_t(i)] = event;
    if (event.kind == EventKind::none) {
      e.queue_.cancel(i);
    } else {
      e.queue_.schedule(i, e.clock_ + best);
    }
  }

  // The earliest plate contact of sphere i at height z moving at vz now, before `horizon`, or
  // `never`; `plate` is set to 0 (bottom) or 1 (lid).
  static double curved_plate_time(const E& e, Index i, double z, double vz, double horizon,
                                  int& plate)
    requires E::curved_plate_times
  {
    const double floor = e.floor_of(i);
    const double ceiling = e.ceiling_of(i);
    plate_contact::GapFunction bottom, lid;
    double g = 0;
    if constexpr (E::has_gravity) g = e.gravity_.acceleration;
    double offset = 0, sin_phase = 0, cos_phase = 1;
    if constexpr (E::plates_move) {
      const double phase = e.plate_phase_at(e.clock_);
      sin_phase = std::sin(phase);
      cos_phase = std::cos(phase);
      offset = e.plates_.amplitude * sin_phase;
      bottom.q = -e.plates_.amplitude;
      lid.q = e.plates_.amplitude;
      bottom.omega = lid.omega = e.plates_.angular_frequency();
      bottom.phase = lid.phase = phase;
    }
    // Bottom: f = z(t) − z_min − z_b(t); lid: f = z_max + z_b(t) − z(t).
    bottom.c0 = z - floor - offset;
    bottom.c1 = vz;
    bottom.c2 = -g;
    lid.c0 = ceiling + offset - z;
    lid.c1 = -vz;
    lid.c2 = g;
    const double to_bottom =
        plate_contact::earliest_contact(bottom, horizon, sin_phase, cos_phase);
    const double to_lid = plate_contact::earliest_contact(
        lid, std::min(horizon, to_bottom), sin_phase, cos_phase);
    plate = to_lid < to_bottom ? 1 : 0;
    return std::min(to_bottom, to_lid);
  }

};

}  // namespace granlayer::detail

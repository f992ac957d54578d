#pragma once
/// \file
/// The event-driven hard-sphere engine: exact ballistic flight between instantaneous events.
///
/// Each sphere has one scheduled event, the earliest of: a collision with one of its neighbour
/// candidates, a plate collision (slab only), and leaving the region its candidates are valid
/// for (its cell, with CellCrossing; its shell, with ShellLists). The queue orders spheres by
/// that time. Positions are *lazy*: a sphere's position is stored at its own local time and
/// advanced only when it takes part in an event. Every velocity change bumps the sphere's event
/// counter, so a predicted collision whose partner has changed course since is recognised as
/// stale when it comes due and is re-predicted instead.
///
/// What an impact does to velocities is the collision rule's (the `collision` policy, an
/// ImpulsiveCollision: collision/concepts.hpp); the engine finds when spheres meet, decides
/// whether an impact must be elastic (below), hands the rule the impact and applies its answer.
///
/// Robustness rules:
///  - a pair found touching or overlapping (by rounding) while approaching collides at once, so
///    no pair tunnels (free_flight.hpp);
///  - two spheres that just collided with each other, and have not changed course since, are not
///    re-tested against each other while they still touch: in free flight they can only recede,
///    and skipping the test is what keeps rounding from making them collide twice at the same
///    instant (once apart, they are tested again: a small periodic box can bring one back
///    towards the other through another image);
///  - the clock is rebased every `rebase_interval` events: all local times are measured from the
///    last rebase, so the run's length does not erode the precision of event times;
///  - inelastic collapse: with the TC model (Luding & McNamara 1998) a collision, with a sphere
///    or a plate, within `tc_duration` of either sphere's previous collision is handed to the
///    rule marked elastic (for a rough rule: elastic and smooth), which bounds the collision
///    rate of a collapsing cluster (against a plate too). A resting sphere's hop (below) opens
///    no such window: its landing is an ordinary plate collision.
///
/// Gravity and vibrated plates (the `body_force` and `plates` policies, as in the soft-sphere
/// engine). Under gravity every flight is a parabola; two spheres share the acceleration, so
/// their relative motion stays straight and pair collision times stay those of free flight.
/// A sphere meets a plate, still or moving as A sin(2πνt), at the earliest root of a
/// transcendental gap function (plate_contact_time.hpp); the rule sees the sphere's velocity in
/// the plate's frame. The plate's phase is kept reduced to [−π, π] at every rebase, so a long
/// run loses no digits of it. A sphere resting on a plate hops once per `tc_duration` instead of
/// stalling the clock (the resting rule, engine/detail/event_driven_impacts.hpp): scenes with
/// gravity or moving plates need tc > 0.
///
/// The parts, each in its own file: predictions (engine/detail/event_driven_predictions.hpp),
/// impacts (event_driven_impacts.hpp), the clock and velocity scale (event_driven_clock.hpp,
/// velocity_scale.hpp), the checks of the engine's state (event_driven_checks.hpp), the
/// policies' view (event_driven_view.hpp), the per-sphere records (event_records.hpp) and the
/// Z order of storage (z_order.hpp); the set-up and records in engine/event_driven_setup.hpp.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/collision/impact.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/dissipation/concepts.hpp"
#include "granlayer/dissipation/inelastic.hpp"
#include "granlayer/engine/cell_crossing.hpp"
#include "granlayer/engine/event_driven_setup.hpp"
#include "granlayer/engine/contact_batch.hpp"
#include "granlayer/engine/detail/event_driven_checks.hpp"
#include "granlayer/engine/detail/event_driven_clock.hpp"
#include "granlayer/engine/detail/event_driven_impacts.hpp"
#include "granlayer/engine/detail/event_driven_predictions.hpp"
#include "granlayer/engine/detail/event_driven_view.hpp"
#include "granlayer/engine/detail/event_records.hpp"
#include "granlayer/engine/detail/velocity_scale.hpp"
#include "granlayer/engine/detail/z_order.hpp"
#include "granlayer/engine/event_queue.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/engine/neighbor_scheme.hpp"
#include "granlayer/engine/plate_contact_time.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/pairs_within.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/store/sphere_kinds.hpp"

namespace granlayer {

/// Hard spheres in `G` (Slab or PeriodicBox, double precision), composed from `Policies` (see
/// HardSpherePolicies): the spheres' kinds (all alike, of the geometry's diameter and unit mass;
/// or a mixture, each with its own diameter and mass: store/sphere_kinds.hpp), the collision
/// rule (smooth by default; a rough rule gives them spins, stored only then:
/// collision/rough_hard_sphere.hpp), the neighbour scheme,
/// forcing, dissipation, an observer told of every velocity change (CollisionalPressure;
/// NoObserver costs nothing) and the event queue.
template <Geometry G, class Policies = HardSpherePolicies>
  requires std::same_as<typename G::scalar_type, double>
class EventDrivenEngine {
 public:
  using Geometry = G;
  using Collision = typename Policies::collision;
  /// What the collision rule keeps per sphere (NoSphereState: nothing is stored).
  using SphereState = sphere_state_t<Collision>;
  using Neighbors = typename Policies::neighbors;
  using Forcing = typename Policies::forcing;
  using Dissipation = typename Policies::dissipation;
  using Observer = typename Policies::observer;
  using Queue = typename Policies::queue;
  using Plates = typename Policies::plates;
  using BodyForce = typename Policies::body_force;
  using Probe = typename Policies::probe;
  using Sizes = typename Policies::sizes;
  static_assert(SphereKinds<Sizes>, "EventDrivenEngine: sizes must be EqualSpheres or MixedSpheres");
  /// Each sphere has its own diameter and mass (kept per sphere only then).
  static constexpr bool mixed = Sizes::mixed;
  static_assert(ImpulsiveCollision<Collision> &&
                    std::same_as<typename Collision::scalar_type, double>,
                "EventDrivenEngine: the collision policy must be an ImpulsiveCollision in double "
                "precision (collision/concepts.hpp)");
  static constexpr bool keeps_sphere_states = !std::is_same_v<SphereState, NoSphereState>;
  /// The rule gives spheres a spin (its state has a rim velocity u = (σ/2) ω, and the rule
  /// says what rotational energy a state carries: collision/rough_hard_sphere.hpp).
  static constexpr bool spins = requires(const Collision rule, SphereState state) {
    { state.rim_velocity } -> std::convertible_to<Vec3<double>>;
    { rule.rotational_energy(state) } -> std::convertible_to<double>;
  };
  static_assert(ParticleEventQueue<Queue>);
  static_assert(EventNeighborScheme<Neighbors>);
  static constexpr bool has_gravity = BodyForce::acts;
  static constexpr bool plates_move = Plates::moves;
  /// Plate collision times need the transcendental search (or the parabola); without gravity
  /// and with still plates they stay a division.
  static constexpr bool curved_plate_times = has_gravity || plates_move;
  static constexpr bool probing = Probe::active;
  static_assert(!curved_plate_times || PlateGeometry<G>,
                "gravity and moving plates need plates: use a Slab");
  static_assert(!probing || PlateGeometry<G>, "an energy-input probe needs plates: use a Slab");
  /// A dissipation policy that rescales every velocity at once (GlobalSink) gets a global
  /// velocity scale; other scenes store and compute nothing for it.
  static constexpr bool has_velocity_scale = dissipation_rescales_velocities<Dissipation>;
  static_assert(!(has_velocity_scale && spins),
                "a global sink keeps every collision elastic and smooth, so spins could never "
                "change: a rough collision rule needs inelastic collisions");
  static_assert(!(has_velocity_scale && curved_plate_times),
                "a rescaling sink keeps flights straight in internal time: it cannot be "
                "combined with gravity or moving plates");
  /// Energy injected and dissipated are kept when the scene has a forcing, moving plates or
  /// gravity (the resting rule's energy).
  static constexpr bool keeps_energy_accounts =
      !std::is_same_v<Forcing, NoForcing> || curved_plate_times;

  /// Everything the engine starts from, by name (engine/event_driven_setup.hpp).
  using Setup = EventDrivenSetup<G, Policies>;

  /// Starts from the set-up's positions and velocities (3 × N each; positions must not
  /// overlap) at time 0. Throws ParameterError for invalid parameters, sizes or a box under
  /// three diameters.
  explicit EventDrivenEngine(Setup setup)
      : geometry_(setup.geometry),
        collision_(setup.collision),
        options_(setup.options),
        forcing_(std::move(setup.forcing)),
        dissipation_(std::move(setup.dissipation)),
        plates_(setup.plates),
        gravity_(setup.body_force),
        probe_(std::move(setup.probe)),
        random_(setup.seed),
        queue_(setup.positions.cols()) {
    const Matrix3X<double>& positions = setup.positions;
    const Matrix3X<double>& velocities = setup.velocities;
    geometry_.validate();
    collision_.validate();
    plates_.validate();
    gravity_.validate();
    options_.validate(/*resting_rule=*/curved_plate_times);
    const Index n = positions.cols();
    ArrayX<double> masses;
    if constexpr (mixed) {
      masses = detail::checked_masses(setup.diameters, setup.masses, n, geometry_.diameter);
    } else {
      detail::refuse_sizes_of_equal_spheres(setup.diameters, setup.masses);
    }
    const Matrix3X<double> start =
        Checks::wrapped_start(*this, positions, velocities, setup.diameters);
    if constexpr (std::is_same_v<Neighbors, ShellLists>) {
      double smallest = 0;
      if constexpr (mixed) smallest = n > 0 ? setup.diameters.minCoeff() : 0.0;
      neighbors_.setup(geometry_, n,
                       ShellListOptions{.skin = options_.skin, .smallest_diameter = smallest});
    } else if constexpr (std::is_same_v<Neighbors, CellCrossing>) {
      // Curved and moving flights along z: cells must span the height (cell_crossing.hpp).
      neighbors_.setup(geometry_, n, CellCrossingOptions{.span_height = curved_plate_times});
    } else {
      neighbors_.setup(geometry_, n);
    }
    spheres_.assign(std::size_t(n), Sphere{});
    if constexpr (keeps_sphere_states) states_.assign(std::size_t(n), SphereState{});
    const Matrix3X<double> start_spins =
        Checks::start_spins(*this, setup.angular_velocities, setup.diameters, n);
    large_ = is_large(n);
    last_collision_.assign(std::size_t(n), -std::numeric_limits<double>::infinity());
    events_.assign(std::size_t(n), Event{});
    // Spheres are stored in Z order of their starting positions, so that spheres close in
    // space are close in memory and a prediction's neighbours share cache lines. Outputs are
    // returned in the caller's order.
    user_of_slot_ = detail::z_order(start, geometry_.diameter);
    if constexpr (mixed) {
      sizes_.radii.resize(std::size_t(n));
      sizes_.masses.resize(std::size_t(n));
      for (Index k = 0; k < n; ++k) {
        const Index i = user_of_slot_[std::size_t(k)];
        sizes_.radii[std::size_t(k)] = 0.5 * setup.diameters[i];
        sizes_.masses[std::size_t(k)] = masses[i];
      }
    }
    for (Index k = 0; k < n; ++k) {
      const Index i = user_of_slot_[std::size_t(k)];
      sphere(k).r = start.col(i);
      sphere(k).v = velocities.col(i);
      if constexpr (spins) states_[std::size_t(k)].rim_velocity = start_spins.col(i);
      neighbors_.insert(k, sphere(k).r);
    }
    if constexpr (requires { neighbors_.finish_insertion(); }) neighbors_.finish_insertion();
    Checks::refuse_overlapping_start(*this);
    for (Index i = 0; i < n; ++i) predict(i);
    if constexpr (has_velocity_scale) scale_.squares = squared_speed_sum();
    if constexpr (requires(View view) { forcing_.begin(view); }) {
      View view(*this);
      forcing_.begin(view);
    }
    if constexpr (requires(View view) { dissipation_.begin(view); }) {
      View view(*this);
      dissipation_.begin(view);
    }
    start_measurement();
  }

  /// Archives the whole state (checkpoint/state_archive.hpp), queue, neighbour structure,
  /// random generator and policies included: restore() of it continues the run bit for bit, as
  /// if it had never stopped. Call between events (not from a policy's hook).
  void save(StateWriter& writer) const { writer(*this); }

  /// The engine save() archived. Throws RuntimeError for a state that does not fit this engine
  /// type (checkpoint files check the type before: see checkpoint/checkpoint.hpp).
  [[nodiscard]] static EventDrivenEngine restore(StateReader& reader) {
    EventDrivenEngine engine{Restoring{}};
    engine.visit_state(reader);
    Checks::check_restored(engine);
    return engine;
  }

  /// Restarts the observer's averages, the energy accounts and the probe now (call after
  /// equilibration).
  void start_measurement() {
    if constexpr (Observer::active) {
      Vec3<double> squares = Vec3<double>::Zero();
      for (Index i = 0; i < size(); ++i) {
        const Vec3<double> v = velocity_now(i);
        squares += mass_of(i) * v.cwiseProduct(v);
      }
      observer_.start(time(), squares * (scale() * scale()));
    }
    if constexpr (keeps_energy_accounts) accounts_ = EnergyAccounts{.since = time()};
    if constexpr (probing) {
      probe_.reset();
      probe_mark_ = time();
    }
  }

  /// The energy-input probe, its time brought up to now (what the plates put in through each
  /// plate collision: the sphere's kinetic energy change there, in the scene's mass unit).
  [[nodiscard]] Probe& probe()
    requires probing
  {
    const double now = time();
    probe_.end_step(now - probe_mark_);
    probe_mark_ = now;
    return probe_;
  }

  /// The collision rule, with its parameters.
  [[nodiscard]] const Collision& collision() const { return collision_; }
  /// The plates and the body force.
  [[nodiscard]] const Plates& plates() const { return plates_; }
  [[nodiscard]] const BodyForce& body_force() const { return gravity_; }
  /// The plates' offset z_b now (0 for still plates): the bottom plate's contact height is
  /// z_min + z_b, the lid's z_max + z_b.
  [[nodiscard]] double plate_offset() const {
    if constexpr (plates_move) {
      return plates_.amplitude * std::sin(plate_phase_at(clock_));
    } else {
      return 0.0;
    }
  }

  /// The forcing and dissipation policies, with their state.
  [[nodiscard]] const Forcing& forcing() const { return forcing_; }
  [[nodiscard]] const Dissipation& dissipation() const { return dissipation_; }

  /// The observer, with what it has accumulated.
  [[nodiscard]] Observer& observer() { return observer_; }
  [[nodiscard]] const Observer& observer() const { return observer_; }

  /// Runs until `count` more sphere–sphere collisions have happened (or no event is left).
  void run_collisions(std::int64_t count) {
    const std::int64_t target = counts_.collisions + count;
    while (counts_.collisions < target && step()) {
    }
  }

  /// Runs until simulated time `t` (absolute); spheres are synchronised to `t` afterwards (an
  /// infinite `t` runs until the collision limit, or until no event is left). With
  /// `collision_limit`, stops earlier, at the event where the sphere–sphere collision count
  /// reaches it (the time is then that event's). With `max_events`, stops after that many
  /// events, so that a caller can look at the wall clock, a signal or a stalled clock between
  /// pieces of a long run. Calling again after either stop goes on exactly as one call would
  /// have. Returns false when `max_events` stopped it, true otherwise.
  bool run_until(double t,
                 std::int64_t collision_limit = std::numeric_limits<std::int64_t>::max(),
                 std::int64_t max_events = std::numeric_limits<std::int64_t>::max()) {
    for (std::int64_t done = 0; done < max_events; ++done) {
      if (counts_.collisions >= collision_limit) return true;
      const ScheduledEvent next = queue_.next();
      if (next.particle == no_particle || real_time_of(offset_ + next.time) > t) {
        // Nothing left to happen and no end in time: the clock stays at the last event.
        if (next.particle == no_particle && !std::isfinite(t)) return true;
        // Never beyond the next event, where the rounding of the conversions could put `t`.
        double until = internal_time_of(t) - offset_;
        if (next.particle != no_particle) until = std::min(until, next.time);
        clock_ = std::max(clock_, until);
        return true;
      }
      step();
    }
    return counts_.collisions >= collision_limit;
  }

  /// Takes one event from the queue and carries it out; false when no event is left.
  bool step() {
    const ScheduledEvent next = queue_.next();
    if (next.particle == no_particle) return false;
    clock_ = next.time;
    const Index i = next.particle;
    if constexpr (requires { queue_.likely_following(); }) prefetch_state_of(queue_.likely_following());
    const Event event = events_[std::size_t(i)];
    switch (event.kind) {
      case EventKind::collision: {
        const Index j = event.partner;
        if (sphere(j).counter != event.partner_counter) {
          ++counts_.stale;
          predict(i);
        } else {
          collide(i, j);
        }
        break;
      }
      case EventKind::plate:
        hit_plate(i, event.partner);
        break;
      case EventKind::cell_exit:
        cross_cell(i, event.partner);
        break;
      case EventKind::none:
        queue_.cancel(i);
        break;
    }
    if (++events_since_rebase_ >= options_.rebase_interval) rebase_clock();
    if (large_) prefetch_neighbours_of(queue_.next().particle);
#ifndef NDEBUG
    // Debug builds check the whole state now and then: O(N) every 16 N events keeps the cost
    // per event bounded while catching a broken invariant soon after it breaks.
    if (++events_since_check_ >= 16 * std::max<Index>(size(), 64)) {
      events_since_check_ = 0;
      check_invariants();
    }
#endif
    return true;
  }

  /// Simulated time since the start.
  [[nodiscard]] double time() const { return real_time_of(offset_ + clock_); }
  [[nodiscard]] Index size() const { return Index(spheres_.size()); }
  [[nodiscard]] const EventCounts& counts() const { return counts_; }
  [[nodiscard]] const G& geometry() const { return geometry_; }

  /// Positions at the current time, folded into the box, in the order they were given.
  [[nodiscard]] Matrix3X<double> positions() const {
    Matrix3X<double> p(3, size());
    for (Index k = 0; k < size(); ++k) p.col(user_of_slot_[std::size_t(k)]) = geometry_.wrap(position_now(k));
    return p;
  }
  /// The collision rule's state of each sphere, in the order they were given (rules with a
  /// `sphere_state` only).
  [[nodiscard]] std::vector<SphereState> sphere_states() const
    requires keeps_sphere_states
  {
    std::vector<SphereState> states(spheres_.size());
    for (std::size_t k = 0; k < states.size(); ++k) states[std::size_t(user_of_slot_[k])] = states_[k];
    return states;
  }
  /// Angular velocities ω (1/time; current: spins change only at collisions), in the order
  /// the spheres were given (rules that spin only).
  [[nodiscard]] Matrix3X<double> angular_velocities() const
    requires spins
  {
    Matrix3X<double> w(3, size());
    for (Index k = 0; k < size(); ++k) {
      w.col(user_of_slot_[std::size_t(k)]) = states_[std::size_t(k)].rim_velocity / radius_of(k);
    }
    return w;
  }
  /// Σ I |ω|²/2: the spheres' rotational energy (0 when the rule does not spin).
  [[nodiscard]] double rotational_energy() const {
    double sum = 0;
    for (Index k = 0; k < size(); ++k) sum += rotational_energy_of(k);
    return sum;
  }
  /// Velocities (current: velocities change only at events), in the order they were given.
  [[nodiscard]] Matrix3X<double> velocities() const {
    Matrix3X<double> v(3, size());
    for (Index k = 0; k < size(); ++k) v.col(user_of_slot_[std::size_t(k)]) = velocity_now(k) * scale();
    return v;
  }

  /// Each sphere's diameter and mass, in the order they were given (the geometry's diameter
  /// and 1 for spheres all alike).
  [[nodiscard]] ArrayX<double> diameters() const {
    ArrayX<double> d(size());
    for (Index k = 0; k < size(); ++k) d[user_of_slot_[std::size_t(k)]] = 2 * radius_of(k);
    return d;
  }
  [[nodiscard]] ArrayX<double> masses() const {
    ArrayX<double> m(size());
    for (Index k = 0; k < size(); ++k) m[user_of_slot_[std::size_t(k)]] = mass_of(k);
    return m;
  }

  /// Σ m |v|²/2, summed afresh: O(N). Translation only: see rotational_energy().
  [[nodiscard]] double kinetic_energy() const { return 0.5 * scale() * scale() * squared_speed_sum(); }
  /// Σ m v.
  [[nodiscard]] Vec3<double> momentum() const {
    Vec3<double> sum = Vec3<double>::Zero();
    for (Index i = 0; i < size(); ++i) sum += mass_of(i) * velocity_now(i);
    return sum * scale();
  }
  /// Σ m g z: the gravitational energy, 0 without gravity. Heights are the centres' z above
  /// the slab's bottom face at rest.
  [[nodiscard]] double potential_energy() const {
    if constexpr (has_gravity) {
      double sum = 0;
      for (Index i = 0; i < size(); ++i) sum += mass_of(i) * position_now(i).z();
      return gravity_.acceleration * sum;
    } else {
      return 0.0;
    }
  }

  /// Energy put in and taken out since the last start_measurement() (EventDrivenEnergyAccounts;
  /// zero unless keeps_energy_accounts).
  using EnergyAccounts = EventDrivenEnergyAccounts;
  [[nodiscard]] EnergyAccounts energy_accounts() const {
    if constexpr (keeps_energy_accounts) {
      return accounts_;
    } else {
      return {};
    }
  }

  /// The global velocity scale: stored velocities times this are the real ones (1 unless the
  /// dissipation policy rescales velocities).
  [[nodiscard]] double scale() const {
    if constexpr (has_velocity_scale) {
      return scale_.factor;
    } else {
      return 1.0;
    }
  }

  /// Largest overlap (σ_i + σ_j)/2 − |r_ij| over all pairs now (0 if none), in length units: hard spheres
  /// overlap only by rounding, so this checks the state, O(N).
  [[nodiscard]] double largest_overlap() const { return Checks::largest_overlap(*this); }

  /// Checks the engine's own bookkeeping: every sphere inside the walls (to `tolerance`) and
  /// in the cell its position says, no overlap beyond `tolerance`, every sphere scheduled no
  /// earlier than now. Throws RuntimeError naming the first violation. O(N); for tests and
  /// debug builds.
  void check_invariants(double tolerance = 1e-9) const {
    Checks::check_invariants(*this, tolerance);
  }

 private:
  using EventKind = detail::EventKind;
  using Sphere = detail::FlightRecord;
  using Event = detail::EventRecord;
  using Predictions = detail::EventDrivenPredictions<EventDrivenEngine>;
  using Impacts = detail::EventDrivenImpacts<EventDrivenEngine>;
  using Clock = detail::EventDrivenClock<EventDrivenEngine>;
  using Checks = detail::EventDrivenChecks<EventDrivenEngine>;
  /// The engine's view for forcing and dissipation policies (a KickContext).
  using View = detail::EventDrivenView<EventDrivenEngine>;
  friend Predictions;
  friend Impacts;
  friend Clock;
  friend Checks;
  friend View;

  struct Restoring {};
  explicit EventDrivenEngine(Restoring) : queue_(0) {}

 public:
  /// What save() and restore() archive, in order. Scratch space (the prediction batch) and the
  /// spheres of an event under way (none between events) are left out.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(geometry_, collision_, options_, forcing_, dissipation_, observer_, random_, queue_,
            spheres_, user_of_slot_, last_collision_, events_, neighbors_, scale_, accounts_,
            clock_, offset_, large_, events_since_rebase_, events_since_check_, counts_,
            plates_, gravity_, probe_, phase_base_, probe_mark_, states_, sizes_);
  }

 private:
  [[nodiscard]] Sphere& sphere(Index i) { return spheres_[std::size_t(i)]; }
  // The collision rule's state of the sphere in slot i (one shared empty object when the rule
  // keeps none).
  [[nodiscard]] SphereState& state_of(Index i) {
    if constexpr (keeps_sphere_states) {
      return states_[std::size_t(i)];
    } else {
      (void)i;
      return no_state_;
    }
  }
  [[nodiscard]] const Sphere& sphere(Index i) const { return spheres_[std::size_t(i)]; }
  // Rotational energy of the sphere in slot i (0 when the rule does not spin).
  [[nodiscard]] double rotational_energy_of(Index i) const {
    if constexpr (spins) {
      return mass_of(i) * collision_.rotational_energy(states_[std::size_t(i)]);
    } else {
      (void)i;
      return 0.0;
    }
  }

  // The radius and mass of the sphere in slot i: constants for spheres all alike.
  [[nodiscard]] double radius_of(Index i) const {
    if constexpr (mixed) {
      return sizes_.radii[std::size_t(i)];
    } else {
      (void)i;
      return 0.5 * geometry_.diameter;
    }
  }
  [[nodiscard]] double mass_of(Index i) const {
    if constexpr (mixed) {
      return sizes_.masses[std::size_t(i)];
    } else {
      (void)i;
      return 1.0;
    }
  }
  // The lowest and the highest height of the centre of the sphere in slot i between still
  // plates: z_min and z_max of the geometry, moved towards the plates by how much smaller than
  // the geometry's diameter the sphere is.
  [[nodiscard]] double floor_of(Index i) const
    requires PlateGeometry<G>
  {
    if constexpr (mixed) {
      return geometry_.z_min() - (0.5 * geometry_.diameter - radius_of(i));
    } else {
      (void)i;
      return geometry_.z_min();
    }
  }
  [[nodiscard]] double ceiling_of(Index i) const
    requires PlateGeometry<G>
  {
    if constexpr (mixed) {
      return geometry_.z_max() + (0.5 * geometry_.diameter - radius_of(i));
    } else {
      (void)i;
      return geometry_.z_max();
    }
  }

  // Where sphere i is now, and how fast it moves: its stored state is at its own local time.
  [[nodiscard]] Vec3<double> position_now(Index i) const {
    const Sphere& s = sphere(i);
    const double dt = clock_ - s.time;
    Vec3<double> r = s.r + s.v * dt;
    if constexpr (has_gravity) r.z() -= 0.5 * gravity_.acceleration * dt * dt;
    return r;
  }
  [[nodiscard]] Vec3<double> velocity_now(Index i) const {
    const Sphere& s = sphere(i);
    if constexpr (has_gravity) {
      Vec3<double> v = s.v;
      v.z() -= gravity_.acceleration * (clock_ - s.time);
      return v;
    } else {
      return s.v;
    }
  }
  void bring_to_now(Index i) {
    Sphere& s = sphere(i);
    const double dt = clock_ - s.time;
    s.r += s.v * dt;
    if constexpr (has_gravity) {
      s.r.z() -= 0.5 * gravity_.acceleration * dt * dt;
      s.v.z() -= gravity_.acceleration * dt;
    }
    s.time = clock_;
  }

  // The plates' phase 2πν t at internal clock `clock` (since the last rebase).
  [[nodiscard]] double plate_phase_at(double clock) const
    requires plates_move
  {
    return phase_base_ + plates_.angular_frequency() * clock;
  }

  // In a large system the next event's sphere is anywhere in memory, its state and its
  // neighbours' cold. Two hints hide part of that: at the start of an event, the sphere whose
  // event probably follows (its state and list, fetched while this event is carried out); at
  // the end, the neighbours of the sphere whose event is next, all requested at once rather
  // than one by one as its prediction reaches them (docs/notes/performance-log.md, "Memory
  // layout and prefetching at large N").
  void prefetch_state_of(Index i) const {
    if (i == no_particle) return;
    detail::prefetch(&spheres_[std::size_t(i)]);
    detail::prefetch(&events_[std::size_t(i)]);
    if constexpr (requires { neighbors_.prefetch(i); }) neighbors_.prefetch(i);
  }
  // In a small system everything stays in cache and the extra pass would be pure cost.
  [[nodiscard]] static bool is_large(Index n) { return n * Index(sizeof(Sphere)) > (Index(1) << 19); }
  void prefetch_neighbours_of(Index i) const {
    if (i == no_particle) return;
    neighbors_.for_each_candidate(i, [this](std::int32_t j, const Vec3<double>&) {
      detail::prefetch(&spheres_[std::size_t(j)]);
    });
  }

  // What the engine's parts do (engine/detail/event_driven_*.hpp), called as the engine's own.
  void predict(Index i) { Predictions::predict(*this, i); }
  void predict_pair(Index i, Index j) { Predictions::predict_pair(*this, i, j); }
  void collide(Index i, Index j) { Impacts::collide(*this, i, j); }
  void hit_plate(Index i, int plate) { Impacts::hit_plate(*this, i, plate); }
  void kick(Index i, const Vec3<double>& dv_real) { Impacts::kick(*this, i, dv_real); }
  void scale_all(double factor)
    requires has_velocity_scale
  {
    Clock::scale_all(*this, factor);
  }
  void rebase_clock() { Clock::rebase_clock(*this); }

  // Did sphere i collide less than tc_duration ago? (The TC model; last_collision_ is in
  // internal time, which runs `scale()` times faster than real time.)
  [[nodiscard]] bool within_tc(Index i) const {
    return options_.tc_duration > 0 &&
           clock_ - last_collision_[std::size_t(i)] < options_.tc_duration * scale();
  }

  void cross_cell(Index i, int code) {
    bring_to_now(i);
    sphere(i).r += neighbors_.exit(i, code, sphere(i).r,
                                   [this](Index j) { return position_now(j); });
    ++counts_.cell_crossings;
    predict(i);
  }

  // Σ m |v|² in stored units.
  [[nodiscard]] double squared_speed_sum() const {
    double sum = 0;
    for (Index i = 0; i < size(); ++i) sum += mass_of(i) * velocity_now(i).squaredNorm();
    return sum;
  }
  // Real time of internal absolute time τ, and back (identity without a velocity scale).
  [[nodiscard]] double real_time_of(double internal) const {
    if constexpr (has_velocity_scale) {
      return scale_.real_time_of(internal);
    } else {
      return internal;
    }
  }
  [[nodiscard]] double internal_time_of(double real) const {
    if constexpr (has_velocity_scale) {
      return scale_.internal_time_of(real);
    } else {
      return real;
    }
  }

  G geometry_;
  Collision collision_;
  EventDrivenOptions options_;
  GRANLAYER_NO_UNIQUE_ADDRESS Forcing forcing_;
  GRANLAYER_NO_UNIQUE_ADDRESS Dissipation dissipation_;
  GRANLAYER_NO_UNIQUE_ADDRESS Plates plates_;
  GRANLAYER_NO_UNIQUE_ADDRESS BodyForce gravity_;
  GRANLAYER_NO_UNIQUE_ADDRESS Probe probe_;
  GRANLAYER_NO_UNIQUE_ADDRESS Observer observer_;
  Random random_;
  Queue queue_;

  std::vector<Sphere> spheres_;     // in storage order (Z order of the start)
  std::vector<Index> user_of_slot_;  // storage slot → the caller's sphere index
  std::vector<double> last_collision_;
  std::vector<Event> events_;
  struct NoStates {
    template <class Archive>
    void visit_state(Archive&) {}
  };
  // The collision rule's per-sphere state, in storage order (keeps_sphere_states only).
  GRANLAYER_NO_UNIQUE_ADDRESS
  std::conditional_t<keeps_sphere_states, std::vector<SphereState>, NoStates> states_;
  GRANLAYER_NO_UNIQUE_ADDRESS NoSphereState no_state_;
  // Each sphere's radius and mass, in storage order (mixed only).
  GRANLAYER_NO_UNIQUE_ADDRESS
  std::conditional_t<mixed, detail::PerSphereSizes, detail::NoSphereSizes> sizes_;

  Neighbors neighbors_;
  ContactBatch batch_, second_batch_;  // scratch of predictions

  // The global velocity scale (has_velocity_scale only).
  struct NoVelocityScale {};
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<has_velocity_scale, detail::VelocityScale, NoVelocityScale> scale_;
  struct NoEnergyAccounts {};
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<keeps_energy_accounts, EnergyAccounts, NoEnergyAccounts> accounts_;

  double clock_ = 0;   // internal time since the last rebase
  double offset_ = 0;  // time of the last rebase
  struct NoPhase {};
  // The plates' phase at the last rebase, in [−π, π] (moving plates only).
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<plates_move, double, NoPhase> phase_base_{};
  struct NoProbeMark {};
  // Simulated time the probe has been told of (probe() brings it up to now).
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<probing, double, NoProbeMark> probe_mark_{};
  bool large_ = false;  // is_large(size()): worth prefetching neighbours
  std::int64_t events_since_rebase_ = 0;
  std::int64_t events_since_check_ = 0;  // debug builds only
  EventCounts counts_;
  // Spheres of the event being carried out, predicted at its end: kicks to them skip it.
  std::array<Index, 2> deferred_{no_particle, no_particle};
};

}  // namespace granlayer

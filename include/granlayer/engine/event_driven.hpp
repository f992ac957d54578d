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
///    rule marked elastic, which bounds the collision rate of a collapsing cluster (against a
///    plate too).
///
/// Gravity and vibrated plates (the `body_force` and `plates` policies, as in the soft-sphere
/// engine). Under gravity every flight is a parabola; two spheres share the acceleration, so
/// their relative motion stays straight and pair collision times stay those of free flight.
/// A sphere meets a plate, still or moving as A sin(2πνt), at the earliest root of a
/// transcendental gap function (plate_contact_time.hpp); the rule sees the sphere's velocity in
/// the plate's frame. The plate's phase is kept reduced to [−π, π] at every rebase, so a long run
/// loses no digits of it.
///  - resting rule: a sphere the plate would carry along (its rebound slower than the plate's
///    push can sustain) could collide ever more often and stall the clock, as a bouncing ball
///    does. It is instead sent off at the speed that makes its hop last `tc_duration` under the
///    acceleration pressing it on the plate, |a| tc / 2, so a resting sphere costs one event per
///    tc. The energy this adds is counted apart (EnergyAccounts::lifted, EventCounts::lifted);
///    it is of order (g tc)² per event. Scenes with gravity or moving plates need tc > 0.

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

namespace granlayer {

/// Smooth hard spheres of unit mass in `G` (Slab or PeriodicBox, double precision), composed
/// from `Policies` (see HardSpherePolicies): the neighbour scheme, forcing, dissipation, an
/// observer told of every velocity change (CollisionalPressure; NoObserver costs nothing) and
/// the event queue.
template <Geometry G, class Policies = HardSpherePolicies>
  requires std::same_as<typename G::scalar_type, double>
class EventDrivenEngine {
 public:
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
  static_assert(ImpulsiveCollision<Collision> &&
                    std::same_as<typename Collision::scalar_type, double>,
                "EventDrivenEngine: the collision policy must be an ImpulsiveCollision in double "
                "precision (collision/concepts.hpp)");
  static constexpr bool keeps_sphere_states = !std::is_same_v<SphereState, NoSphereState>;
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
    if constexpr (curved_plate_times) {
      require_in_range("tc_duration", options_.tc_duration, std::numeric_limits<double>::min(),
                       std::numeric_limits<double>::max(),
                       "(0, inf) with gravity or moving plates (the resting rule's hop)");
    } else {
      require_in_range("tc_duration", options_.tc_duration, 0.0,
                       std::numeric_limits<double>::max(), "[0, inf)");
    }
    require_in_range<std::int64_t>("rebase_interval", options_.rebase_interval, 1,
                                   std::numeric_limits<std::int64_t>::max(), "[1, 2^63)");
    if (velocities.cols() != positions.cols()) {
      throw ParameterError("velocities", "granlayer: 'velocities' has " +
                                             std::to_string(velocities.cols()) +
                                             " columns; it must have one per sphere (" +
                                             std::to_string(positions.cols()) + ")");
    }
    const Index n = positions.cols();
    if constexpr (std::is_same_v<Neighbors, ShellLists>) {
      neighbors_.setup(geometry_, n, ShellListOptions{.skin = options_.skin});
    } else if constexpr (std::is_same_v<Neighbors, CellCrossing>) {
      // Curved and moving flights along z: cells must span the height (cell_crossing.hpp).
      neighbors_.setup(geometry_, n, CellCrossingOptions{.span_height = curved_plate_times});
    } else {
      neighbors_.setup(geometry_, n);
    }
    spheres_.assign(std::size_t(n), Sphere{});
    if constexpr (keeps_sphere_states) states_.assign(std::size_t(n), SphereState{});
    large_ = is_large(n);
    last_collision_.assign(std::size_t(n), -std::numeric_limits<double>::infinity());
    events_.assign(std::size_t(n), Event{});
    Matrix3X<double> start(3, n);
    for (Index i = 0; i < n; ++i) {
      start.col(i) = geometry_.wrap(positions.col(i).eval());
      if (!geometry_.contains_center(start.col(i)) || !start.col(i).allFinite() ||
          !velocities.col(i).allFinite()) {
        throw ParameterError("positions", "granlayer: sphere " + std::to_string(i) +
                                              " starts outside the box or with a non-finite "
                                              "position or velocity");
      }
    }
    // Spheres are stored in Z order of their starting positions, so that spheres close in
    // space are close in memory and a prediction's neighbours share cache lines. Outputs are
    // returned in the caller's order.
    user_of_slot_ = spatial_order(start);
    for (Index k = 0; k < n; ++k) {
      const Index i = user_of_slot_[std::size_t(k)];
      sphere(k).r = start.col(i);
      sphere(k).v = velocities.col(i);
      neighbors_.insert(k, sphere(k).r);
    }
    if constexpr (requires { neighbors_.finish_insertion(); }) neighbors_.finish_insertion();
    // Overlapping spheres have no hard-sphere dynamics: refuse them rather than run garbage.
    const double overlap = largest_overlap();
    if (overlap > 1e-9 * geometry_.diameter) {
      throw ParameterError("positions", "granlayer: the starting positions overlap by " +
                                            detail::format_value(overlap) +
                                            " diameters; allowed: at most 1e-9");
    }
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
  void save(StateWriter& writer) const { const_cast<EventDrivenEngine&>(*this).visit_state(writer); }

  /// The engine save() archived. Throws RuntimeError for a state that does not fit this engine
  /// type (checkpoint files check the type before: see checkpoint/checkpoint.hpp).
  [[nodiscard]] static EventDrivenEngine restore(StateReader& reader) {
    EventDrivenEngine engine{Restoring{}};
    engine.visit_state(reader);
    engine.check_restored();
    return engine;
  }

  /// Restarts the observer's averages, the energy accounts and the probe now (call after
  /// equilibration).
  void start_measurement() {
    if constexpr (Observer::active) {
      Vec3<double> squares = Vec3<double>::Zero();
      for (Index i = 0; i < size(); ++i) {
        const Vec3<double> v = velocity_now(i);
        squares += v.cwiseProduct(v);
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
  /// plate collision: the sphere's kinetic energy change there, unit mass).
  [[nodiscard]] Probe& probe()
    requires probing
  {
    const double now = time();
    probe_.end_step(now - probe_mark_);
    probe_mark_ = now;
    return probe_;
  }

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

  /// Runs until simulated time `t` (absolute); spheres are synchronised to `t` afterwards. With
  /// `collision_limit`, stops earlier, at the event where the sphere–sphere collision count
  /// reaches it (the time is then that event's): calling again goes on exactly as one call
  /// would have.
  void run_until(double t,
                 std::int64_t collision_limit = std::numeric_limits<std::int64_t>::max()) {
    while (true) {
      if (counts_.collisions >= collision_limit) return;
      const ScheduledEvent next = queue_.next();
      if (next.particle == no_particle || real_time_of(offset_ + next.time) > t) {
        // Never beyond the next event, where the rounding of the conversions could put `t`.
        double until = internal_time_of(t) - offset_;
        if (next.particle != no_particle) until = std::min(until, next.time);
        clock_ = std::max(clock_, until);
        return;
      }
      step();
    }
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
  /// Velocities (current: velocities change only at events), in the order they were given.
  [[nodiscard]] Matrix3X<double> velocities() const {
    Matrix3X<double> v(3, size());
    for (Index k = 0; k < size(); ++k) v.col(user_of_slot_[std::size_t(k)]) = velocity_now(k) * scale();
    return v;
  }

  /// Σ |v|²/2 (unit mass), summed afresh: O(N).
  [[nodiscard]] double kinetic_energy() const { return 0.5 * scale() * scale() * squared_speed_sum(); }
  /// Σ v (unit mass).
  [[nodiscard]] Vec3<double> momentum() const {
    Vec3<double> sum = Vec3<double>::Zero();
    for (Index i = 0; i < size(); ++i) sum += velocity_now(i);
    return sum * scale();
  }
  /// Σ g z (unit mass): the gravitational energy, 0 without gravity. Heights are the centres'
  /// z above the slab's bottom face at rest.
  [[nodiscard]] double potential_energy() const {
    if constexpr (has_gravity) {
      double sum = 0;
      for (Index i = 0; i < size(); ++i) sum += position_now(i).z();
      return gravity_.acceleration * sum;
    } else {
      return 0.0;
    }
  }

  /// Energy put in by the forcing and taken out by dissipation (inelastic collisions or the
  /// sink) since the last start_measurement(), unit mass. Kept only when the scene has a
  /// forcing, moving plates or gravity (keeps_energy_accounts); zero otherwise. The budget:
  /// change of kinetic + potential energy = injected − dissipated + lifted.
  struct EnergyAccounts {
    double injected = 0;    ///< by the forcing's kicks and the moving plates' work
    double dissipated = 0;  ///< by inelastic collisions (plate ones in the plate's frame)
    double lifted = 0;      ///< by the resting rule (see the file comment)
    double since = 0;       ///< simulated time the accounts started
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(injected, dissipated, lifted, since);
    }
  };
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

  /// Largest overlap σ − |r_ij| over all pairs now (0 if none), in length units: hard spheres
  /// overlap only by rounding, so this checks the state, O(N).
  [[nodiscard]] double largest_overlap() const {
    const Matrix3X<double> p = positions();
    CellGrid<double> grid(geometry_, geometry_.diameter);
    grid.rebuild(p);
    double worst = 0;
    for_each_pair_within(grid, geometry_, p, geometry_.diameter,
                         [&](Index, Index, const Vec3<double>&, double r2) {
                           worst = std::max(worst, geometry_.diameter - std::sqrt(r2));
                         });
    return worst;
  }

  /// Checks the engine's own bookkeeping: every sphere inside the walls (to `tolerance`) and
  /// in the cell its position says, no overlap beyond `tolerance`, every sphere scheduled no
  /// earlier than now. Throws RuntimeError naming the first violation. O(N); for tests and
  /// debug builds.
  void check_invariants(double tolerance = 1e-9) const {
    for (Index i = 0; i < size(); ++i) {
      const Vec3<double> p = position_now(i);
      if constexpr (PlateGeometry<G>) {
        const double offset = plate_offset();
        if (p.z() < geometry_.z_min() + offset - tolerance ||
            p.z() > geometry_.z_max() + offset + tolerance) {
          fail("sphere " + std::to_string(user_of_slot_[std::size_t(i)]) + " is outside the plates");
        }
      }
      neighbors_.check(i, p, tolerance);
      if (queue_.time_of(i) < clock_) {
        fail("sphere " + std::to_string(user_of_slot_[std::size_t(i)]) + " has an event in the past");
      }
    }
    const double overlap = largest_overlap();
    if (overlap > tolerance) fail("spheres overlap by " + detail::format_value(overlap));
  }

 private:
  enum class EventKind : std::uint8_t { none, collision, plate, cell_exit };

  // Everything a prediction reads of a neighbour, in one 64-byte cache line.
  struct alignas(64) Sphere {
    Vec3<double> r = Vec3<double>::Zero();  // position at `time`
    double time = 0;                        // the sphere's local time (since the last rebase)
    Vec3<double> v = Vec3<double>::Zero();
    std::uint32_t counter = 0;              // bumped at every velocity change
    std::int32_t last_partner = -1;         // last collision partner, -1 after any other change
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(r, time, v, counter, last_partner);
    }
  };
  static_assert(sizeof(Sphere) == 64);
  struct Event {
    EventKind kind = EventKind::none;
    std::int32_t partner = -1;          // collision: the other sphere; plate: 0/1; cell: direction code
    std::uint32_t partner_counter = 0;  // collision: partner's counter when predicted
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(kind, partner, partner_counter);
    }
  };

  /// The engine's view for forcing and dissipation policies (KickContext). Sphere indices are
  /// the engine's storage slots; velocities and kicks are in real units.
  class View {
   public:
    using scalar_type = double;
    explicit View(EventDrivenEngine& engine) : engine_(engine) {}
    [[nodiscard]] Index size() const { return engine_.size(); }
    [[nodiscard]] Vec3<double> velocity(Index i) const { return engine_.velocity_now(i) * engine_.scale(); }
    /// v_i += dv; only i's events are re-predicted.
    void kick(Index i, const Vec3<double>& dv) { engine_.kick(i, dv); }
    Random& random() { return engine_.random_; }
    /// Calls f(j) for each of sphere i's neighbour candidates (the neighbour scheme's: the
    /// spheres of the adjacent cells, or of i's shell list).
    template <class F>
    void for_each_neighbour(Index i, F&& f) const {
      engine_.neighbors_.for_each_candidate(i, [&](std::int32_t j, const Vec3<double>&) { f(Index{j}); });
    }
    /// Σ |v|²/2: O(1) with a velocity scale (a running sum), O(N) otherwise.
    [[nodiscard]] double kinetic_energy() const {
      if constexpr (has_velocity_scale) {
        return 0.5 * engine_.scale_.factor * engine_.scale_.factor * engine_.scale_.squares;
      } else {
        return engine_.kinetic_energy();
      }
    }
    /// Every velocity times `factor` (> 0), in O(1): the scale changes, every predicted event
    /// stays valid in the engine's internal time. Needs a rescaling dissipation policy.
    void scale_velocities(double factor)
      requires has_velocity_scale
    {
      engine_.scale_all(factor);
    }

   private:
    EventDrivenEngine& engine_;
  };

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
            plates_, gravity_, probe_, phase_base_, probe_mark_, states_);
  }

 private:
  // The sizes a restored state must agree on, and the slot map a permutation: a checksum-valid
  // file of another program version could still break these.
  void check_restored() const {
    const std::size_t n = spheres_.size();
    std::vector<bool> seen(n, false);
    bool fits = user_of_slot_.size() == n && last_collision_.size() == n && events_.size() == n;
    if constexpr (keeps_sphere_states) fits = fits && states_.size() == n;
    for (std::size_t k = 0; fits && k < n; ++k) {
      const Index i = user_of_slot_[k];
      fits = i >= 0 && std::size_t(i) < n && !seen[std::size_t(i)];
      if (fits) seen[std::size_t(i)] = true;
    }
    if (!fits) fail("the restored state's arrays do not agree with each other");
    geometry_.validate();
    collision_.validate();
  }

  [[noreturn]] static void fail(const std::string& what) {
    throw RuntimeError("granlayer: event-driven engine invariant violated: " + what);
  }

  // Sphere indices in Z (Morton) order of their positions (inside the box) on a grid of one
  // diameter.
  [[nodiscard]] std::vector<Index> spatial_order(const Matrix3X<double>& positions) const {
    auto spread = [](std::uint64_t x) {  // 21 bits → every third bit
      x &= 0x1fffff;
      x = (x | x << 32) & 0x1f00000000ffffULL;
      x = (x | x << 16) & 0x1f0000ff0000ffULL;
      x = (x | x << 8) & 0x100f00f00f00f00fULL;
      x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
      x = (x | x << 2) & 0x1249249249249249ULL;
      return x;
    };
    const Index n = positions.cols();
    std::vector<std::uint64_t> key(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      const Vec3<double> p = positions.col(i) / geometry_.diameter;
      key[std::size_t(i)] = spread(std::uint64_t(p.x())) | spread(std::uint64_t(p.y())) << 1 |
                            spread(std::uint64_t(p.z())) << 2;
    }
    std::vector<Index> order(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) order[std::size_t(i)] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](Index a, Index b) { return key[std::size_t(a)] < key[std::size_t(b)]; });
    return order;
  }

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

  // A prediction between gathering its candidates and scheduling its event.
  struct Prediction {
    Index sphere;
    Vec3<double> r, v;  // the sphere's position (now) and velocity
    double best;        // the earliest event found so far, from now
    Event event;
    std::int32_t partner;  // the candidate behind `best`, once the batch is emptied
  };

  // Finds sphere i's earliest event from now and schedules it. i must be at the current time.
  void predict(Index i) {
    Prediction p = gather_candidates(i, batch_);
    batch_.take_earliest(geometry_.diameter, p.best, p.partner);
    schedule_prediction(p);
  }

  // Both spheres of a collision: the two batches' roots are independent, so the processor
  // overlaps their latencies when they are taken one after the other.
  void predict_pair(Index i, Index j) {
    Prediction p = gather_candidates(i, batch_);
    Prediction q = gather_candidates(j, second_batch_);
    batch_.take_earliest(geometry_.diameter, p.best, p.partner);
    second_batch_.take_earliest(geometry_.diameter, q.best, q.partner);
    schedule_prediction(p);
    schedule_prediction(q);
  }

  // The first half of a prediction: still-plate times, and i's candidates into `batch` (a
  // full batch is emptied into the result on the way).
  Prediction gather_candidates(Index i, ContactBatch& batch) {
    bring_to_now(i);
    Prediction p{i, sphere(i).r, sphere(i).v, free_flight::never, Event{}, -1};
    const Vec3<double>& ri = p.r;
    const Vec3<double>& vi = p.v;
    if constexpr (PlateGeometry<G> && !curved_plate_times) {
      int plate = -1;
      const double t = free_flight::plate_collision_time(ri.z(), vi.z(), geometry_.z_min(),
                                                         geometry_.z_max(), plate);
      if (t < p.best) {
        p.best = t;
        p.event = {EventKind::plate, plate, 0};
      }
    }
    const double contact = geometry_.diameter;
    const double touching2 = contact * contact * (1 + 2e-9);  // within 1e-9 σ of contact
    const std::int32_t excluded = sphere(i).last_partner;
    neighbors_.for_each_candidate(i, [&](std::int32_t j, const Vec3<double>& shift) {
      const Sphere& other = spheres_[std::size_t(j)];
      const double dt = clock_ - other.time;
      Vec3<double> rj = other.r + other.v * dt + shift;
      Vec3<double> vj = other.v;
      if constexpr (has_gravity) {
        rj.z() -= 0.5 * gravity_.acceleration * dt * dt;
        vj.z() -= gravity_.acceleration * dt;
      }
      // The last partner, if it has not changed course either and still touches i, is entered
      // at rest relative to i: such a pair never collides (see the file comment).
      const Vec3<double> rij = ri - rj;
      const bool skip = j == excluded && other.last_partner == std::int32_t(i) &&
                        rij.squaredNorm() < touching2;
      batch.add(j, rij, skip ? Vec3<double>::Zero().eval() : (vi - vj).eval());
      if (batch.full()) batch.take_earliest(contact, p.best, p.partner);
    });
    return p;
  }

  // The second half: the region exit and moving-plate times, then the event into the queue.
  void schedule_prediction(Prediction& p) {
    const Index i = p.sphere;
    double& best = p.best;
    Event& event = p.event;
    if (p.partner >= 0) event = {EventKind::collision, p.partner, sphere(p.partner).counter};
    {
      // After the candidates, so that a region exit later than their earliest contact need
      // not be timed exactly (a shell exit's root is then skipped).
      int code = 0;
      const double t = neighbors_.exit_time(i, p.r, p.v, code, best);
      if (t < best) {
        best = t;
        event = {EventKind::cell_exit, code, 0};
      }
    }
    if constexpr (curved_plate_times) {
      // Last, so that the root search can stop at the earliest other event.
      int plate = -1;
      const double t = curved_plate_time(p.r.z(), p.v.z(), best, plate);
      if (t < best) {
        best = t;
        event = {EventKind::plate, plate, 0};
      }
    }
    events_[std::size_t(i)] = event;
    if (event.kind == EventKind::none) {
      queue_.cancel(i);
    } else {
      queue_.schedule(i, clock_ + best);
    }
  }

  void collide(Index i, Index j) {
    // j's list is needed once i's prediction is done: ask for it now.
    if constexpr (requires { neighbors_.prefetch(j); }) neighbors_.prefetch(j);
    bring_to_now(i);
    bring_to_now(j);
    // The image of j next to i: the pair is in contact and the box is at least three
    // diameters, so the minimum image is the right one.
    Sphere& a = sphere(i);
    Sphere& b = sphere(j);
    const Vec3<double> rij = geometry_.minimum_image((a.r - b.r).eval());
    const Vec3<double> n = rij.normalized();
    const Vec3<double> vij = a.v - b.v;
    const bool tc_elastic = within_tc(i) || within_tc(j);
    if (tc_elastic) ++counts_.elastic_by_tc;
    const double f = scale();
    const PairChange<double> change = collision_.pair(PairImpact<double, SphereState>{
        .normal = n,
        .velocity = vij,
        .normal_speed = n.dot(vij),
        .velocity_scale = f,
        .first = user_of_slot_[std::size_t(i)],
        .second = user_of_slot_[std::size_t(j)],
        .elastic = Dissipation::elastic_collisions || tc_elastic,
        .first_state = state_of(i),
        .second_state = state_of(j)});
    if constexpr (Observer::active) {
      const double now = time();
      observer_.velocity_changed(now, a.v * f, (a.v + change.first) * f);
      observer_.velocity_changed(now, b.v * f, (b.v + change.second) * f);
      observer_.pair_collided(rij, change.first * f);
    }
    if constexpr (keeps_energy_accounts) accounts_.dissipated += f * f * change.lost;
    a.v += change.first;
    b.v += change.second;
    ++a.counter;
    ++b.counter;
    a.last_partner = std::int32_t(j);
    b.last_partner = std::int32_t(i);
    last_collision_[std::size_t(i)] = clock_;
    last_collision_[std::size_t(j)] = clock_;
    ++counts_.collisions;
    if constexpr (!std::is_same_v<Forcing, NoForcing>) {
      // i and j are predicted below in any case: a kick to them need not predict them first.
      deferred_ = {i, j};
      View view(*this);
      forcing_.after_pair_collision(view, i, j);
      dissipation_.after_energy_input(view);
      deferred_ = {no_particle, no_particle};
    }
    predict_pair(i, j);
  }

  // The earliest plate contact of a sphere at height z moving at vz now, before `horizon`, or
  // `never`; `plate` is set to 0 (bottom) or 1 (lid).
  [[nodiscard]] double curved_plate_time(double z, double vz, double horizon, int& plate) const
    requires curved_plate_times
  {
    plate_contact::GapFunction bottom, lid;
    double g = 0;
    if constexpr (has_gravity) g = gravity_.acceleration;
    double offset = 0, sin_phase = 0, cos_phase = 1;
    if constexpr (plates_move) {
      const double phase = plate_phase_at(clock_);
      sin_phase = std::sin(phase);
      cos_phase = std::cos(phase);
      offset = plates_.amplitude * sin_phase;
      bottom.q = -plates_.amplitude;
      lid.q = plates_.amplitude;
      bottom.omega = lid.omega = plates_.angular_frequency();
      bottom.phase = lid.phase = phase;
    }
    // Bottom: f = z(t) − z_min − z_b(t); lid: f = z_max + z_b(t) − z(t).
    bottom.c0 = z - geometry_.z_min() - offset;
    bottom.c1 = vz;
    bottom.c2 = -g;
    lid.c0 = geometry_.z_max() + offset - z;
    lid.c1 = -vz;
    lid.c2 = g;
    const double to_bottom =
        plate_contact::earliest_contact(bottom, horizon, sin_phase, cos_phase);
    const double to_lid = plate_contact::earliest_contact(
        lid, std::min(horizon, to_bottom), sin_phase, cos_phase);
    plate = to_lid < to_bottom ? 1 : 0;
    return std::min(to_bottom, to_lid);
  }

  void hit_plate(Index i, int plate) {
    if constexpr (PlateGeometry<G>) {
      if constexpr (curved_plate_times) {
        hit_moving_plate(i, plate);
      } else {
        hit_plate_now(i, plate);
      }
    }
  }

  // A plate collision under gravity or with moving plates: restitution in the plate's frame,
  // then the resting rule (file comment), then the energy records.
  void hit_moving_plate(Index i, int plate)
    requires curved_plate_times
  {
    bring_to_now(i);
    Sphere& s = sphere(i);
    double offset = 0, plate_speed = 0, plate_acceleration = 0;
    if constexpr (plates_move) {
      const double phase = plate_phase_at(clock_);
      const double w = plates_.angular_frequency();
      offset = plates_.amplitude * std::sin(phase);
      plate_speed = plates_.amplitude * w * std::cos(phase);
      plate_acceleration = -plates_.amplitude * w * w * std::sin(phase);
    }
    double g = 0;
    if constexpr (has_gravity) g = gravity_.acceleration;
    s.r.z() = (plate == 0 ? geometry_.z_min() : geometry_.z_max()) + offset;
    const double normal = plate == 0 ? 1.0 : -1.0;
    const Vec3<double> before = s.v;
    // The rule works in the plate's frame (its velocity change is the same in the box's).
    const Vec3<double> relative(before.x(), before.y(), before.z() - plate_speed);
    const PlateChange<double> change = collision_.plate(PlateImpact<double, SphereState>{
        .normal = Vec3<double>(0, 0, normal),
        .velocity = relative,
        .normal_speed = normal * relative.z(),
        .velocity_scale = 1.0,
        .sphere = user_of_slot_[std::size_t(i)],
        .plate = plate,
        .elastic = Dissipation::elastic_collisions || within_tc(i),
        .state = state_of(i)});
    // The relative normal speed after the collision, >= 0.
    const double restituted = std::max(normal * (relative.z() + change.velocity.z()), 0.0);
    // The acceleration pressing the sphere on the plate: gravity and the plate's own.
    const double pressing = (g + plate_acceleration) * normal;
    const double hop = 0.5 * pressing * options_.tc_duration;
    double rebound = restituted;
    if (rebound < hop) {
      rebound = hop;
      ++counts_.lifted;
    }
    s.v.x() += change.velocity.x();
    s.v.y() += change.velocity.y();
    s.v.z() = plate_speed + normal * rebound;
    // Kinetic energy change = plate's work on the moving plate − loss in its frame + lift.
    accounts_.injected += plate_speed * (s.v.z() - before.z());
    accounts_.dissipated += change.lost;
    accounts_.lifted += 0.5 * (rebound * rebound - restituted * restituted);
    finish_plate_collision(i, plate, before);
  }

  void hit_plate_now(Index i, int plate)
    requires PlateGeometry<G>
  {
    bring_to_now(i);
    // Put the centre exactly at the contact height: rounding cannot then carry it outside.
    Sphere& s = sphere(i);
    s.r.z() = plate == 0 ? geometry_.z_min() : geometry_.z_max();
    const Vec3<double> before = s.v;
    const double f = scale();
    // Plate collisions take part in the TC model: without them a sphere pressed between a plate
    // and its neighbours collapses, its collisions crowding towards a time the clock never passes.
    const double normal = plate == 0 ? 1.0 : -1.0;
    const PlateChange<double> change = collision_.plate(PlateImpact<double, SphereState>{
        .normal = Vec3<double>(0, 0, normal),
        .velocity = before,
        .normal_speed = normal * before.z(),
        .velocity_scale = f,
        .sphere = user_of_slot_[std::size_t(i)],
        .plate = plate,
        .elastic = Dissipation::elastic_collisions || within_tc(i),
        .state = state_of(i)});
    s.v += change.velocity;
    if constexpr (keeps_energy_accounts) accounts_.dissipated += f * f * change.lost;
    finish_plate_collision(i, plate, before);
  }

  // Did sphere i collide less than tc_duration ago? (The TC model; last_collision_ is in
  // internal time, which runs `scale()` times faster than real time.)
  [[nodiscard]] bool within_tc(Index i) const {
    return options_.tc_duration > 0 &&
           clock_ - last_collision_[std::size_t(i)] < options_.tc_duration * scale();
  }

  // What every plate collision ends with, still or moving plate alike, once sphere i's velocity
  // has changed from `before` (stored units): the observer and the probe told, the sphere's
  // bookkeeping, the forcing's hook, and its next event.
  void finish_plate_collision(Index i, int plate, const Vec3<double>& before) {
    Sphere& s = sphere(i);
    last_collision_[std::size_t(i)] = clock_;
    const double f = scale();
    if constexpr (Observer::active) {
      observer_.velocity_changed(time(), before * f, s.v * f);
      observer_.plate_collided(plate, (s.v.z() - before.z()) * f);
    }
    if constexpr (probing) {
      probe_.add_plate_work(s.r, plate, 0.5 * f * f * (s.v.squaredNorm() - before.squaredNorm()));
    }
    ++s.counter;
    s.last_partner = -1;
    ++counts_.wall_collisions;
    if constexpr (!std::is_same_v<Forcing, NoForcing>) {
      deferred_ = {i, no_particle};  // predicted below
      View view(*this);
      forcing_.after_wall_collision(view, i, plate);
      dissipation_.after_energy_input(view);
      deferred_ = {no_particle, no_particle};
    }
    predict(i);
  }

  void cross_cell(Index i, int code) {
    bring_to_now(i);
    sphere(i).r += neighbors_.exit(i, code, sphere(i).r,
                                   [this](Index j) { return position_now(j); });
    ++counts_.cell_crossings;
    predict(i);
  }

  void kick(Index i, const Vec3<double>& dv_real) {
    bring_to_now(i);
    Sphere& s = sphere(i);
    const double f = scale();
    const Vec3<double> dv = dv_real / f;  // in stored units
    const Vec3<double> after = s.v + dv;
    if constexpr (Observer::active) observer_.velocity_changed(time(), s.v * f, after * f);
    const double squares_added = after.squaredNorm() - s.v.squaredNorm();
    if constexpr (keeps_energy_accounts) accounts_.injected += 0.5 * f * f * squares_added;
    if constexpr (has_velocity_scale) scale_.squares += squares_added;
    s.v = after;
    ++s.counter;
    s.last_partner = -1;
    if (i != deferred_[0] && i != deferred_[1]) predict(i);
  }

  // Every real velocity times `factor`, in O(1): only the scale and the real-time clock change.
  // Trajectories are straight lines in the engine's internal time, so every predicted event
  // stays valid; the real time still to wait for it is divided by the factor.
  void scale_all(double factor)
    requires has_velocity_scale
  {
    if (!(factor > 0) || !std::isfinite(factor)) {
      throw RuntimeError("granlayer: velocity rescaling by " + detail::format_value(factor) +
                         "; it must be positive and finite (is the kinetic energy zero?)");
    }
    const double now_internal = offset_ + clock_;
    const double now_real = real_time_of(now_internal);
    if constexpr (keeps_energy_accounts) {
      accounts_.dissipated += 0.5 * scale_.factor * scale_.factor * scale_.squares * (1 - factor * factor);
    }
    if constexpr (Observer::active) observer_.velocities_scaled(now_real, factor);
    scale_.real_base = now_real;
    scale_.internal_base = now_internal;
    scale_.factor *= factor;
    // Kicks keep adding energy that the sink takes out, so the scale drifts without bound (by
    // about e^-20 over 10^6 kicks at the paper's kick size): stored velocities and internal
    // time then live at scales where an event's remaining time is a tiny fraction of the clock
    // and loses its digits. Folding the scale into the velocities when it leaves [1/2, 2]
    // costs O(N) once per many rescalings.
    if (scale_.factor < 0.5 || scale_.factor > 2) fold_scale_into_velocities();
    // The running Σ|u|² collects the rounding of every kick; summing afresh once per N
    // rescalings keeps it exact to rounding at O(1) per rescaling.
    if (++scale_.rescalings_since_sum >= size()) {
      scale_.rescalings_since_sum = 0;
      scale_.squares = squared_speed_sum();
    }
  }

  [[nodiscard]] double squared_speed_sum() const {
    double sum = 0;
    for (Index i = 0; i < size(); ++i) sum += velocity_now(i).squaredNorm();
    return sum;
  }
  // Real time of internal absolute time τ, and back (identity without a velocity scale).
  [[nodiscard]] double real_time_of(double internal) const {
    if constexpr (has_velocity_scale) {
      return scale_.real_base + (internal - scale_.internal_base) / scale_.factor;
    } else {
      return internal;
    }
  }
  [[nodiscard]] double internal_time_of(double real) const {
    if constexpr (has_velocity_scale) {
      return scale_.internal_base + (real - scale_.real_base) * scale_.factor;
    } else {
      return real;
    }
  }

  // Moves the time origin to now: positions advanced, local times and event times shifted.
  // With a `stretch` f ≠ 1 the stored velocities are also multiplied by f and the times still
  // to come divided by it, which changes no trajectory (fold_scale_into_velocities); f = 1 is
  // exact, so a plain rebase is unchanged by it.
  void rebase_clock(double stretch = 1) {
    const double now = clock_;
    for (Index i = 0; i < size(); ++i) {
      bring_to_now(i);
      Sphere& s = sphere(i);
      s.time = 0;
      s.v *= stretch;
      last_collision_[std::size_t(i)] = (last_collision_[std::size_t(i)] - now) / stretch;
      const double t = queue_.time_of(i);
      if (t < free_flight::never) queue_.schedule(i, (t - now) / stretch);
    }
    offset_ += now;
    clock_ = 0;
    events_since_rebase_ = 0;
    if constexpr (plates_move) {
      // Reduced at every rebase: the phase never grows with the run's length.
      phase_base_ = std::remainder(phase_base_ + plates_.angular_frequency() * now,
                                   2 * std::numbers::pi);
    }
  }

  // Real velocities become the stored ones (scale 1) and internal time restarts at 0 now:
  // a common rescaling of every stored velocity and remaining event time, which changes no
  // trajectory, so no event needs predicting again.
  void fold_scale_into_velocities()
    requires has_velocity_scale
  {
    scale_.real_base = time();
    rebase_clock(scale_.factor);
    offset_ = 0;  // the real clock keeps the origin: internal time restarts at 0
    scale_.internal_base = 0;
    scale_.squares = squared_speed_sum();
    scale_.factor = 1;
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

  std::vector<Sphere> spheres_;     // in storage order (see spatial_order)
  std::vector<Index> user_of_slot_;  // storage slot → the caller's sphere index
  std::vector<double> last_collision_;
  std::vector<Event> events_;
  struct NoStates {
    template <class Archive>
    void visit_state(Archive&) {}
  };
  // The collision rule's per-sphere state, in storage order (keeps_sphere_states only).
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<keeps_sphere_states, std::vector<SphereState>, NoStates> states_;
  GRANLAYER_NO_UNIQUE_ADDRESS NoSphereState no_state_;

  Neighbors neighbors_;
  ContactBatch batch_, second_batch_;  // scratch of predictions

  // The global velocity scale (has_velocity_scale only): real velocity = factor × stored,
  // and real time runs as internal time / factor from (internal_base, real_base).
  struct VelocityScale {
    double factor = 1;
    double internal_base = 0;
    double real_base = 0;
    double squares = 0;  // Σ |stored v|², kept up to date by kicks
    Index rescalings_since_sum = 0;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(factor, internal_base, real_base, squares, rescalings_since_sum);
    }
  };
  struct NoVelocityScale {};
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<has_velocity_scale, VelocityScale, NoVelocityScale> scale_;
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

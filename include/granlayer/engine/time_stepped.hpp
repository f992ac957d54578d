#pragma once
/// \file
/// The time-stepped soft-sphere engine: spring-dashpot spheres between two plates, integrated
/// with velocity Verlet, every optional effect chosen at compile time.
///
/// A scene is composed of (SoftSpherePolicies below)
///  - a store: `RoughSphereStore` (spin and torque stored: spheres rotate) or `SoftSphereStore`
///    (no spin);
///  - a collision model, the contact law (a ContactForceModel, collision/concepts.hpp):
///    `SpringDashpot` (normal + viscous shear), `SmoothSpringDashpot`,
///    `FrictionalSpringDashpot` (Coulomb friction with a tangential spring: the engine keeps
///    each contact's history, on one thread), or one of the user's;
///  - a plate motion: `VibratedPlates` or `StillPlates`;
///  - a body force: `Gravity` or `NoGravity`;
///  - an energy probe: `NoEnergyProbe`, `PlateWorkTotals` or `PlateWorkMap`;
///  - a forcing in the bulk: `NoForcing`, or pair kicks at a rate per unit time,
///    `TimedKicks<GlobalKick>` or `TimedKicks<LocalKick>` (forcing/timed_kicks.hpp).
/// What a scene leaves out is neither stored nor computed (`if constexpr` throughout): without a
/// forcing the engine holds no random generator either.
///
/// One step of length dt (velocity Verlet, as LAMMPS's nve/sphere):
///   v += a dt/2, ω += α dt/2, r += v dt;  the forcing's pair kicks, v += Δv;  forces at the
///   new positions with the half-step velocities in the dashpots;  v += a dt/2, ω += α dt/2.
/// The dashpots see velocities half a step old, which makes dissipation first-order accurate in
/// dt while the elastic part stays second order; docs/accuracy.md shows both orders.
///
/// Where the pair kicks go: they are impulses at t + dt, the time the drift has brought the
/// positions to, given before the forces there are computed. An impulse at t + dt leaves
/// r(t + dt) as it is and adds Δv to v(t + dt) = v(t + dt/2) + a dt/2, so adding Δv to the
/// half-step velocity is the same; and the half-step velocity is what the array holds at that
/// point whether `run` fused the half kicks around it or not, so the kicks need no pass of their
/// own and `run(k)` stays one fused loop. The dashpots at t + dt see the kicked velocity. What a
/// kick puts in, Δv·v + |Δv|²/2 with that v, closes the energy accounts exactly with the forces'
/// work, which is F·v dt on the velocities the forces saw.
///
/// Where the parts are (engine/detail/): the passes over plain arrays (soft_passes.hpp), the
/// lists' upkeep (soft_lists.hpp), one force evaluation (soft_forces.hpp), what a thread finds
/// in it (sphere_tally.hpp), the crews a run goes on, one thread or a team
/// (thread_team.hpp), the forcing's view (soft_kick_view.hpp) and the errors
/// (soft_reports.hpp). This file holds the state, its set-up and checkpoints, the accessors,
/// and the step sequence, written once for both crews (advance).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/concepts.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/boxed.hpp"
#include "granlayer/engine/detail/soft_contact_history.hpp"
#include "granlayer/engine/detail/soft_forces.hpp"
#include "granlayer/engine/detail/soft_kick_view.hpp"
#include "granlayer/engine/detail/soft_lists.hpp"
#include "granlayer/engine/detail/soft_reports.hpp"
#include "granlayer/engine/detail/sphere_tally.hpp"
#include "granlayer/engine/detail/thread_team.hpp"
#include "granlayer/engine/time_stepped_setup.hpp"
#include "granlayer/forcing/detail/list_partners.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/verlet_list.hpp"
#include "granlayer/store/concepts.hpp"
#include "granlayer/store/particle_store.hpp"

namespace granlayer {

/// Soft spheres between two plates, composed from `Policies` (see SoftSpherePolicies); the file
/// comment describes the step.
template <class Policies = SoftSpherePolicies<>>
class TimeSteppedEngine {
 public:
  using Store = typename Policies::store;
  using Collision = typename Policies::collision;
  using Plates = typename Policies::plates;
  using BodyForce = typename Policies::body_force;
  using Probe = typename Policies::probe;
  using Forcing = typename detail::forcing_of<Policies>::type;
  using scalar_type = typename Store::scalar_type;
  using S = scalar_type;

  static constexpr bool rotates = Store::template has<field::AngularVelocity>;
  static constexpr bool shears = Collision::has_shear;
  /// The contact law remembers each contact (friction with a tangential spring): the engine
  /// keeps the history, carried across list renewals and checkpointed.
  static constexpr bool remembers = RemembersContacts<Collision>;
  static constexpr bool has_gravity = BodyForce::acts;
  static constexpr bool plates_move = Plates::moves;
  static constexpr bool probing = Probe::active;
  /// The probe can take copies' work (observe/energy_input.hpp): each thread feeds its own.
  static constexpr bool probe_merges = detail::merges_work<Probe>;
  /// A forcing beyond the plates: it gets a random generator, and energy accounts a line for it.
  static constexpr bool driven = !std::is_same_v<Forcing, NoForcing>;
  /// The forcing draws partners among neighbours (local kicks): the engine keeps each sphere's
  /// Verlet-list partners for it.
  static constexpr bool lists_partners = requires { requires Forcing::draws_neighbours; };
  /// What energy_accounts() returns: with a forcing, what its kicks put in too.
  using EnergyAccounts =
      std::conditional_t<driven, KickedSoftEnergyAccounts<S>, SoftEnergyAccounts<S>>;

  static_assert(ContactForceModel<Collision>, "TimeSteppedEngine: the collision policy must be a "
                                              "ContactForceModel (collision/concepts.hpp)");
  static_assert(MovingParticles<Store> && Store::template has<field::Force>,
                "TimeSteppedEngine: the store needs positions, velocities and forces");
  static_assert(!rotates || Store::template has<field::Torque>,
                "TimeSteppedEngine: a store with spin needs the Torque field too");
  static_assert(!rotates || shears,
                "TimeSteppedEngine: smooth contacts exert no torque; use a store without spin");
  static_assert(rotates || !detail::needs_spin<Collision>,
                "TimeSteppedEngine: this contact law's friction acts at the contact point and "
                "needs spheres that spin: use a store with spin (RoughSphereStore)");

  /// Everything the engine starts from, by name (engine/time_stepped_setup.hpp).
  using Setup = TimeSteppedSetup<Policies>;

  /// Sets up the scene and computes the forces of the starting state. The set-up's `seed` seeds
  /// the forcing's random generator (a scene without a forcing has none and ignores it). Throws
  /// ParameterError for a parameter out of range (a time step above the stability limit and a
  /// kick rate above one pair kick per sphere and step included), for a sphere outside the
  /// plates and for a contact deeper than `options.overlap_limit`.
  explicit TimeSteppedEngine(Setup setup)
      : TimeSteppedEngine(Restoring{}, std::move(setup.particles), setup.geometry,
                          setup.collision, setup.options, setup.plates, setup.body_force,
                          std::move(setup.probe), std::move(setup.forcing)) {
    const std::uint64_t seed = setup.seed;
    if constexpr (driven) {
      random_.reseed(seed, 0);
      if constexpr (requires(ForcingView view) { forcing_.begin(view); }) {
        ForcingView view(*this);
        forcing_.begin(view);
      }
    } else {
      (void)seed;
    }
    detail::check_inside_plates(particles_.positions(), plate_offset(), slab_.height);
    Lists::rebuild(*this);
    particles_.forces().setZero(3, particles_.size());
    if constexpr (rotates) particles_.torques().setZero(3, particles_.size());
    Forces::template pass</*record=*/false, detail::no_kick>(*this);
    Tallies::template settle</*record=*/false>(*this, /*moved=*/false, /*starting=*/true);
    show_users_order();
  }

  /// Archives the whole state (checkpoint/state_archive.hpp): the scene, the spheres with their
  /// forces, the neighbour lists, the probe's sums, the forcing's credit and generator, the
  /// clock. restore() of it continues the run bit for bit, as if it had never stopped (on as
  /// many threads as it ran on).
  void save(StateWriter& writer) const {
    writer(particles_, slab_, collision_, options_, plates_, gravity_, probe_, forcing_);
    visit_progress(*this, writer);
  }

  /// The engine save() archived. Throws ParameterError or RuntimeError for a state that does not
  /// fit this engine type (checkpoint files check the type before: checkpoint/checkpoint.hpp).
  [[nodiscard]] static TimeSteppedEngine restore(StateReader& reader) {
    Store particles;
    Slab<S> slab;
    Collision collision;
    TimeStepOptions<S> options;
    Plates plates;
    BodyForce gravity;
    Probe probe;
    Forcing forcing;
    reader(particles, slab, collision, options, plates, gravity, probe, forcing);
    TimeSteppedEngine engine(Restoring{}, std::move(particles), slab, collision, options, plates,
                             gravity, std::move(probe), std::move(forcing));
    visit_progress(engine, reader);
    engine.check_restored();
    if (engine.team_ && engine.team_->needs_sharing) {
      // Spheres in the user's order and one list: renumbered and listed by thread now (the
      // dynamics do not depend on how the lists are split).
      Lists::rebuild(engine);
      engine.team_->needs_sharing = false;
    }
    engine.show_users_order();
    return engine;
  }

 private:
  struct Restoring {};
  // The scene checked and set up, the scratch sized; no force computed yet. The public
  // constructor goes on from here with the starting state, restore() with the saved one.
  TimeSteppedEngine(Restoring, Store particles, const Slab<S>& slab, Collision collision,
                    TimeStepOptions<S> options, Plates plates, BodyForce gravity, Probe probe,
                    Forcing forcing)
      : particles_(std::move(particles)),
        slab_(detail::validated(slab)),
        collision_(collision),
        plates_(plates),
        gravity_(gravity),
        probe_(std::move(probe)),
        options_(detail::validated(options)),
        list_(slab_, slab_.diameter, options_.skin * slab_.diameter),
        // The near list's grid is built even when the list is off; sized by what it would hold.
        near_(slab_, slab_.diameter,
              std::min(options_.near_margin, options_.skin) * slab_.diameter),
        use_near_(options_.near_margin > 0 && options_.near_margin < options_.skin),
        forcing_(std::move(forcing)) {
    collision_.validate();
    plates_.validate();
    gravity_.validate();
    if constexpr (remembers) {
      // Each thread's list numbers and splits the pairs its own way, renumbered at every
      // rebuild: carrying each contact's history through that is not done.
      if (options_.threads > 1) {
        throw ParameterError("threads", "granlayer: parameter 'threads' = " +
                                            std::to_string(options_.threads) +
                                            ": a contact law with contact history (friction) "
                                            "runs on one thread; allowed: 1");
      }
      history_.size_plates(particles_.size());
    }
    dt_ = collision_.contact_time() / options_.steps_per_contact;
    detail::require_stable_step(collision_, rotates, dt_, options_.steps_per_contact);
    threads_ = std::max(1, options_.threads);
#if !defined(_OPENMP)
    threads_ = 1;
#endif
    tallies_.resize(std::size_t(threads_));
    if (threads_ > 1) {
      const S sigma = slab_.diameter;
      team_.emplace(slab_, sigma, options_.skin * sigma,
                    std::min(options_.near_margin, options_.skin) * sigma, threads_,
                    particles_.size(), options_.thread_shares == ThreadShares::by_speed, probe_);
    }
  }

  // What changes as the run goes on, beyond the spheres (save() writes them first): `self`
  // const to write, so that save() stays const, and not const to read.
  template <class Self, class Archive>
  static void visit_progress(Self& self, Archive& archive) {
    constexpr bool reading = !std::is_const_v<Self>;
    archive(self.list_, self.near_, self.accounts_, self.deepest_, self.time_, self.steps_,
            self.refreshes_, self.moved_beyond_skin_, self.moved_beyond_margin_, self.random_);
    if constexpr (remembers) archive(self.history_);
    // Several threads renumber the spheres and list their own pairs: the order and the shares
    // are state too. Whether a state has them is archived, not inferred from options_.threads:
    // a program built without OpenMP runs any thread count on one thread.
    bool shared = bool(self.team_);
    archive(shared);
    if constexpr (reading) {
      if (shared && !self.team_) {
        throw RuntimeError("granlayer: this soft-sphere state was saved by a run on " +
                           std::to_string(self.options_.threads) +
                           " threads, and this program is built without OpenMP");
      }
    }
    if (shared) archive(self.team_->shares);
    // A one-thread state read by a program with threads: shared out at the end of restore().
    if constexpr (reading) {
      if (self.team_) self.team_->needs_sharing = !shared;
    }
  }

  // A checksum-valid file of another program version could still disagree with itself.
  void check_restored() const {
    const Index n = particles_.size();
    bool fits = particles_.forces().cols() == n && std::isfinite(time_) && steps_ >= 0;
    if (team_ && !team_->needs_sharing) {
      fits = fits && team_->fits(n);
    } else {
      fits = fits && list_.reference_positions().cols() == n;
    }
    if constexpr (remembers) {
      fits = fits && history_.fits(Lists::candidates(*this).pair_count(), n);
    }
    if (!fits) {
      throw RuntimeError("granlayer: the restored soft-sphere state's arrays do not agree with "
                         "each other");
    }
    // A file summed again after editing passes the checksum: hold the state to what a fresh
    // start must satisfy.
    if (!particles_.positions().allFinite() || !particles_.velocities().allFinite()) {
      throw RuntimeError("granlayer: a restored sphere's position or velocity is not finite");
    }
    try {
      detail::check_inside_plates(particles_.positions(), plate_offset(), slab_.height);
    } catch (const ParameterError& outside) {
      throw RuntimeError(std::string("granlayer: the restored state: ") + outside.what());
    }
  }

 public:
  /// Advances one time step.
  void step() { run(1); }

  /// Advances `count` steps. Inside a run the second half kick of one step and the first half
  /// kick of the next are one kick of a full dt (the leapfrog form of velocity Verlet), so
  /// velocities are at full steps only between calls. Throws RuntimeError when a sphere leaves
  /// the plates or a contact grows deeper than `overlap_limit`; steps() and time() are then
  /// those of the step that found it.
  void run(Index count) {
    require_in_range<Index>("steps", count, 0, std::numeric_limits<Index>::max(), "[0, 2^63)");
    if (count == 0) return;
    if (!team_) {
      detail::SoloCrew solo{.spheres = particles_.size()};
      advance(solo, count);
      return;
    }
    Team& team = *team_;
    team.stop = false;
    team.failure = nullptr;
    advance(team, count);
    if constexpr (probing && probe_merges) team.hand_work_to(probe_);
    show_users_order();
    if (team.failure) std::rethrow_exception(team.failure);
  }

  /// Recomputes the forces of the present state without moving anything: what every step does
  /// between its two kicks (the neighbour lists are refreshed if the spheres moved far enough).
  /// For benchmarks of the force loop alone.
  void refresh_forces() {
    Lists::check_displacements(*this);
    particles_.forces().setZero();
    if constexpr (rotates) particles_.torques().setZero();
    Lists::refresh(*this);
    Forces::template pass</*record=*/false, detail::no_kick>(*this);
    show_users_order();
    Tallies::template settle</*record=*/false>(*this, /*moved=*/false);
  }

  /// The number of steps `run_for(duration)` takes: ceil(duration / dt), a step that
  /// overshoots by less than 1e-9 dt of rounding not counted.
  [[nodiscard]] Index steps_for(S duration) const {
    require_in_range("duration", duration, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    return Index(std::ceil(duration / dt_ - S(1e-9)));
  }

  /// Advances by at least `duration` (time units): `steps_for(duration)` steps.
  void run_for(S duration) { run(steps_for(duration)); }

  [[nodiscard]] S time() const { return time_; }
  [[nodiscard]] S dt() const { return dt_; }
  [[nodiscard]] Index steps() const { return steps_; }
  [[nodiscard]] int threads() const { return threads_; }
  /// The spheres, in the order they were given. On several threads the engine keeps them in
  /// another order and this is a copy in the user's, made at the end of each call that moves
  /// them; the reference stays valid until the next step.
  [[nodiscard]] const Store& particles() const { return team_ ? team_->user_view : particles_; }
  /// Positions and velocities of the spheres, in the order they were given (as particles()).
  [[nodiscard]] const Matrix3X<S>& positions() const { return particles().positions(); }
  [[nodiscard]] const Matrix3X<S>& velocities() const { return particles().velocities(); }
  [[nodiscard]] const Slab<S>& slab() const { return slab_; }
  /// The contact law.
  [[nodiscard]] const Collision& collision() const { return collision_; }
  [[nodiscard]] const Plates& plates() const { return plates_; }
  /// The Verlet list, on one thread (its pairs are numbered as particles() are). Several
  /// threads keep a list each, of their own spheres in their own order: RuntimeError.
  [[nodiscard]] const VerletList<S>& neighbor_list() const {
    if (team_) {
      throw RuntimeError("granlayer: neighbor_list() of an engine on " + std::to_string(threads_) +
                         " threads: each thread lists its own pairs (listed_pairs() counts them)");
    }
    return list_;
  }
  /// Number of pairs in the Verlet list (or lists, one per thread).
  [[nodiscard]] Index listed_pairs() const {
    if (!team_) return list_.pair_count();
    Index total = 0;
    for (const VerletList<S>& list : team_->shares.outer) total += list.pair_count();
    return total;
  }
  /// The spheres each thread owns now (its band), in thread order: one entry, every sphere, on
  /// one thread. With ThreadShares::by_speed they show how the threads' speeds compared.
  [[nodiscard]] std::vector<Index> thread_spheres() const {
    if (!team_) return {particles_.size()};
    return team_->sphere_counts();
  }
  /// How often the neighbour lists were renewed since the start: the skin's cost side
  /// (docs/accuracy.md).
  struct ListRefreshes {
    Index rebuilds = 0;        ///< Verlet list rebuilt from cells (a sphere moved skin/2)
    Index near_refreshes = 0;  ///< near list refiltered from the Verlet list alone
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(rebuilds, near_refreshes);
    }
  };
  [[nodiscard]] const ListRefreshes& list_refreshes() const { return refreshes_; }
  [[nodiscard]] Probe& probe() requires probing { return probe_; }
  [[nodiscard]] const Probe& probe() const requires probing { return probe_; }
  [[nodiscard]] const EnergyAccounts& energy_accounts() const requires probing {
    return accounts_;
  }
  /// Each contact's tangential displacement, by list entry (of the list the contact search
  /// scans: the near list if there is one) and by sphere and plate.
  [[nodiscard]] const detail::ContactHistory<S>& contact_history() const requires remembers {
    return history_;
  }
  /// The forcing, with its options and what it has given so far.
  [[nodiscard]] const Forcing& forcing() const requires driven { return forcing_; }
  /// Starts a new averaging window (call after settling): the largest overlap restarts, and
  /// with a probe the probe and the energy accounts.
  void start_measurement() {
    if constexpr (probing) {
      accounts_ = {};
      probe_.reset();
    }
    reset_largest_overlap();
  }

  /// The deepest contact, sphere–sphere or sphere–plate, at the end of any step since the
  /// start or the last start_measurement() (or reset_largest_overlap()). Soft contacts overlap
  /// by design, so it is the deepest seen over a window; the event-driven engine's
  /// largest_overlap(), where overlaps come of rounding alone, is the state's now.
  [[nodiscard]] const OverlapRecord<S>& largest_overlap() const { return deepest_; }
  /// Forgets the deepest contact seen so far.
  void reset_largest_overlap() { deepest_ = {}; }

  /// Height of the bottom plate now (the lid is `slab().height` above it).
  [[nodiscard]] S plate_offset() const { return plates_.offset(time_); }

  /// Kinetic energy per unit sphere mass, translation plus rotation (I = m σ²/10).
  [[nodiscard]] S kinetic_energy() const {
    S energy = particles_.velocities().squaredNorm() / 2;
    if constexpr (rotates) {
      energy += slab_.diameter * slab_.diameter / 20 * particles_.angular_velocities().squaredNorm();
    }
    return energy;
  }
  /// Gravitational energy per unit sphere mass, Σ g z (0 without gravity).
  [[nodiscard]] S potential_energy() const {
    if constexpr (has_gravity) {
      return gravity_.acceleration * particles_.positions().row(2).sum();
    } else {
      return S(0);
    }
  }
  /// Elastic energy per unit sphere mass stored in sphere–sphere contacts, as the collision
  /// model gives it (Y δ²/2 a contact for the spring-dashpot).
  [[nodiscard]] S pair_elastic_energy() const {
    const S sigma = slab_.diameter;
    S energy = 0;
    const auto add = [&](Index, Index, const Vec3<S>& d) {
      const S r = d.norm();
      if (r < sigma) energy += collision_.pair_energy(sigma - r);
    };
    if (!team_) {
      list_.for_each_pair(particles_.positions(), add);
    } else {
      for (const VerletList<S>& list : team_->shares.outer) {
        list.for_each_pair(particles_.positions(), add);
      }
    }
    return energy;
  }
  /// Elastic energy per unit sphere mass stored in sphere–plate contacts, likewise.
  [[nodiscard]] S plate_elastic_energy() const {
    const S sigma = slab_.diameter;
    const S bottom = plate_offset();
    S energy = 0;
    for (Index i = 0; i < particles_.size(); ++i) {
      const S z = particles_.positions()(2, i);
      const S low = sigma / 2 - (z - bottom);
      const S high = z + sigma / 2 - (bottom + slab_.height);
      if (low > 0) energy += collision_.plate_energy(low);
      if (high > 0) energy += collision_.plate_energy(high);
    }
    return energy;
  }

 private:
  using Team = detail::Team<S, Store, Probe>;
  using Lists = detail::SoftLists<TimeSteppedEngine>;
  using Forces = detail::SoftForces<TimeSteppedEngine>;
  using ForcingView = detail::SoftKickView<TimeSteppedEngine>;
  using Tallies = detail::SoftTallies<TimeSteppedEngine>;
  friend Lists;
  friend Forces;
  friend Tallies;
  friend ForcingView;

  // run(count) on a crew (engine/detail/thread_team.hpp), the one step sequence for both: the
  // calling thread alone (SoloCrew: no barriers, its syncs and checks compile to nothing), or
  // the Team, whose thread 0 does the serial parts (the clock, the forcing, the tallies) while
  // the others wait at the next barrier. The crews differ in how they renew the lists and
  // compute the forces (Lists::renew, Forces::of_crew), chosen at compile time.
  template <detail::StepCrew Crew>
  void advance(Crew& crew, Index count) {
    crew.together([&](int t) {
      crew.begin_run(t);
      {
        const std::array<bool, 2> moved =
            Lists::kick_drift_range(*this, crew.moved_begin(t), crew.moved_end(t), dt_ / 2, t);
        tallies_[std::size_t(t)].moved_beyond_skin = moved[0];
        tallies_[std::size_t(t)].moved_beyond_margin = moved[1];
      }
      crew.sync();
      if (crew.leads(t)) Tallies::combine_moved(*this);
      for (Index k = 0; k < count; ++k) {
        if (crew.leads(t)) {
          time_ = S(steps_ + 1) * dt_;  // a product, not a running sum: no drift over 10^9 steps
          crew.refresh = Lists::planned(*this);  // for the crew to do together
        }
        crew.sync();
        if (crew.stopped()) break;
        Lists::renew(*this, crew, t);
        if constexpr (driven) {
          // Between the drift and the forces: impulses at time_ (see the file comment).
          crew.sync();
          if (crew.leads(t)) {
            crew.serial([&] {
              ForcingView view(*this);
              forcing_.apply(view, double(time_), double(dt_));
            });
          }
          crew.sync();
          if (crew.stopped()) break;
        }
        if (k + 1 < count) {
          Forces::template of_crew<probing, detail::kick_and_drift>(*this, crew, t);
        } else {
          Forces::template of_crew<probing, detail::half_kick>(*this, crew, t);
        }
        crew.sync();
        if (crew.leads(t)) {
          crew.serial([&] {
            ++steps_;
            Tallies::template settle<probing>(*this, /*moved=*/k + 1 < count);
          });
        }
      }
      crew.end_run(t);
    });
  }

  // On several threads, particles() shows the spheres copied into the user's order here, at
  // the end of each call that moves them: O(N) once per call (not per step), threads > 1 only.
  void show_users_order() {
    if (team_) team_->show_in_users_order(particles_);
  }

  // The user's number of the engine's sphere i.
  [[nodiscard]] Index user_index(Index i) const {
    return team_ ? team_->shares.order[std::size_t(i)] : i;
  }

  Store particles_;
  Slab<S> slab_;
  Collision collision_;
  GRANLAYER_NO_UNIQUE_ADDRESS Plates plates_;
  GRANLAYER_NO_UNIQUE_ADDRESS BodyForce gravity_;
  GRANLAYER_NO_UNIQUE_ADDRESS Probe probe_;
  TimeStepOptions<S> options_;
  VerletList<S> list_;  // pairs within (1 + skin) σ, built from cells
  VerletList<S> near_;  // pairs within (1 + near_margin) σ, built from list_
  bool use_near_;
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<probing, EnergyAccounts, detail::NoAccounts>
      accounts_{};
  GRANLAYER_NO_UNIQUE_ADDRESS Forcing forcing_;
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<driven, Random, detail::NoRandom> random_;
  // Scratch of local kicks, derived from list_ (not saved).
  GRANLAYER_NO_UNIQUE_ADDRESS std::conditional_t<lists_partners, detail::ListPartners,
                                                 detail::NoPartners>
      partners_;
  std::vector<detail::SphereTally<S>> tallies_;
  GRANLAYER_NO_UNIQUE_ADDRESS
  std::conditional_t<remembers, detail::ContactHistory<S>, detail::NoContactHistory> history_;
  // On several threads: the team's state (engine/detail/thread_team.hpp), on the heap.
  detail::Boxed<Team> team_;
  OverlapRecord<S> deepest_{};
  S dt_ = 0;
  S time_ = 0;
  Index steps_ = 0;
  ListRefreshes refreshes_;
  int threads_ = 1;
  bool moved_beyond_skin_ = false;
  bool moved_beyond_margin_ = false;
};

}  // namespace granlayer

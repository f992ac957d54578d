#pragma once
/// \file
/// The time-stepped soft-sphere engine: spring-dashpot spheres between two plates, integrated
/// with velocity Verlet, every optional effect chosen at compile time.
///
/// A scene is composed of (SoftSpherePolicies below)
///  - a store: `RoughSphereStore` (spin and torque stored: spheres rotate) or `SoftSphereStore`
///    (no spin);
///  - a collision model, the contact law (a ContactForceModel, collision/concepts.hpp):
///    `SpringDashpot` (normal + viscous shear), `SmoothSpringDashpot`, or one of the user's;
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

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/boxed.hpp"
#include "granlayer/engine/detail/spatial_shares.hpp"
#include "granlayer/engine/detail/spin_barrier.hpp"
#include "granlayer/engine/time_stepped_setup.hpp"
#include "granlayer/forcing/detail/list_partners.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/verlet_list.hpp"
#include "granlayer/observe/energy_input.hpp"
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
  static constexpr bool has_gravity = BodyForce::acts;
  static constexpr bool plates_move = Plates::moves;
  static constexpr bool probing = Probe::active;
  /// The probe can take copies' work (observe/energy_input.hpp): each thread feeds its own.
  static constexpr bool probe_merges = requires(Probe& p, const Probe& q) {
    p.add_work_from(q);
    p.reset();
  };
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
    check_inside_plates();
    rebuild_list();
    particles_.forces().setZero(3, particles_.size());
    if constexpr (rotates) particles_.torques().setZero(3, particles_.size());
    force_pass</*record=*/false, no_kick>();
    settle_tallies</*record=*/false>(/*moved=*/false, /*starting=*/true);
  }

  /// Archives the whole state (checkpoint/state_archive.hpp): the scene, the spheres with their
  /// forces, the neighbour lists, the probe's sums, the forcing's credit and generator, the
  /// clock. restore() of it continues the run bit for bit, as if it had never stopped (on as
  /// many threads as it ran on).
  void save(StateWriter& writer) const {
    writer(particles_, slab_, collision_, options_, plates_, gravity_, probe_, forcing_);
    const_cast<TimeSteppedEngine&>(*this).visit_progress(writer);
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
    engine.visit_progress(reader);
    engine.check_restored();
    if (engine.team_ && engine.team_->needs_sharing) {
      // Spheres in the user's order and one list: renumbered and listed by thread now (the
      // dynamics do not depend on how the lists are split).
      engine.rebuild_list();
      engine.team_->needs_sharing = false;
    }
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
        slab_(validated(slab)),
        collision_(collision),
        plates_(plates),
        gravity_(gravity),
        probe_(std::move(probe)),
        options_(validated(options)),
        list_(slab_, slab_.diameter, options_.skin * slab_.diameter),
        // The near list's grid is built even when the list is off; sized by what it would hold.
        near_(slab_, slab_.diameter,
              std::min(options_.near_margin, options_.skin) * slab_.diameter),
        use_near_(options_.near_margin > 0 && options_.near_margin < options_.skin),
        forcing_(std::move(forcing)) {
    collision_.validate();
    plates_.validate();
    gravity_.validate();
    dt_ = collision_.contact_time() / options_.steps_per_contact;
    require_stable_step();
    threads_ = std::max(1, options_.threads);
#if !defined(_OPENMP)
    threads_ = 1;
#endif
    tallies_.resize(std::size_t(threads_));
    if (threads_ > 1) {
      const S sigma = slab_.diameter;
      const Index n = particles_.size();
      team_.emplace(slab_, sigma, options_.skin * sigma,
                    std::min(options_.near_margin, options_.skin) * sigma, threads_, n);
      for (int t = 0; t < threads_; ++t) {
        team_->shares.foreign_force[std::size_t(t)].setZero(3, n);
        if constexpr (rotates) team_->shares.foreign_spin[std::size_t(t)].setZero(3, n);
      }
      if constexpr (probe_merges) {
        team_->thread_probes.assign(std::size_t(threads_ - 1), probe_);
        for (Probe& copy : team_->thread_probes) copy.reset();
      }
    }
  }

  // What changes as the run goes on, beyond the spheres (save() writes them first).
  template <class Archive>
  void visit_progress(Archive& archive) {
    archive(list_, near_, accounts_, deepest_, time_, steps_, refreshes_, moved_beyond_skin_,
            moved_beyond_margin_, random_);
    // Several threads renumber the spheres and list their own pairs: the order and the shares
    // are state too. Whether a state has them is archived, not inferred from options_.threads:
    // a program built without OpenMP runs any thread count on one thread.
    bool shared = bool(team_);
    archive(shared);
    if (shared && !team_) {
      throw RuntimeError("granlayer: this soft-sphere state was saved by a run on " +
                         std::to_string(options_.threads) +
                         " threads, and this program is built without OpenMP");
    }
    if (shared) archive(team_->shares);
    // A one-thread state read by a program with threads: shared out at the end of restore().
    if (team_) team_->needs_sharing = !shared;
  }

  // A checksum-valid file of another program version could still disagree with itself.
  void check_restored() const {
    const Index n = particles_.size();
    bool fits = particles_.forces().cols() == n && std::isfinite(time_) && steps_ >= 0;
    if (team_ && !team_->needs_sharing) {
      const detail::SpatialShares<S>& shares = team_->shares;
      const auto t_count = std::size_t(threads_);
      const auto bounds_fit = [&](const std::vector<Index>& bounds) {
        return bounds.size() == t_count + 1 && bounds.front() == 0 && bounds.back() == n &&
               std::is_sorted(bounds.begin(), bounds.end());
      };
      fits = fits && shares.order.size() == std::size_t(n) &&
             shares.rank.size() == std::size_t(n) && bounds_fit(shares.first) &&
             bounds_fit(shares.first_moved) && shares.first_cell.size() == t_count + 1 &&
             shares.foreign.size() == t_count;
      for (std::size_t k = 0; fits && k < std::size_t(n); ++k) {
        const Index user = shares.order[k];
        fits = user >= 0 && user < n && shares.rank[std::size_t(user)] == Index(k);
      }
      for (std::size_t t = 0; fits && t < t_count; ++t) {
        fits = shares.outer[t].reference_positions().cols() == n;
      }
    } else {
      fits = fits && list_.reference_positions().cols() == n;
    }
    if (!fits) {
      throw RuntimeError("granlayer: the restored soft-sphere state's arrays do not agree with "
                         "each other");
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
    if (team_) {
      team_->user_view_fresh = false;
      run_shared(count);
      return;
    }
    kick_drift(dt_ / 2);
    for (Index k = 0; k < count; ++k) {
      time_ = S(steps_ + 1) * dt_;  // a product, not a running sum: no drift over 10^9 steps
      refresh_lists();
      if constexpr (driven) {
        // Between the drift and the forces: impulses at time_ (see the file comment).
        ForcingView view(*this);
        forcing_.apply(view, double(time_), double(dt_));
      }
      if (k + 1 < count) {
        force_pass<probing, kick_and_drift>();
      } else {
        force_pass<probing, half_kick>();
      }
      ++steps_;
      settle_tallies<probing>(/*moved=*/k + 1 < count);
    }
  }

  /// Recomputes the forces of the present state without moving anything: what every step does
  /// between its two kicks (the neighbour lists are refreshed if the spheres moved far enough).
  /// For benchmarks of the force loop alone.
  void refresh_forces() {
    if (team_) team_->user_view_fresh = false;
    check_displacements();
    particles_.forces().setZero();
    if constexpr (rotates) particles_.torques().setZero();
    refresh_lists();
    force_pass</*record=*/false, no_kick>();
    settle_tallies</*record=*/false>(/*moved=*/false);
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
  /// another order and this is a copy in the user's, made on the first call after the spheres
  /// moved (O(N)); the reference stays valid until the next step.
  [[nodiscard]] const Store& particles() const {
    if (!team_) return particles_;
    if (!team_->user_view_fresh) {
      team_->user_view.gather_from(particles_, team_->shares.rank, 0, particles_.size());
      team_->user_view_fresh = true;
    }
    return team_->user_view;
  }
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
    std::vector<Index> counts;
    for (int t = 0; t < threads_; ++t) {
      counts.push_back(team_->shares.end_of(t) - team_->shares.begin_of(t));
    }
    return counts;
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
  /// The engine's view for its forcing (a KickContext, forcing/concepts.hpp), between the drift
  /// and the forces of a step. Velocities and kicks are the half-step ones the step holds then
  /// (see the file comment).
  class ForcingView {
   public:
    using scalar_type = double;
    explicit ForcingView(TimeSteppedEngine& engine) : engine_(engine) {}
    [[nodiscard]] Index size() const { return engine_.particles_.size(); }
    [[nodiscard]] double dt() const { return double(engine_.dt_); }
    [[nodiscard]] Vec3<double> velocity(Index i) const {
      return engine_.particles_.velocities().col(i).template cast<double>();
    }
    /// v_i += dv, and its energy into the accounts.
    void kick(Index i, const Vec3<double>& dv) { engine_.apply_impulse(i, dv); }
    Random& random() { return engine_.random_; }
    /// Calls f(j) for each sphere j the Verlet list pairs with i: those within (1 + skin) σ
    /// when the list was last built, every sphere touching i among them.
    template <class F>
    void for_each_neighbour(Index i, F&& f) {
      if (!engine_.team_) {
        const VerletList<S>& list = engine_.list_;
        engine_.partners_.update(size(), list.firsts(), list.seconds(), list.builds());
      } else {
        engine_.join_shared_pairs();
        const Team& team = *engine_.team_;
        engine_.partners_.update(size(), team.joined_firsts, team.joined_seconds,
                                 team.shares.outer[0].builds());
      }
      engine_.partners_.for_each(i, f);
    }

   private:
    TimeSteppedEngine& engine_;
  };

  void apply_impulse(Index i, const Vec3<double>& dv_in) {
    auto v = particles_.velocities().col(i);
    const Vec3<S> dv = dv_in.template cast<S>();
    // Δ(|v|²/2) written so that no large |v|² cancels.
    if constexpr (probing) accounts_.injected_by_kicks += dv.dot(v) + dv.squaredNorm() / 2;
    v += dv;
  }

  // What a step renews before its forces: nothing, the Verlet list (and the near list from
  // it), or the near list alone.
  enum class Refresh { none, rebuild, refilter };

  // What several threads share besides the spheres (engine/detail/spatial_shares.hpp).
  struct Team {
    Team(const Slab<S>& slab, S cutoff, S skin, S margin, int threads, Index n)
        : shares(slab, cutoff, skin, margin, threads, n),
          barrier(threads),
          scratch(n),
          scratch_order(std::size_t(n)),
          user_view(n),
          busy(std::size_t(threads)),
          weights(std::size_t(threads), 1.0) {}
    detail::SpatialShares<S> shares;
    detail::SpinBarrier barrier;
    Store scratch;  // the spheres in their new order, during a renumbering
    std::vector<Index> scratch_order;
    // What particles() shows, made when asked for: the spheres in the user's order.
    mutable Store user_view;
    mutable bool user_view_fresh = false;
    std::vector<std::int32_t> joined_firsts;  // the threads' pairs joined, for local kicks
    std::vector<std::int32_t> joined_seconds;
    Index joined_build = -1;
    // What thread 0 tells the team between barriers.
    bool stop = false;
    bool needs_sharing = false;  // restored from a one-thread state (visit_progress)
    Refresh refresh = Refresh::none;
    std::exception_ptr failure;
    // The probe's copies fed by threads 1, 2, …, added into the probe after each run.
    std::vector<Probe> thread_probes;
    // Shares by speed (ThreadShares::by_speed): each thread's clock, on a cache line of its
    // own since it is written at every barrier, and the bands' weights that came of it. A
    // thread's working time is its time in the team less its waits at barriers, so thread 0's
    // serial parts count as its work: it gets fewer spheres for them.
    struct alignas(64) Busy {
      double seconds = 0;  // worked since the last rebuild, up to `mark`
      std::chrono::steady_clock::time_point mark;  // since when `waited` counts
      double waited = 0;   // at barriers since `mark`
      // Counts from now, dropping what came since `mark` (the time between runs is no work).
      void restart() {
        mark = std::chrono::steady_clock::now();
        waited = 0;
      }
      // Adds the time since `mark`, less the waits, to `seconds`, and counts from now.
      void settle() {
        const auto now = std::chrono::steady_clock::now();
        seconds += std::chrono::duration<double>(now - mark).count() - waited;
        mark = now;
        waited = 0;
      }
    };
    std::vector<Busy> busy;
    std::vector<double> weights;
  };

  static constexpr int no_kick = 0;
  static constexpr int half_kick = 1;
  static constexpr int kick_and_drift = 2;

  struct PlateRecord {
    Vec3<S> position;
    int plate;
    S work;
  };
  // What one thread found in its share of a force pass.
  struct SphereTally {
    bool escaped = false;
    bool moved_beyond_skin = false;
    bool moved_beyond_margin = false;
    S work[2] = {0, 0};
    S drive = 0;
    S lost_normal = 0;
    S lost_tangential = 0;
    S pair_lost_normal = 0;
    S pair_lost_tangential = 0;
    std::size_t touching_pairs = 0;      // listed pairs in contact found by this thread
    // The deepest contacts of this thread's share: the smallest |r_ij|² and its listed pair,
    // the largest plate overlap (length) and its sphere; -1: none.
    S pair_r2 = std::numeric_limits<S>::infinity();
    std::int32_t pair = -1;
    S plate_overlap = 0;
    std::int32_t plate_sphere = -1;
    int plate = -1;
    std::vector<PlateRecord> records;   // plate work for the probe, in sphere order
    std::vector<std::int32_t> touching;  // scratch: spheres touching a plate
    std::vector<std::uint8_t> flags;     // scratch: the same, one flag per sphere
    std::vector<std::int32_t> pairs;     // scratch: this step's listed pairs in contact
  };

  static const Slab<S>& validated(const Slab<S>& slab) {
    slab.validate();
    return slab;
  }
  static TimeStepOptions<S> validated(TimeStepOptions<S> options) {
    require_in_range("steps_per_contact", options.steps_per_contact, S(2),
                     std::numeric_limits<S>::max(), "[2, inf)");
    require_in_range("skin", options.skin, S(0), S(2), "[0, 2] (in diameters)");
    require_in_range("near_margin", options.near_margin, S(0), S(2), "[0, 2] (in diameters)");
    require_in_range("threads", options.threads, 1, 1024, "[1, 1024]");
    if (options.thread_shares != ThreadShares::equal &&
        options.thread_shares != ThreadShares::by_speed) {
      throw ParameterError("thread_shares", "granlayer: parameter 'thread_shares' = " +
                                                std::to_string(int(options.thread_shares)) +
                                                " is not a ThreadShares; allowed: equal, by_speed");
    }
    // The smallest normal number stands for "above 0": no limit below it means anything.
    require_in_range("overlap_limit", options.overlap_limit, std::numeric_limits<S>::min(), S(1),
                     "(0, 1] (in diameters)");
    return options;
  }

  // Refuses a dt at or above the contact law's stability limit (its step_limit()).
  void require_stable_step() const {
    const StepLimit<S> limit = collision_.step_limit(rotates);
    if (!(dt_ < limit.dt)) {
      throw ParameterError("steps_per_contact",
                           "granlayer: parameter 'steps_per_contact' = " +
                               detail::format_value(options_.steps_per_contact) + " gives dt = " +
                               detail::format_value(dt_) + " at or above the stability limit " +
                               detail::format_value(limit.dt) + " = " + limit.bound +
                               "; allowed: > " +
                               detail::format_value(collision_.contact_time() / limit.dt));
    }
  }

  void check_inside_plates() const {
    const S bottom = plate_offset();
    for (Index i = 0; i < particles_.size(); ++i) {
      const S z = particles_.positions()(2, i);
      if (!(z > bottom && z < bottom + slab_.height) || !particles_.positions().col(i).allFinite()) {
        throw ParameterError("positions", "granlayer: parameter 'positions': sphere " +
                                              std::to_string(i) + " has z = " +
                                              detail::format_value(z) +
                                              "; allowed: strictly between the plates, (" +
                                              detail::format_value(bottom) + ", " +
                                              detail::format_value(bottom + slab_.height) + ")");
      }
    }
  }

  // Which lists the last drift calls for, counted as done.
  Refresh planned_refresh() {
    if (moved_beyond_skin_) {
      ++refreshes_.rebuilds;
      return Refresh::rebuild;
    }
    if (use_near_ && moved_beyond_margin_) {
      ++refreshes_.near_refreshes;
      return Refresh::refilter;
    }
    return Refresh::none;
  }

  // Rebuilds the lists the last drift called for.
  void refresh_lists() {
    switch (planned_refresh()) {
      case Refresh::rebuild:
        rebuild_list();
        break;
      case Refresh::refilter:
        if (team_) {
          in_team([&](int t) { refresh_own_near_list(t); });
        } else {
          near_.rebuild_from(list_, particles_.positions());
        }
        break;
      case Refresh::none:
        break;
    }
  }

  // The lists of thread t: the engine's own on one thread.
  [[nodiscard]] const VerletList<S>& outer_of(int t) const {
    return team_ ? team_->shares.outer[std::size_t(t)] : list_;
  }
  [[nodiscard]] const VerletList<S>& near_of(int t) const {
    return team_ ? team_->shares.near[std::size_t(t)] : near_;
  }
  // The pairs thread t's contact search scans.
  [[nodiscard]] const VerletList<S>& candidates(int t = 0) const {
    return use_near_ ? near_of(t) : outer_of(t);
  }

  void rebuild_list() {
    if (team_) {
      in_team([&](int t) { shared_rebuild(t); });
      return;
    }
    fold_into_box(0, particles_.size());
    const Matrix3X<S>& r = particles_.positions();
    list_.rebuild(r);
    if (use_near_) near_.rebuild_from(list_, r);
  }

  // Periodic coordinates of spheres [begin, end) are folded only at rebuilds: between them the
  // lists' stored images assume the positions they were built on.
  void fold_into_box(Index begin, Index end) {
    Matrix3X<S>& r = particles_.positions();
    for (Index i = begin; i < end; ++i) {
      r(0, i) = granlayer::detail::fold_into_box(r(0, i), slab_.lx);
      r(1, i) = granlayer::detail::fold_into_box(r(1, i), slab_.ly);
    }
  }

  // v += a h and ω += α h (gravity included), then r += v dt and the accumulators zeroed for
  // the next force evaluation, fused into one pass with the displacement checks. The arrays
  // outgrow L1, so each separate pass was a trip through L2: the kick, drift, check and zeroing
  // passes had cost a fifth of a step. Bit-identical to separate passes.
  void kick_drift(S h) {
    const std::array<bool, 2> moved = kick_drift_range(0, particles_.size(), h);
    moved_beyond_skin_ = moved[0];
    moved_beyond_margin_ = moved[1];
  }

  // kick_drift on spheres [begin, end); returns whether one of them moved beyond the outer
  // list's trigger, and beyond the near list's.
  std::array<bool, 2> kick_drift_range(Index begin, Index end, S h, int t = 0) {
    S* w = nullptr;
    S* alpha = nullptr;
    if constexpr (rotates) {
      w = particles_.angular_velocities().data() + 3 * begin;
      alpha = particles_.torques().data() + 3 * begin;
    }
    S fall = S(0);
    if constexpr (has_gravity) fall = h * gravity_.acceleration;
    return kick_drift_pass(end - begin, particles_.positions().data() + 3 * begin,
                           particles_.velocities().data() + 3 * begin,
                           particles_.forces().data() + 3 * begin, w, alpha, h, dt_, fall,
                           outer_of(t).reference_positions().data() + 3 * begin,
                           near_reference(t) + 3 * begin, outer_of(t).rebuild_trigger2(),
                           near_trigger2(t));
  }

  // Sets moved_beyond_skin_ and moved_beyond_margin_ from the present positions.
  void check_displacements() {
    moved_beyond_skin_ = false;
    moved_beyond_margin_ = false;
    for (int t = 0; t < threads_; ++t) {
      const Index begin = team_ ? team_->shares.moved_begin(t) : 0;
      const Index end = team_ ? team_->shares.moved_end(t) : particles_.size();
      const std::array<bool, 2> moved =
          moved_beyond(end - begin, particles_.positions().data() + 3 * begin,
                       outer_of(t).reference_positions().data() + 3 * begin,
                       near_reference(t) + 3 * begin, outer_of(t).rebuild_trigger2(),
                       near_trigger2(t));
      moved_beyond_skin_ = moved_beyond_skin_ || moved[0];
      moved_beyond_margin_ = moved_beyond_margin_ || moved[1];
    }
  }

  // What the near-list test compares with. Without a near list it runs against the outer
  // reference with no limit: never true.
  [[nodiscard]] const S* near_reference(int t) const {
    return use_near_ ? near_of(t).reference_positions().data()
                     : outer_of(t).reference_positions().data();
  }
  [[nodiscard]] S near_trigger2(int t) const {
    return use_near_ ? near_of(t).rebuild_trigger2() : std::numeric_limits<S>::infinity();
  }

  // The loop of kick_drift over the flat arrays, in blocks of four spheres (twelve scalars), so
  // that gravity, which acts on every third scalar, is a fixed pattern within a block and the
  // block vectorises at any SIMD width that divides twelve. x − 0 is x exactly, so the zeros of
  // the pattern change nothing. The displacement checks against both lists' references are done
  // in the same pass (an integer OR of comparisons, see moved_beyond), which saves a trip through
  // the positions; returns {moved beyond sqrt(limit), moved beyond sqrt(near_limit)}. A static
  // function on __restrict pointers: GCC vectorises it this way, not as a member function
  // reading members. The body is written out twice, for the blocks and for the rest: through a
  // lambda GCC loses __restrict and checks for aliasing block by block.
  static std::array<bool, 2> kick_drift_pass(Index n, S* __restrict x, S* __restrict v,
                                             S* __restrict a, S* __restrict w,
                                             S* __restrict alpha, S h, S dt, S fall,
                                             const S* __restrict then,
                                             const S* __restrict near_then, S limit,
                                             S near_limit) {
    constexpr int block = 12;
    S pattern[block];
    for (int j = 0; j < block; ++j) pattern[j] = j % 3 == 2 ? fall : S(0);
    int far = 0;
    int near_far = 0;
    const Index blocks = 3 * n / block;
    for (Index b = 0; b < blocks; ++b) {
      S d2[block];
      S e2[block];
      for (int j = 0; j < block; ++j) {
        const Index k = block * b + j;
        S vk = v[k] + h * a[k];
        if constexpr (has_gravity) vk -= pattern[j];
        v[k] = vk;
        const S xk = x[k] + dt * vk;
        x[k] = xk;
        a[k] = S(0);
        if constexpr (rotates) {
          w[k] += h * alpha[k];
          alpha[k] = S(0);
        }
        const S dk = xk - then[k];
        const S ek = xk - near_then[k];
        d2[j] = dk * dk;
        e2[j] = ek * ek;
      }
      for (int s4 = 0; s4 < 4; ++s4) {
        far |= int(d2[3 * s4] + d2[3 * s4 + 1] + d2[3 * s4 + 2] > limit);
        near_far |= int(e2[3 * s4] + e2[3 * s4 + 1] + e2[3 * s4 + 2] > near_limit);
      }
    }
    for (Index i = 4 * blocks; i < n; ++i) {
      S d2 = 0;
      S e2 = 0;
      for (int c = 0; c < 3; ++c) {
        const Index k = 3 * i + c;
        S vk = v[k] + h * a[k];
        if constexpr (has_gravity) vk -= pattern[c];
        v[k] = vk;
        const S xk = x[k] + dt * vk;
        x[k] = xk;
        a[k] = S(0);
        if constexpr (rotates) {
          w[k] += h * alpha[k];
          alpha[k] = S(0);
        }
        d2 += (xk - then[k]) * (xk - then[k]);
        e2 += (xk - near_then[k]) * (xk - near_then[k]);
      }
      far |= int(d2 > limit);
      near_far |= int(e2 > near_limit);
    }
    return {far != 0, near_far != 0};
  }

  // v += a h (gravity: `fall` = g h), ω += α h over flat arrays: the half kick ending a run.
  static void kick_pass(Index n, S* __restrict v, const S* __restrict a, S* __restrict w,
                        const S* __restrict alpha, S h, S fall) {
    for (Index i = 0; i < n; ++i) {
      v[3 * i] += h * a[3 * i];
      v[3 * i + 1] += h * a[3 * i + 1];
      S vz = v[3 * i + 2] + h * a[3 * i + 2];
      if constexpr (has_gravity) vz -= fall;
      v[3 * i + 2] = vz;
    }
    if constexpr (rotates) {
      for (Index k = 0; k < 3 * n; ++k) w[k] += h * alpha[k];
    } else {
      (void)w;
      (void)alpha;
      (void)fall;
    }
  }

  // Whether some sphere has moved further than sqrt(`limit`) from `then`, and than
  // sqrt(`near_limit`) from `near_then`, in one pass. An integer OR of comparisons rather than
  // a max-reduction: std::max is not associative to the compiler (NaN), so a max chains every
  // sphere through one register (4 cycles of latency each) and keeps the loop scalar; the OR
  // vectorises (with AVX2 or better; GCC keeps the stride-3 loads scalar for plain SSE2). A NaN
  // displacement compares false in both forms.
  static std::array<bool, 2> moved_beyond(Index n, const S* __restrict now,
                                          const S* __restrict then,
                                          const S* __restrict near_then, S limit, S near_limit) {
    int far = 0;
    int near_far = 0;
    for (Index i = 0; i < n; ++i) {
      S d2 = 0;
      S e2 = 0;
      for (int c = 0; c < 3; ++c) {
        const S dk = now[3 * i + c] - then[3 * i + c];
        const S ek = now[3 * i + c] - near_then[3 * i + c];
        d2 += dk * dk;
        e2 += ek * ek;
      }
      far |= int(d2 > limit);
      near_far |= int(e2 > near_limit);
    }
    return {far != 0, near_far != 0};
  }

  // Sphere–sphere forces come in two passes: a branch-free distance filter collects the listed
  // pairs in contact (most are not, and a branch on each would be mispredicted often), then the
  // kernel runs on those alone.
  // The first pass: the pairs of `list` in contact now, into `touching`; returns how many.
  std::size_t find_touching(const VerletList<S>& list, std::vector<std::int32_t>& touching) const {
    const S* x = particles_.positions().data();
    const std::int32_t* firsts = list.firsts().data();
    const std::int32_t* seconds = list.seconds().data();
    const std::uint8_t* codes = list.shift_codes().data();
    const S sigma = slab_.diameter;
    const S sigma2 = sigma * sigma;
    const Index end = list.pair_count();
    touching.resize(std::size_t(end));
    std::int32_t* found = touching.data();
    std::size_t count = 0;
    const Index unshifted_end = list.unshifted_count();
    for (Index k = 0; k < unshifted_end; ++k) {
      const Index i = firsts[k];
      const Index j = seconds[k];
      const S dx = x[3 * i] - x[3 * j];
      const S dy = x[3 * i + 1] - x[3 * j + 1];
      const S dz = x[3 * i + 2] - x[3 * j + 2];
      found[count] = std::int32_t(k);
      count += std::size_t(dx * dx + dy * dy + dz * dz < sigma2);
    }
    for (Index k = unshifted_end; k < end; ++k) {
      const Index i = firsts[k];
      const Index j = seconds[k];
      const Vec3<S>& shift = list.shift(codes[k]);
      const S dx = x[3 * i] - x[3 * j] + shift[0];
      const S dy = x[3 * i + 1] - x[3 * j + 1] + shift[1];
      const S dz = x[3 * i + 2] - x[3 * j + 2] + shift[2];
      found[count] = std::int32_t(k);
      count += std::size_t(dx * dx + dy * dy + dz * dz < sigma2);
    }

    return count;
  }

  // Where the contact kernel puts forces and spin-ups: into `a` and `alpha`, but those of a
  // second sphere from `foreign_from` on into `foreign_a` and `foreign_alpha` (another
  // thread's spheres, see engine/detail/spatial_shares.hpp; the same arrays on one thread).
  struct ForceTargets {
    S* a;
    S* alpha;
    Index foreign_from;
    S* foreign_a;
    S* foreign_alpha;
  };

  // The contact kernel on the pairs found[0, count) of `list`, into `into` (`Shared`: a second
  // sphere may be foreign). The deepest of them goes to `tally` (pair_r2, pair): a select per
  // contact, no branch, hidden behind the kernel's square root and division.
  template <bool Dissipation, bool Shared = false>
  void apply_pair_kernel(const VerletList<S>& list, const std::int32_t* found, std::size_t count,
                         const ForceTargets& into, SphereTally& tally) const {
    const S* x = particles_.positions().data();
    const S* v = particles_.velocities().data();
    const S* w = nullptr;
    if constexpr (rotates) w = particles_.angular_velocities().data();
    const std::int32_t* firsts = list.firsts().data();
    const std::int32_t* seconds = list.seconds().data();
    const std::uint8_t* codes = list.shift_codes().data();
    S* const a = into.a;
    S* const alpha = into.alpha;
    const auto kernel = collision_.pair_kernel(slab_.diameter);
    S lost_normal = 0;
    S lost_tangential = 0;
    S deepest_r2 = tally.pair_r2;
    std::int32_t deepest = tally.pair;
    for (std::size_t m = 0; m < count; ++m) {
      const Index k = found[m];
      const Index i = firsts[k];
      const Index j = seconds[k];
      const Vec3<S>& shift = list.shift(codes[k]);
      const S d[3] = {x[3 * i] - x[3 * j] + shift[0], x[3 * i + 1] - x[3 * j + 1] + shift[1],
                      x[3 * i + 2] - x[3 * j + 2] + shift[2]};
      const S r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const bool deeper = r2 < deepest_r2;
      deepest_r2 = deeper ? r2 : deepest_r2;
      deepest = deeper ? found[m] : deepest;
      const S dv[3] = {v[3 * i] - v[3 * j], v[3 * i + 1] - v[3 * j + 1],
                       v[3 * i + 2] - v[3 * j + 2]};
      S spin_sum[3] = {0, 0, 0};
      if constexpr (rotates) {
        for (int c = 0; c < 3; ++c) spin_sum[c] = w[3 * i + c] + w[3 * j + c];
      }
      ContactResult<S> contact{};
      kernel.template apply<rotates, Dissipation>(d, r2, dv, spin_sum, contact);
      // The one-thread kernel has no select here: in A/B runs it cost 9 % of the step.
      bool foreign = false;
      if constexpr (Shared) foreign = j >= into.foreign_from;
      S* const a_j = foreign ? into.foreign_a : a;
      for (int c = 0; c < 3; ++c) {
        a[3 * i + c] += contact.force[c];
        a_j[3 * j + c] -= contact.force[c];
      }
      if constexpr (rotates) {
        S* const alpha_j = foreign ? into.foreign_alpha : alpha;
        for (int c = 0; c < 3; ++c) {
          alpha[3 * i + c] += contact.spin_up[c];
          alpha_j[3 * j + c] += contact.spin_up[c];
        }
      }
      if constexpr (Dissipation) {
        lost_normal += contact.dissipated_normal;
        if constexpr (shears) lost_tangential += contact.dissipated_tangential;
      }
    }
    tally.pair_lost_normal += lost_normal;
    tally.pair_lost_tangential += lost_tangential;
    tally.pair_r2 = deepest_r2;
    tally.pair = deepest;
  }

  // What a step does after the spheres moved: the forces, then the kick (and the next drift).
  // On several threads each does this for its own pairs and spheres (shared_forces).
  template <bool Record, int Kick>
  void force_pass() {
    if (team_) {
      in_team([&](int t) { shared_forces<Record, Kick>(t); });
      return;
    }
    SphereTally& tally = tallies_[0];
    tally.touching_pairs = find_touching(candidates(), tally.pairs);
    S* alpha = nullptr;
    if constexpr (rotates) alpha = particles_.torques().data();
    S* a = particles_.forces().data();
    clear_pair_findings(tally);
    apply_pair_kernel<probing>(candidates(), tally.pairs.data(), tally.touching_pairs,
                               {a, alpha, particles_.size(), a, alpha}, tally);
    sphere_phase<Record, Kick>(0, particles_.size(), tally);
  }

  static void clear_pair_findings(SphereTally& tally) {
    tally.pair_lost_normal = 0;
    tally.pair_lost_tangential = 0;
    tally.pair_r2 = std::numeric_limits<S>::infinity();
    tally.pair = -1;
  }

  // Runs body(t) on a team of threads_ threads, t = 0 … threads_ − 1. body must not throw
  // (serial parts that may run inside `guarded`). A team smaller than asked for (a call from
  // inside a parallel region, a thread limit) runs nothing and is refused: the work is split
  // for threads_ threads, and fewer would leave some of it undone.
  template <class Body>
  void in_team(Body&& body) {
#if defined(_OPENMP)
    int size = threads_;
#pragma omp parallel num_threads(threads_)
    {
      if (omp_get_num_threads() == threads_) {
        body(omp_get_thread_num());
      } else {
#pragma omp single
        size = omp_get_num_threads();
      }
    }
    if (size != threads_) {
      throw RuntimeError("granlayer: the soft-sphere engine asked OpenMP for " +
                         std::to_string(threads_) + " threads and got " + std::to_string(size) +
                         " (a call from inside a parallel region, or OMP_THREAD_LIMIT?)");
    }
#else
    (void)body;
#endif
  }

  // A serial part of a team's run, on thread 0: an exception stops the run at the team's next
  // check of team_->stop and is thrown once the team has ended.
  template <class Part>
  void guarded(Part&& part) {
    try {
      part();
    } catch (...) {
      team_->failure = std::current_exception();
      team_->stop = true;
    }
  }

  void team_barrier() {
#if defined(_OPENMP)
    if (by_speed()) {
      const auto start = std::chrono::steady_clock::now();
      team_->barrier.arrive_and_wait();
      team_->busy[std::size_t(omp_get_thread_num())].waited +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return;
    }
#endif
    team_->barrier.arrive_and_wait();
  }

  // run() on several threads, in one team for all `count` steps. Thread 0 does the serial
  // parts (the clock, the tallies, the forcing) while the others wait at the next barrier.
  void run_shared(Index count) {
    team_->stop = false;
    team_->failure = nullptr;
    in_team([&](int t) {
      SphereTally& mine = tallies_[std::size_t(t)];
      if (by_speed()) team_->busy[std::size_t(t)].restart();
      {
        const std::array<bool, 2> moved =
            kick_drift_range(team_->shares.moved_begin(t), team_->shares.moved_end(t), dt_ / 2, t);
        mine.moved_beyond_skin = moved[0];
        mine.moved_beyond_margin = moved[1];
      }
      team_barrier();
      if (t == 0) combine_moved();
      for (Index k = 0; k < count; ++k) {
        if (t == 0) {
          time_ = S(steps_ + 1) * dt_;  // a product, not a running sum: no drift over 10^9 steps
          team_->refresh = planned_refresh();  // for the team to do together
        }
        team_barrier();
        if (team_->stop) break;
        if (team_->refresh == Refresh::rebuild) {
          shared_rebuild(t);
        } else if (team_->refresh == Refresh::refilter) {
          refresh_own_near_list(t);
        }
        if constexpr (driven) {
          team_barrier();
          if (t == 0) {
            guarded([&] {
              ForcingView view(*this);
              forcing_.apply(view, double(time_), double(dt_));
            });
          }
          team_barrier();
          if (team_->stop) break;
        }
        if (k + 1 < count) {
          shared_forces<probing, kick_and_drift>(t);
        } else {
          shared_forces<probing, half_kick>(t);
        }
        team_barrier();
        if (t == 0) {
          guarded([&] {
            ++steps_;
            settle_tallies<probing>(/*moved=*/k + 1 < count);
          });
        }
      }
      if (by_speed()) team_->busy[std::size_t(t)].settle();
    });
    if constexpr (probing && probe_merges) {
      for (Probe& copy : team_->thread_probes) {
        probe_.add_work_from(copy);
        copy.reset();
      }
    }
    if (team_->failure) std::rethrow_exception(team_->failure);
  }

  // The displacement flags of the threads' last drift, combined (on several threads by thread
  // 0, between barriers).
  void combine_moved() {
    moved_beyond_skin_ = false;
    moved_beyond_margin_ = false;
    for (const SphereTally& tally : tallies_) {
      moved_beyond_skin_ = moved_beyond_skin_ || tally.moved_beyond_skin;
      moved_beyond_margin_ = moved_beyond_margin_ || tally.moved_beyond_margin;
    }
  }

  void refresh_own_near_list(int t) {
    detail::SpatialShares<S>& shares = team_->shares;
    shares.near[std::size_t(t)].refilter_from(shares.outer[std::size_t(t)], particles_.positions(),
                                              shares.moved_begin(t), shares.moved_end(t));
  }

  // Thread t's part of a rebuild on several threads: the spheres renumbered by cell, the
  // threads' runs of cells chosen anew, then each thread lists its own pairs.
  void shared_rebuild(int t) {
    detail::SpatialShares<S>& shares = team_->shares;
    if (by_speed()) team_->busy[std::size_t(t)].settle();  // read by thread 0 below
    fold_into_box(shares.moved_begin(t), shares.moved_end(t));
    for (Index i = shares.moved_begin(t); i < shares.moved_end(t); ++i) {
      shares.cells[std::size_t(i)] = shares.grid.cell_of(particles_.positions().col(i));
    }
    team_barrier();
    if (t == 0) {
      shares.grid.rebuild_from_cells(shares.cells);
      if (by_speed()) {
        weigh_shares_by_speed();
        shares.choose_shares(team_->weights);
      } else {
        shares.choose_shares();
      }
    }
    team_barrier();
    const std::span<const Index> source = shares.grid.cell_order();
    const Index begin = shares.moved_begin(t);
    const Index end = shares.moved_end(t);
    team_->scratch.gather_from(particles_, source, begin, end);
    for (Index k = begin; k < end; ++k) {
      team_->scratch_order[std::size_t(k)] = shares.order[std::size_t(source[std::size_t(k)])];
    }
    team_barrier();
    if (t == 0) {
      std::swap(particles_, team_->scratch);
      std::swap(shares.order, team_->scratch_order);
      for (std::size_t k = 0; k < shares.order.size(); ++k) {
        shares.rank[std::size_t(shares.order[k])] = Index(k);
      }
      team_->user_view_fresh = false;
    }
    team_barrier();
    VerletList<S>& outer = shares.outer[std::size_t(t)];
    outer.rebuild_by_rank(particles_.positions(), shares.grid, shares.first_cell[std::size_t(t)],
                          shares.first_cell[std::size_t(t) + 1], begin, end);
    if (use_near_) refresh_own_near_list(t);
    shares.collect_foreign(t, tallies_[std::size_t(t)].flags);
  }

  [[nodiscard]] bool by_speed() const { return options_.thread_shares == ThreadShares::by_speed; }

  // The bands' weights from the threads' speeds since the last rebuild (thread 0, between
  // barriers), and the working times counted afresh.
  void weigh_shares_by_speed() {
    std::vector<double> seconds;
    for (auto& busy : team_->busy) {
      seconds.push_back(busy.seconds);
      busy.seconds = 0;
    }
    detail::update_speed_weights(team_->weights, seconds, thread_spheres());
  }

  // One force evaluation by thread t (see engine/detail/spatial_shares.hpp): the contacts of
  // its own pairs, a barrier, then its spheres: the other threads' contributions added in
  // thread order, the plates, the kick.
  template <bool Record, int Kick>
  void shared_forces(int t) {
    detail::SpatialShares<S>& shares = team_->shares;
    SphereTally& mine = tallies_[std::size_t(t)];
    const VerletList<S>& list = candidates(t);
    // The state of the foreign partners was last written by their threads, and their buffer
    // columns last cleared by them: the lines are in other cores' caches. Asked for all at
    // once, before the search, their transfers overlap each other and the search.
    for (const std::int32_t j : shares.foreign[std::size_t(t)]) {
      prefetch_sphere</*write=*/false>(j);
      detail::prefetch_for_write(shares.foreign_force[std::size_t(t)].data() + 3 * j);
      if constexpr (rotates) {
        detail::prefetch_for_write(shares.foreign_spin[std::size_t(t)].data() + 3 * j);
      }
    }
    mine.touching_pairs = find_touching(list, mine.pairs);
    clear_pair_findings(mine);
    S* a = particles_.forces().data();
    S* alpha = nullptr;
    S* foreign_alpha = nullptr;
    if constexpr (rotates) {
      alpha = particles_.torques().data();
      foreign_alpha = shares.foreign_spin[std::size_t(t)].data();
    }
    apply_pair_kernel<probing, /*Shared=*/true>(
        list, mine.pairs.data(), mine.touching_pairs,
        {a, alpha, shares.end_of(t), shares.foreign_force[std::size_t(t)].data(), foreign_alpha},
        mine);
    team_barrier();
    // The other threads' contributions to the spheres this thread moves, in thread order;
    // their buffers are cleared here for the next step. The lines of these spheres were read
    // by the threads that computed them, and the drift will write them: asked for, for
    // writing, all at once first (as above).
    for (int u = 0; u < threads_; ++u) {
      for (const std::int32_t j : shares.foreign_moved_by(u, t)) {
        prefetch_sphere</*write=*/true>(j);
        detail::prefetch_for_write(shares.foreign_force[std::size_t(u)].data() + 3 * j);
        if constexpr (rotates) {
          detail::prefetch_for_write(shares.foreign_spin[std::size_t(u)].data() + 3 * j);
        }
      }
    }
    for (int u = 0; u < threads_; ++u) {
      Matrix3X<S>& force = shares.foreign_force[std::size_t(u)];
      for (const std::int32_t j : shares.foreign_moved_by(u, t)) {
        particles_.forces().col(j) += force.col(j);
        force.col(j).setZero();
        if constexpr (rotates) {
          Matrix3X<S>& spin = shares.foreign_spin[std::size_t(u)];
          particles_.torques().col(j) += spin.col(j);
          spin.col(j).setZero();
        }
      }
    }
    sphere_phase<Record, Kick>(shares.moved_begin(t), shares.moved_end(t), mine, t);
  }

  // Asks for the cache lines of sphere j's position, velocity and spin.
  template <bool Write>
  void prefetch_sphere(Index j) const {
    const auto ask = [](const S* line) {
      if constexpr (Write) {
        detail::prefetch_for_write(line);
      } else {
        detail::prefetch(line);
      }
    };
    ask(particles_.positions().data() + 3 * j);
    ask(particles_.velocities().data() + 3 * j);
    if constexpr (rotates) ask(particles_.angular_velocities().data() + 3 * j);
  }

  // The pairs of all threads' outer lists, joined for the forcing's partner table.
  void join_shared_pairs() {
    const Index build = team_->shares.outer[0].builds();
    if (build == team_->joined_build) return;
    std::vector<std::int32_t>& firsts = team_->joined_firsts;
    std::vector<std::int32_t>& seconds = team_->joined_seconds;
    firsts.clear();
    seconds.clear();
    for (const VerletList<S>& list : team_->shares.outer) {
      firsts.insert(firsts.end(), list.firsts().begin(), list.firsts().end());
      seconds.insert(seconds.end(), list.seconds().begin(), list.seconds().end());
    }
    team_->joined_build = build;
  }

  // The user's number of the engine's sphere i.
  [[nodiscard]] Index user_index(Index i) const {
    return team_ ? team_->shares.order[std::size_t(i)] : i;
  }

  // After a force pass: a sphere beyond a plate, or a contact beyond the overlap limit, stops
  // the run (`starting`: the state given to the constructor, refused as a parameter); the
  // threads' findings are combined in thread order (the probe hears the spheres in index
  // order, as with one thread).
  template <bool Record>
  void settle_tallies(bool moved, bool starting = false) {
    for (const SphereTally& tally : tallies_) {
      if (tally.escaped) throw_escaped();
    }
    note_deepest(starting);
    if (moved) combine_moved();
    if constexpr (Record) {
      for (SphereTally& tally : tallies_) {
        for (const PlateRecord& record : tally.records) {
          probe_.add_plate_work(record.position, record.plate, record.work);
        }
        tally.records.clear();
        accounts_.plate_work[0] += tally.work[0];
        accounts_.plate_work[1] += tally.work[1];
        accounts_.drive_work += tally.drive;
        accounts_.dissipated_plate_normal += tally.lost_normal;
        accounts_.dissipated_plate_tangential += tally.lost_tangential;
        accounts_.dissipated_pair_normal += tally.pair_lost_normal * dt_;
        accounts_.dissipated_pair_tangential += tally.pair_lost_tangential * dt_;
      }
      probe_.end_step(dt_);
      accounts_.elapsed += dt_;
    }
  }

  // Spheres [begin, end) of thread t, their pair forces summed: the plate forces added, then by
  // `Kick` nothing, half a kick (the end of a run), or a full kick and the next drift with its
  // displacement checks. When `Record`, the work each plate does goes to the tally.
  template <bool Record, int Kick>
  void sphere_phase(Index begin, Index end, SphereTally& tally, int t = 0) {
    const Index n = end - begin;
    S* x = particles_.positions().data();
    S* v = particles_.velocities().data();
    S* a = particles_.forces().data();
    S* w = nullptr;
    S* alpha = nullptr;
    if constexpr (rotates) {
      w = particles_.angular_velocities().data();
      alpha = particles_.torques().data();
    }
    const S sigma = slab_.diameter;
    const S radius = sigma / 2;
    const S bottom = plates_.offset(time_);
    const S top = bottom + slab_.height;
    const S plate_speed = plates_.velocity(time_);
    const S half = dt_ / 2;
    const auto plate_law = collision_.plate_kernel(sigma);
    bool escaped = false;
    S deepest_overlap = 0;
    std::int32_t deepest = -1;
    int deepest_plate = -1;
    S work[2] = {0, 0};
    S drive = 0;
    S lost_normal = 0;
    S lost_tangential = 0;
    // The spheres touching a plate (about one in ten, at random: a branch on each would be
    // mispredicted often) are collected without branches, then the kernel runs on those alone.
    // A NaN height is collected too, and counts as escaped. With AVX2 or better the test is a
    // separate loop writing a flag per sphere, which vectorises, and the collection reads the
    // flags; without (plain SSE2) GCC keeps that loop scalar, and one scan that tests and
    // collects is cheaper.
    tally.touching.resize(std::size_t(n));
    std::int32_t* found = tally.touching.data();
    std::size_t count = 0;
#if defined(__AVX2__)
    tally.flags.resize(std::size_t(n));
    flag_plate_contacts(n, x + 3 * begin, tally.flags.data(), radius, bottom, top);
    const std::uint8_t* flags = tally.flags.data();
    for (Index i = 0; i < n; ++i) {
      found[count] = std::int32_t(begin + i);
      count += flags[i];
    }
#else
    for (Index i = begin; i < end; ++i) {
      const S z = x[3 * i + 2];
      const S low = radius - (z - bottom);
      const S high = z + radius - top;
      found[count] = std::int32_t(i);
      count += std::size_t(!(low <= 0) | !(high <= 0));
    }
#endif
    for (std::size_t m = 0; m < count; ++m) {
      const Index i = found[m];
      const S z = x[3 * i + 2];
      const S low = radius - (z - bottom);
      const S high = z + radius - top;
      // Written so that NaN positions count as escaped too.
      escaped |= !(low < radius && high < radius);
      const int plate = low > 0 ? 0 : 1;
      const S up = plate == 0 ? S(1) : S(-1);
      const S overlap = plate == 0 ? low : high;
      const bool deeper = overlap > deepest_overlap;  // false for NaN
      deepest_overlap = deeper ? overlap : deepest_overlap;
      deepest = deeper ? found[m] : deepest;
      deepest_plate = deeper ? plate : deepest_plate;
      ContactResult<S> contact{};
      plate_law.template apply<rotates, Record>(up, overlap, v + 3 * i, w ? w + 3 * i : nullptr,
                                                plate_speed, contact);
      for (int c = 0; c < 3; ++c) a[3 * i + c] += contact.force[c];
      if constexpr (rotates) {
        for (int c = 0; c < 3; ++c) alpha[3 * i + c] += contact.spin_up[c];
      }
      if constexpr (Record) {
        // F·v(t) dt, with v(t) the full-step velocity the coming half kick gives, is exactly
        // the kinetic energy this force adds over the two half kicks around its evaluation.
        S full[3];
        for (int c = 0; c < 3; ++c) full[c] = v[3 * i + c] + half * a[3 * i + c];
        if constexpr (has_gravity) full[2] -= half * gravity_.acceleration;
        S p = contact.force[0] * full[0] + contact.force[1] * full[1] +
              contact.force[2] * full[2];
        if constexpr (rotates) {
          const S inertia = sigma * sigma / 10;  // I / m
          for (int c = 0; c < 3; ++c) {
            p += inertia * contact.spin_up[c] * (w[3 * i + c] + half * alpha[3 * i + c]);
          }
        }
        const S done = p * dt_;
        work[plate] += done;
        // Thread 0 hands its own to the probe at once, the others to their copies of it, or,
        // for a probe that cannot add copies, to thread 0 after the step (in thread order):
        // no probe is required to take calls from two threads.
        if (t == 0) {
          probe_.add_plate_work(Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done);
        } else if constexpr (probe_merges) {
          team_->thread_probes[std::size_t(t - 1)].add_plate_work(
              Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done);
        } else {
          tally.records.push_back({Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done});
        }
        drive += contact.force[2] * plate_speed * dt_;
        lost_normal += contact.dissipated_normal * dt_;
        if constexpr (shears) lost_tangential += contact.dissipated_tangential * dt_;
      }
    }
    tally.escaped = escaped;
    tally.plate_overlap = deepest_overlap;
    tally.plate_sphere = deepest;
    tally.plate = deepest_plate;
    if constexpr (Record) {
      tally.work[0] = work[0];
      tally.work[1] = work[1];
      tally.drive = drive;
      tally.lost_normal = lost_normal;
      tally.lost_tangential = lost_tangential;
    } else {
      (void)half;
    }
    if constexpr (Kick != no_kick) {
      const S h = Kick == half_kick ? half : dt_;
      if constexpr (Kick == half_kick) {
        S fall = S(0);
        if constexpr (has_gravity) fall = h * gravity_.acceleration;
        kick_pass(n, v + 3 * begin, a + 3 * begin, w ? w + 3 * begin : nullptr,
                  alpha ? alpha + 3 * begin : nullptr, h, fall);
      } else {
        const std::array<bool, 2> moved = kick_drift_range(begin, end, h, t);
        tally.moved_beyond_skin = moved[0];
        tally.moved_beyond_margin = moved[1];
      }
    }
  }

  // flags[i] = 1 if sphere i overlaps a plate or its height is NaN, else 0.
  static void flag_plate_contacts(Index n, const S* __restrict x, std::uint8_t* __restrict flags,
                                  S radius, S bottom, S top) {
    for (Index i = 0; i < n; ++i) {
      const S z = x[3 * i + 2];
      const S low = radius - (z - bottom);
      const S high = z + radius - top;
      flags[i] = std::uint8_t(!(low <= 0) | !(high <= 0));
    }
  }

  // The deepest contact of the force pass just done, from the threads' findings in thread
  // order (strict comparisons: the first of equals, as one thread finds it): kept if the
  // deepest so far, refused if deeper than the limit.
  void note_deepest(bool starting) {
    S pair_r2 = std::numeric_limits<S>::infinity();
    std::int32_t pair = -1;
    int pair_owner = 0;
    S plate_overlap = 0;
    const SphereTally* plate_owner = nullptr;
    for (const SphereTally& tally : tallies_) {
      if (tally.pair_r2 < pair_r2) {
        pair_r2 = tally.pair_r2;
        pair = tally.pair;
        pair_owner = int(&tally - tallies_.data());
      }
      if (tally.plate_overlap > plate_overlap) {
        plate_overlap = tally.plate_overlap;
        plate_owner = &tally;
      }
    }
    const S sigma = slab_.diameter;
    const S pair_depth = pair >= 0 ? (sigma - std::sqrt(pair_r2)) / sigma : S(0);
    const S plate_depth = plate_overlap / sigma;
    const S depth = std::max(pair_depth, plate_depth);
    if (!(depth > deepest_.depth) && !(depth > options_.overlap_limit)) return;
    OverlapRecord<S> found{.depth = depth, .time = time_};
    if (pair_depth >= plate_depth) {
      // The list's pair indices are valid until the next refresh_lists.
      const Index i = user_index(candidates(pair_owner).firsts()[std::size_t(pair)]);
      const Index j = user_index(candidates(pair_owner).seconds()[std::size_t(pair)]);
      found.sphere = std::min(i, j);
      found.other = std::max(i, j);
    } else {
      found.sphere = user_index(plate_owner->plate_sphere);
      found.plate = plate_owner->plate;
    }
    if (depth > deepest_.depth) deepest_ = found;
    if (depth > options_.overlap_limit) throw_too_deep(found, starting);
  }

  [[noreturn]] void throw_too_deep(const OverlapRecord<S>& contact, bool starting) const {
    const std::string who =
        contact.plate < 0
            ? "spheres " + std::to_string(contact.sphere) + " and " +
                  std::to_string(contact.other) + " overlap"
            : "sphere " + std::to_string(contact.sphere) + " overlaps the " +
                  (contact.plate == 0 ? "bottom plate" : "lid");
    const std::string depth = " by " + detail::format_value(contact.depth) + " diameters";
    const std::string limit = "overlap_limit = " + detail::format_value(options_.overlap_limit);
    if (starting) {
      throw ParameterError("positions", "granlayer: parameter 'positions': " + who + depth +
                                            " at the start; allowed: up to " + limit);
    }
    throw RuntimeError("granlayer: " + who + depth + " at t = " +
                       detail::format_value(contact.time) + ", deeper than " + limit +
                       ": the linear spring-dashpot law holds for small overlaps only. Raise the "
                       "stiffness (" +
                       (contact.plate < 0 ? "young" : "wall_young") +
                       "), lower the impact speeds, or raise overlap_limit (at most 1)");
  }

  [[noreturn]] void throw_escaped() const {
    const S bottom = plates_.offset(time_);
    for (Index i = 0; i < particles_.size(); ++i) {
      const S z = particles_.positions()(2, i);
      if (!(z > bottom && z < bottom + slab_.height)) {
        throw RuntimeError("granlayer: sphere " + std::to_string(user_index(i)) +
                           " left the plates at t = " +
                           detail::format_value(time_) + " (z = " + detail::format_value(z) +
                           ", plates at " + detail::format_value(bottom) + " and " +
                           detail::format_value(bottom + slab_.height) +
                           "): the contacts are too soft for the forcing, or dt too large");
      }
    }
    throw RuntimeError("granlayer: a sphere left the plates at t = " +
                       detail::format_value(time_));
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
  std::vector<SphereTally> tallies_;
  // On several threads: the team's state (Team above), on the heap.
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

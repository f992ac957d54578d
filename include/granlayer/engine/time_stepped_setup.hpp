#pragma once
/// \file
/// What a time-stepped scene is set up from: the policies (SoftSpherePolicies), the time step
/// and list options, the set-up aggregate that names every part (TimeSteppedSetup), and the
/// records a run keeps (OverlapRecord, the energy accounts).

#include <cstdint>
#include <type_traits>

#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/store/particle_store.hpp"

namespace granlayer {

/// How the threads of a time-stepped engine share the layer (TimeStepOptions::thread_shares).
enum class ThreadShares : std::uint8_t {
  /// Bands of about as many spheres each. The same thread count gives the same numbers, bit for
  /// bit, run after run, and a run restarted from a checkpoint goes on as if never stopped.
  equal,
  /// Bands sized anew at every Verlet rebuild by how fast each thread got through its own
  /// since the last: a faster core gets more spheres (hybrid processors, virtual machines
  /// whose cores run at unequal speeds). Results agree with `equal` to rounding, but where
  /// the bands end, hence the order of the sums at their edges, follows the timing: runs are
  /// not repeatable bit for bit, restarts included.
  by_speed,
};

/// Time step and neighbour-list settings.
template <class S = double>
struct TimeStepOptions {
  /// k in dt = t_c / k, with t_c the shorter binary contact time; >= 2. The default 50 is the
  /// paper's resolution; docs/accuracy.md shows what other values cost and give.
  S steps_per_contact = S(50);
  /// Verlet skin in units of the sphere diameter, [0, 2]: the list built from cells holds the
  /// pairs closer than (1 + skin) σ.
  S skin = S(0.3);
  /// Margin of the near list in diameters, [0, skin]: the pairs of the Verlet list closer than
  /// (1 + near_margin) σ, refreshed from it whenever a sphere has moved half the margin. The
  /// contact search scans only these. 0 or >= skin turns the near list off.
  S near_margin = S(0.05);
  /// Threads that share the work (1 unless built with OpenMP), >= 1. With more than one, each
  /// owns a band of the layer and the spheres in it, renumbered at every rebuild of the
  /// Verlet list (engine/detail/spatial_shares.hpp); what the engine shows stays in the
  /// user's order.
  int threads = 1;
  /// How several threads share the layer: equal bands (the default) or bands sized by each
  /// thread's measured speed (see ThreadShares). Ignored on one thread.
  ThreadShares thread_shares = ThreadShares::equal;
  /// Deepest overlap allowed, in diameters, (0, 1]. The linear spring is a law for small
  /// overlaps: a contact deeper than this stops the run with a RuntimeError naming it. The
  /// paper's vibrated layer reaches 0.08, at the rising bottom plate (docs/accuracy.md): the
  /// default leaves it a margin of 1.8.
  S overlap_limit = S(0.15);

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(steps_per_contact, skin, near_margin, threads, thread_shares, overlap_limit);
  }
};

/// The deepest contact an engine has seen (TimeSteppedEngine::largest_overlap).
template <class S>
struct OverlapRecord {
  S depth = S(0);     ///< Overlap in diameters: σ − |r_ij| between spheres, the sphere's reach
                      ///< past the plate's surface at a plate; 0 until a contact is seen.
  S time = S(0);      ///< When (time units).
  Index sphere = -1;  ///< The sphere; of a pair, the lower index. −1 until a contact is seen.
  Index other = -1;   ///< The other sphere of a pair; −1 for a plate contact.
  int plate = -1;     ///< The plate, 0 bottom and 1 lid; −1 for a pair.

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(depth, time, sphere, other, plate);
  }
};

/// Energy bookkeeping per unit sphere mass (length²/time²), kept when the probe is active.
template <class S>
struct SoftEnergyAccounts {
  S plate_work[2] = {S(0), S(0)};  ///< Σ (F·v + τ·ω) dt of plate 0 (bottom) and 1 (lid).
  S drive_work = S(0);             ///< Σ F·v_plate dt: what the plates' motion supplied.
  S dissipated_pair_normal = S(0);
  S dissipated_pair_tangential = S(0);
  S dissipated_plate_normal = S(0);
  S dissipated_plate_tangential = S(0);
  S elapsed = S(0);  ///< Simulated time these sums cover (since the last reset).

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(plate_work, drive_work, dissipated_pair_normal, dissipated_pair_tangential,
            dissipated_plate_normal, dissipated_plate_tangential, elapsed);
  }
};

/// The same, for a scene with a forcing: what its kicks put in besides.
template <class S>
struct KickedSoftEnergyAccounts : SoftEnergyAccounts<S> {
  /// Σ (Δv·v + |Δv|²/2) over the kicked spheres: what the pair kicks put in (file comment).
  S injected_by_kicks = S(0);

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    SoftEnergyAccounts<S>::visit_state(archive);
    archive(injected_by_kicks);
  }
};

namespace detail {
struct NoAccounts {};
/// In place of a random generator when nothing draws from one.
struct NoRandom {};
/// A policy set's `forcing`; NoForcing for one that names none (written before the slot was).
template <class Policies>
struct forcing_of {
  using type = NoForcing;
};
template <class Policies>
  requires requires { typename Policies::forcing; }
struct forcing_of<Policies> {
  using type = typename Policies::forcing;
};
}  // namespace detail

/// The parts of a time-stepped scene. The defaults are the paper's vibrated layer: rough
/// rotating spheres, plates vibrated sinusoidally, gravity, no energy probe, no forcing beyond
/// the plates. A scene changes only what differs:
/// `struct Probed : SoftSpherePolicies<> { using probe = PlateWorkMap<>; };`.
template <class S = double>
struct SoftSpherePolicies {
  using store = RoughSphereStore<S>;  ///< RoughSphereStore (spin) or SoftSphereStore (none)
  using collision = SpringDashpot<S>;  ///< a ContactForceModel: SpringDashpot, SmoothSpringDashpot
  using plates = VibratedPlates<S>;   ///< VibratedPlates or StillPlates
  using body_force = Gravity<S>;      ///< Gravity or NoGravity
  using probe = NoEnergyProbe;        ///< NoEnergyProbe, PlateWorkTotals or PlateWorkMap
  /// NoForcing, TimedKicks<GlobalKick> or TimedKicks<LocalKick>: kicks applied once per step
  /// (see the file comment). A forcing with local kicks draws partners from the Verlet list.
  using forcing = NoForcing;
};

/// Everything a time-stepped scene starts from, each part by name (designated initialisers,
/// in this order); what a scene leaves out takes its default:
/// `{.geometry = slab, .particles = spheres, .collision = SpringDashpot<>::paper()}`.
template <class Policies = SoftSpherePolicies<>>
struct TimeSteppedSetup {
  using S = typename Policies::store::scalar_type;
  Slab<S> geometry;                    ///< The slab between the plates.
  typename Policies::store particles;  ///< The spheres: positions, velocities (and spins).
  typename Policies::collision collision{};  ///< The contact law; validated, so it must be set.
  TimeStepOptions<S> options{};              ///< dt, lists, threads, overlap limit.
  typename detail::forcing_of<Policies>::type forcing{};  ///< Kicks in the bulk, if any.
  typename Policies::plates plates{};          ///< Vibrated or still plates.
  typename Policies::body_force body_force{};  ///< Gravity or NoGravity.
  typename Policies::probe probe{};            ///< The plates' energy input, if measured.
  std::uint64_t seed = 1;  ///< Seeds the forcing's random generator (unused without one).
};

}  // namespace granlayer

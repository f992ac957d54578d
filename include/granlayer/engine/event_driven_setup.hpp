#pragma once
/// \file
/// What an event-driven scene is set up from: the policies (HardSpherePolicies), the engine's
/// options, the set-up aggregate that names every part (EventDrivenSetup), and the records a
/// run keeps (EventCounts, EventDrivenEnergyAccounts).

#include <concepts>
#include <cstdint>
#include <limits>

#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/dissipation/inelastic.hpp"
#include "granlayer/engine/event_queue.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/store/sphere_kinds.hpp"

namespace granlayer {

/// Settings of the event-driven engine that are not physics.
struct EventDrivenOptions {
  /// TC model duration (engine time units, >= 0; 0 switches it off): a collision within this
  /// time of either sphere's previous collision is elastic. With gravity or moving plates it
  /// is also the shortest hop of a sphere resting on a plate, and must be > 0.
  double tc_duration = 0;
  /// Events between clock rebases, >= 1.
  std::int64_t rebase_interval = std::int64_t(1) << 22;
  /// Skin of the shell neighbour lists, in diameters (ShellLists only; see ShellListOptions).
  double skin = 0.3;
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(tc_duration, rebase_interval, skin);
  }

  /// Throws ParameterError naming the first setting out of range; with the `resting_rule`
  /// (gravity or moving plates) tc_duration must be > 0.
  void validate(bool resting_rule) const {
    if (resting_rule) {
      require_in_range("tc_duration", tc_duration, std::numeric_limits<double>::min(),
                       std::numeric_limits<double>::max(),
                       "(0, inf) with gravity or moving plates (the resting rule's hop)");
    } else {
      require_in_range("tc_duration", tc_duration, 0.0, std::numeric_limits<double>::max(),
                       "[0, inf)");
    }
    require_in_range<std::int64_t>("rebase_interval", rebase_interval, 1,
                                   std::numeric_limits<std::int64_t>::max(), "[1, 2^63)");
  }
};

/// The policies of an event-driven scene. Derive and override only what differs:
/// `struct Measured : HardSpherePolicies { using observer = CollisionalPressure; };`
/// The defaults are the fastest measured at the paper's densities (docs/performance.md):
/// shell lists win from ρ ≈ 0.4 on (cell lists in dilute gases), the calendar queue beats the
/// heap.
struct HardSpherePolicies {
  using collision = HardSphereCollision<double>;  ///< an ImpulsiveCollision
  using neighbors = ShellLists;             ///< ShellLists or CellCrossing
  using forcing = NoForcing;                ///< an EventForcing
  using dissipation = InelasticCollisions;  ///< a DissipationPolicy
  using observer = NoObserver;              ///< told of every velocity change
  using queue = DefaultEventQueue;          ///< a ParticleEventQueue (CalendarQueue)
  using plates = StillPlates<double>;       ///< StillPlates or VibratedPlates (slab only)
  using body_force = NoGravity;             ///< NoGravity or Gravity<double> (slab only)
  using probe = NoEnergyProbe;              ///< NoEnergyProbe, PlateWorkTotals or PlateWorkMap
  using sizes = EqualSpheres;               ///< EqualSpheres or MixedSpheres (a mixture)
};

/// What happened in a run so far.
struct EventCounts {
  std::int64_t collisions = 0;       ///< sphere–sphere collisions
  std::int64_t wall_collisions = 0;  ///< sphere–plate collisions
  std::int64_t cell_crossings = 0;   ///< neighbour-region exits (cells or shells)
  std::int64_t stale = 0;            ///< predictions found out of date when due
  std::int64_t elastic_by_tc = 0;    ///< collisions made elastic by the TC model
  std::int64_t lifted = 0;           ///< plate collisions sent off by the resting rule
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(collisions, wall_collisions, cell_crossings, stale, elastic_by_tc, lifted);
  }
  /// Every event taken from the queue.
  [[nodiscard]] std::int64_t events() const {
    return collisions + wall_collisions + cell_crossings + stale;
  }
};

/// Energy put in by the forcing and taken out by dissipation (inelastic collisions or the
/// sink) since the last start_measurement(), in the scene's mass unit (unit mass for spheres
/// all alike). Kept only when the scene has a
/// forcing, moving plates or gravity (keeps_energy_accounts); zero otherwise. The budget:
/// change of kinetic + potential energy = injected − dissipated + lifted.
struct EventDrivenEnergyAccounts {
  double injected = 0;    ///< by the forcing's kicks and the moving plates' work
  double dissipated = 0;  ///< by inelastic collisions (plate ones in the plate's frame)
  double lifted = 0;      ///< by the resting rule (engine/detail/event_driven_impacts.hpp)
  double since = 0;       ///< simulated time the accounts started
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(injected, dissipated, lifted, since);
  }
};

/// Everything an event-driven scene starts from, each part by name (designated initialisers,
/// in this order); what a scene leaves out takes its default:
/// `{.geometry = slab, .positions = r, .velocities = v, .collision = {.restitution = 0.9}}`.
template <class G, class Policies = HardSpherePolicies>
struct EventDrivenSetup {
  G geometry;                    ///< The box: Slab or PeriodicBox, lengths in diameters.
  Matrix3X<double> positions;    ///< 3 × N centres; no two spheres may overlap.
  Matrix3X<double> velocities;   ///< 3 × N.
  /// 3 × N angular velocities ω (1/time), for a rule whose spheres spin; left empty, they start
  /// without spin.
  Matrix3X<double> angular_velocities{};
  /// Each sphere's diameter, in (0, geometry.diameter] (a mixture: MixedSpheres only).
  ArrayX<double> diameters{};
  /// Each sphere's mass (MixedSpheres only); left empty, d³ (store/sphere_kinds.hpp).
  ArrayX<double> masses{};
  typename Policies::collision collision{};      ///< The collision rule and its parameters.
  EventDrivenOptions options{};                  ///< TC model, clock rebase, list skin.
  typename Policies::forcing forcing{};          ///< The energy input (NoForcing: none).
  typename Policies::dissipation dissipation{};  ///< Inelastic collisions or a global sink.
  typename Policies::plates plates{};            ///< Still or vibrated plates (slab only).
  typename Policies::body_force body_force{};    ///< NoGravity or Gravity (slab only).
  typename Policies::probe probe{};              ///< The plates' energy input, if measured.
  std::uint64_t seed = 1;  ///< Seeds the engine's random generator (the forcing's kicks).
};

}  // namespace granlayer

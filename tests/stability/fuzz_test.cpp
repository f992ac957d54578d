// Randomised scenes through both engines. Every scene the library accepts must run without
// breaking what holds for all scenes; every parameter drawn out of range must be refused with
// ParameterError. A failure names its scene: the parameters are CAPTUREd, and scene k of seed s
// is drawn from Random(s, k) alone, so it is the same whatever the number of scenes.
//
// Environment (small defaults, so that the file takes seconds):
//   GRANLAYER_FUZZ_SCENES  scenes per test case (default 100)
//   GRANLAYER_FUZZ_SEED    seed of the generator that draws them (default 1)
// e.g. `GRANLAYER_FUZZ_SCENES=2000 GRANLAYER_FUZZ_SEED=7 granlayer_stability_tests "[fuzz]"`.
//
// Event-driven scenes: slab or periodic box, N in [2, 300], densities up to near close packing,
// a tenth of the boxes just above the smallest side the neighbour scheme accepts (three
// diameters, or three list ranges), e and e_wall in (0, 1] with e = 1 and e ≈ 0.05 often, TC
// durations (0 included), cell crossings or shell lists with random skins, the calendar queue
// or the indexed heap, random clock-rebase intervals, and each forcing with each dissipation
// as the runners compose them (examples/runners/hard/hard_scene.hpp). They run by single
// events, by run_until (in pieces of an event budget) and by run_collisions; after each part
// a save and restore (the restored state's checks must pass) and check_invariants() (inside the
// plates, in the right cell or shell, no event in the past, no overlap), finite state and time
// non-decreasing; at the end the scene's conservation laws.
//
// Soft-sphere scenes (σ = m = 1): spinning or not, rough or smooth contacts set from (e, t_c),
// gravity on or off, vibrated or still plates, each energy probe, random steps per contact,
// skins, near margins and thread counts. They must stay finite and between the plates, and
// close their energy budget (with a probe) or keep their energy bounded (without).
//
// The policies are types, and each composition is one more instantiation of an engine: the
// full product (84) took 2½ minutes to compile in Release alone. The 14 compositions of the
// tables below instead pair every choice with every other at least once (for the probe: none
// or one), and everything that is a value is drawn afresh for each scene.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/make_forcing.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/xy_bins.hpp"
#include "support/fuzz_environment.hpp"

using namespace granlayer;

namespace {

constexpr double epsilon = std::numeric_limits<double>::epsilon();
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

Index scene_count() { return Index(granlayer::testing::fuzz_scenes()); }
using granlayer::testing::fuzz_seed;

// Independent streams of one seed: the scene's parameters, its start, its refusal.
enum Stream : std::uint64_t {
  hard_stream = 0,
  hard_start = 1,
  soft_stream = 2,
  soft_start = 3,
  refusal = 4
};
using granlayer::testing::chance;
using granlayer::testing::fuzz_stream;
double log_uniform(Random& random, double lo, double hi) {
  return lo * std::pow(hi / lo, random.uniform());
}
Index draw_count(Random& random, Index lo, Index hi) {
  return Index(std::llround(log_uniform(random, double(lo), double(hi) + 0.5)));
}
// (0, 1]: exactly 1 often, near 0.05 often (below the three-sphere collapse threshold
// 7 − 4√3 ≈ 0.072), else anywhere from 0.01.
double draw_restitution(Random& random) {
  const double u = random.uniform();
  if (u < 0.3) return 1.0;
  if (u < 0.45) return random.uniform(0.04, 0.06);
  return random.uniform(0.01, 1.0);
}

// Places n spheres at the density the box gives, or, where the layered lattice cannot hold
// them (close to close packing), in a box 2 % wider at a time.
template <class G>
Matrix3X<double> place(G& geometry, Index n, Random& random) {
  for (int attempt = 0;; ++attempt) {
    try {
      return lattice_placement(geometry, n, random);
    } catch (const RuntimeError&) {
      if (attempt == 50) throw;
      geometry.lx *= 1.02;
      geometry.ly *= 1.02;
      if constexpr (!PlateGeometry<G>) geometry.lz *= 1.02;
    }
  }
}

// Builds what `build` builds (the scene `scene`), which must throw ParameterError naming
// `parameter`.
template <class Scene, class Build>
void require_refused(const Scene& scene, const std::string& parameter, Build&& build) {
  // Messages captured inside `build` would outlive the exception: the scene is captured here.
  CAPTURE(scene, parameter);
  try {
    build();
    FAIL_CHECK("accepted");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == parameter);
  }
}

// ---------------------------------------------------------------------------------------------
// Event-driven scenes
// ---------------------------------------------------------------------------------------------

enum class HardForcing { none, global_kick, local_kick, hot_wall };
enum class HardDissipation { inelastic, global_sink };

// One composition of the event-driven engine's policies (and the geometry).
struct HardComposition {
  HardForcing forcing;
  HardDissipation dissipation;
  bool cells;  // CellCrossing, else ShellLists
  bool heap;   // IndexedHeap<4>, else the default CalendarQueue
  bool slab;   // Slab, else PeriodicBox
};
// Each forcing with each dissipation, neighbour scheme and queue (the kicks with each geometry
// too); each dissipation with each of those three; any two of those three in all four
// combinations; and the unforced gas with all of them. The hot wall needs plates. Columns:
// forcing, dissipation, cells (else shell lists), heap (else the calendar queue), slab (else
// the periodic box).
constexpr HardForcing unforced = HardForcing::none, global_kick = HardForcing::global_kick,
                      local_kick = HardForcing::local_kick, hot_wall = HardForcing::hot_wall;
constexpr HardDissipation inelastic = HardDissipation::inelastic,
                          global_sink = HardDissipation::global_sink;
constexpr std::array hard_compositions{
    HardComposition{unforced, inelastic, false, false, false},
    HardComposition{unforced, inelastic, true, true, true},
    HardComposition{global_kick, inelastic, false, false, true},
    HardComposition{local_kick, inelastic, false, true, true},
    HardComposition{hot_wall, inelastic, true, false, true},
    HardComposition{global_kick, global_sink, true, true, false},
    HardComposition{local_kick, global_sink, true, false, false},
    HardComposition{hot_wall, global_sink, false, true, true},
};

// What can be done to a valid start after placement, to see it refused.
enum class HardDamage {
  none,
  few_spheres,
  overlap,
  outside,
  nan_velocity,
  velocity_columns,
  small_box,
  thin_slab
};

struct HardDraw {
  std::uint64_t seed = 1;
  Index scene = 0;
  std::size_t composition = 0;  // into hard_compositions
  Index n = 0;
  double height = 1.75;  // slab gap
  double side = 0;       // L (the box is L × L × H, or a cube)
  double density = 0;
  double e = 1, e_wall = 1;
  double tc = 0;
  double skin = 0.2;
  std::int64_t rebase_interval = std::int64_t(1) << 22;
  double kick = 0.1;
  double kicks_per_collision = 1;
  std::int64_t events = 0;  // length of the run
  // For the refusal test: build the engine only, after this damage.
  bool build_only = false;
  HardDamage damage = HardDamage::none;

  [[nodiscard]] const HardComposition& c() const { return hard_compositions[composition]; }
};

std::ostream& operator<<(std::ostream& out, const HardDraw& d) {
  static const char* forcings[] = {"none", "global-kick", "local-kick", "hot-wall"};
  const HardComposition& c = d.c();
  out << "hard scene " << d.scene << " of GRANLAYER_FUZZ_SEED=" << d.seed << ": "
      << (c.slab ? "slab" : "periodic") << " n=" << d.n << " L=" << d.side;
  if (c.slab) out << " H=" << d.height;
  out << " density=" << d.density << " e=" << d.e << " e_wall=" << d.e_wall << " tc=" << d.tc
      << (c.cells ? " cells" : " lists") << " skin=" << d.skin << (c.heap ? " heap" : " calendar")
      << " rebase=" << d.rebase_interval << " forcing=" << forcings[int(c.forcing)]
      << " dissipation=" << (c.dissipation == global_sink ? "global-sink" : "inelastic")
      << " kick=" << d.kick << " per_collision=" << d.kicks_per_collision << " events=" << d.events;
  static const char* damages[] = {"none",         "few spheres",      "overlap",   "outside",
                                  "NaN velocity", "velocity columns", "small box", "thin slab"};
  if (d.damage != HardDamage::none) out << " damage=" << damages[int(d.damage)];
  return out;
}

// The smallest side the neighbour scheme accepts: three cells of one diameter, or three list
// ranges σ + 2 skin.
double minimum_side(const HardDraw& d) {
  return d.c().cells ? 3 * (1 + 1e-9) : 3 * (1 + 2 * d.skin);
}

HardDraw draw_hard(std::uint64_t seed, Index scene) {
  Random random = fuzz_stream(seed, scene, hard_stream);
  HardDraw d;
  d.seed = seed;
  d.scene = scene;
  d.composition = std::size_t(random.below(hard_compositions.size()));
  const HardComposition& c = d.c();
  d.height = chance(random, 0.5) ? 1.75 : random.uniform(1.05, 3.0);
  // Local kicks draw a partner from the neighbour lists: not so thin a shell that most spheres
  // have none (the engine then refuses to go on, RuntimeError).
  const double thinnest = c.forcing == local_kick ? 0.2 : 1e-3;
  d.skin = chance(random, 0.2) ? random.uniform(0.5, 1.0) : log_uniform(random, thinnest, 0.5);
  if (chance(random, 0.3)) d.rebase_interval = std::int64_t(draw_count(random, 1, 5000));
  // The runners' rules: the sink keeps collisions elastic; a forcing with inelastic
  // dissipation needs e < 1 somewhere, or it heats without bound.
  if (c.dissipation == global_sink) {
    d.e = d.e_wall = 1;
  } else {
    do {
      d.e = draw_restitution(random);
      d.e_wall = chance(random, 0.5) ? d.e : draw_restitution(random);
    } while (c.forcing != unforced && d.e == 1 && d.e_wall == 1);
  }
  if (d.e < 1 || d.e_wall < 1 || chance(random, 0.3)) {
    d.tc = chance(random, 0.2) ? 0.0 : log_uniform(random, 1e-7, 1e-3);
  }
  d.kick = log_uniform(random, 0.01, 0.5);
  d.kicks_per_collision = chance(random, 0.6) ? 1.0 : log_uniform(random, 0.1, 4.0);

  // Pair kicks need four spheres; local kicks need neighbours, so no very dilute gas.
  const bool kicked = c.forcing == global_kick || c.forcing == local_kick;
  const Index fewest = c.forcing == local_kick ? 16 : kicked ? 4 : 2;
  d.n = draw_count(random, fewest, 300);
  const double close = c.slab ? slab_close_packing(d.height).density : bulk_close_packing_density;
  const double low = c.forcing == local_kick ? 0.5 : 0.01;
  d.density =
      close * (chance(random, 0.3) ? random.uniform(0.85, 0.99) : random.uniform(low, 0.85));
  const double volume = double(d.n) / d.density;
  d.side = c.slab ? std::sqrt(volume / d.height) : std::cbrt(volume);
  if (d.side < minimum_side(d) || chance(random, 0.1)) {
    d.side = minimum_side(d) * (1 + log_uniform(random, 1e-9, 0.05));
    const double box = c.slab ? d.side * d.side * d.height : d.side * d.side * d.side;
    // At most the density drawn: small boxes dense or dilute.
    d.n = std::max(fewest, std::min(d.n, Index(d.density * box)));
  }
  d.events = std::int64_t(double(d.n) * random.uniform(20, 100));
  return d;
}

template <class Neighbors, class Queue, class F, class D>
struct HardFuzzPolicies : HardSpherePolicies {
  using neighbors = Neighbors;
  using queue = Queue;
  using forcing = F;
  using dissipation = D;
};

// What a part of a run left, for the checks. These are plain functions: Catch2's assertions
// in the templates would be compiled again for every composition.
struct HardState {
  double time = 0;
  bool finite = true;
  std::string broken;  // what check_invariants() found, or empty
};

template <class Engine>
HardState state_of(const Engine& engine) {
  HardState s{engine.time(),
              std::isfinite(engine.time()) && engine.positions().allFinite() &&
                  engine.velocities().allFinite(),
              {}};
  try {
    engine.check_invariants();
  } catch (const std::exception& error) {
    s.broken = error.what();
  }
  return s;
}

// A state saved mid-run restores: the checks of a restored state refuse no state a run reaches.
void require_restorable(const std::string& refusal) {
  INFO(refusal);
  REQUIRE(refusal.empty());
}

void require_sound(const HardState& s, double& last_time) {
  REQUIRE(s.time >= last_time);
  last_time = s.time;
  REQUIRE(s.finite);
  INFO(s.broken);
  REQUIRE(s.broken.empty());
}

struct HardEnd {
  double e0 = 0, e1 = 0;  // kinetic energy at the start and at the end
  double speed = 0;       // the largest at the end
  EventCounts counts;
  double injected = 0, dissipated = 0;        // the energy accounts (with a forcing)
  Vec3<double> drift = Vec3<double>::Zero();  // momentum change (hot wall: plus what it owes)
};

void check_conservation(const HardDraw& d, const HardEnd& end) {
  const HardComposition& c = d.c();
  const double changes = double(end.counts.collisions + end.counts.wall_collisions) + 1;
  // A few ulps per velocity change, with random signs.
  const double rounding = 64 * epsilon * std::sqrt(changes);
  CAPTURE(end.e0, end.e1, end.counts.collisions, end.counts.wall_collisions, end.counts.events());
  if (c.forcing == unforced) {
    if (d.e == 1 && d.e_wall == 1) {
      CHECK(std::abs(end.e1 / end.e0 - 1) < rounding);
    } else {
      CHECK(end.e1 <= end.e0 * (1 + rounding));
    }
  } else {
    CAPTURE(end.injected, end.dissipated);
    // In minus out is the change of kinetic energy, exactly up to the rounding of the sums
    // (a kick can take energy out, so either may be negative).
    CHECK(std::abs(end.injected - end.dissipated - (end.e1 - end.e0)) <
          1e-9 * (std::abs(end.injected) + std::abs(end.dissipated) + end.e0));
    if (c.dissipation == global_sink) CHECK(std::abs(end.e1 / end.e0 - 1) < 1e-10);
  }
  // Collisions and pair kicks conserve momentum (in the plane, between plates); the hot wall
  // owes at most one kick (left out with the sink, which scales what it owes); the sink scales
  // a momentum that starts at zero.
  if (c.forcing == hot_wall && c.dissipation == global_sink) return;
  const double bound = 64 * epsilon * (end.speed + 1) * (std::sqrt(6 * changes) + double(d.n));
  CAPTURE(end.drift.x(), end.drift.y(), end.drift.z());
  CHECK(end.drift.head<2>().norm() < bound);
  if (!c.slab) CHECK(std::abs(end.drift.z()) < bound);
}

template <class G, class Policies>
void run_hard(const G& geometry, const HardDraw& d, const Matrix3X<double>& r,
              const Matrix3X<double>& v) {
  using F = typename Policies::forcing;
  using D = typename Policies::dissipation;
  // The hot wall kicks at every plate collision and refuses another rate: it gets 1, whatever
  // was drawn (the draw stays, so that the fuzz sequence does).
  const double per_collision = std::is_same_v<F, HotWall> ? 1.0 : d.kicks_per_collision;
  EventDrivenEngine<G, Policies> engine(
      {.geometry = geometry,
       .positions = r,
       .velocities = v,
       .collision = {.restitution = d.e, .wall_restitution = d.e_wall},
       .options = {.tc_duration = d.tc, .rebase_interval = d.rebase_interval, .skin = d.skin},
       .forcing = make_forcing<F>(KickOptions{.kick = d.kick, .per_collision = per_collision}),
       .dissipation = D{},
       .seed = d.seed});
  if (d.build_only) return;
  HardEnd end;
  end.e0 = engine.kinetic_energy();
  const Vec3<double> p0 = engine.momentum();
  double last_time = engine.time();
  require_sound(state_of(engine), last_time);

  // Eight parts: single events; run_until over the time the events so far took (not where
  // collapse without TC could crowd endless events into it), in pieces of a budget of events
  // as the runners take it; run_collisions (not where a few spheres might never meet again).
  // After each, the state saved then restored must pass the checks of a restored state.
  const std::int64_t part = std::max<std::int64_t>(1, d.events / 8);
  const bool timed = d.tc > 0 || (d.e == 1 && d.e_wall == 1);
  for (int k = 0; k < 8; ++k) {
    const std::int64_t events_before = engine.counts().events();
    if (k % 3 == 1 && timed && engine.time() > 0) {
      const double rate = double(events_before) / engine.time();
      const double until = engine.time() + double(part) / rate;
      while (!engine.run_until(until, std::numeric_limits<std::int64_t>::max(), 1 + part / 5)) {
      }
    } else if (k % 3 == 2 && d.n >= 16 && engine.counts().collisions > 0) {
      engine.run_collisions(std::max<std::int64_t>(1, part / 4));
    } else {
      for (std::int64_t s = 0; s < part && engine.step(); ++s) {
      }
    }
    require_sound(state_of(engine), last_time);
    std::string refusal;
    try {
      StateWriter writer;
      engine.save(writer);
      StateReader reader(writer.bytes());
      (void)EventDrivenEngine<G, Policies>::restore(reader);
    } catch (const std::exception& error) {
      refusal = error.what();
    }
    require_restorable(refusal);
  }

  end.e1 = engine.kinetic_energy();
  end.speed = engine.velocities().colwise().norm().maxCoeff();
  end.counts = engine.counts();
  end.injected = engine.energy_accounts().injected;
  end.dissipated = engine.energy_accounts().dissipated;
  end.drift = engine.momentum() - p0;
  if constexpr (std::is_same_v<F, HotWall>) end.drift += engine.forcing().owed_kick();
  check_conservation(d, end);
}

template <HardForcing F>
using forcing_type =
    std::conditional_t<F == unforced, NoForcing,
                       std::conditional_t<F == global_kick, GlobalKick,
                                          std::conditional_t<F == local_kick, LocalKick, HotWall>>>;

template <HardComposition C>
void run_hard_composition(HardDraw& d) {
  using G = std::conditional_t<C.slab, Slab<>, PeriodicBox<>>;
  using Policies = HardFuzzPolicies<
      std::conditional_t<C.cells, CellCrossing, ShellLists>,
      std::conditional_t<C.heap, IndexedHeap<4>, CalendarQueue>, forcing_type<C.forcing>,
      std::conditional_t<C.dissipation == global_sink, GlobalSink, InelasticCollisions>>;
  G geometry;
  if constexpr (C.slab) {
    geometry = {.lx = d.side, .ly = d.side, .height = d.height};
  } else {
    geometry = {.lx = d.side, .ly = d.side, .lz = d.side};
  }
  Random random = fuzz_stream(d.seed, d.scene, hard_start);
  Matrix3X<double> r = place(geometry, d.n, random);
  d.side = geometry.lx;
  d.density = density_of(geometry, d.n);
  Matrix3X<double> v(3, d.n);
  thermal_velocities(v, 1.0, random);
  switch (d.damage) {
    case HardDamage::none:
      break;
    case HardDamage::few_spheres:
      r.conservativeResize(3, std::min<Index>(d.n, 1 + Index(random.below(3))));
      v.conservativeResize(3, r.cols());
      break;
    case HardDamage::overlap:  // sphere 1 closer than σ to sphere 0, at its height
      r.col(1) = r.col(0) + Vec3<double>(random.uniform(0, 0.999), 0, 0);
      break;
    case HardDamage::outside:  // sphere 0 inside a plate (its centre closer than σ/2)
      r(2, 0) = chance(random, 0.5) ? random.uniform(-1, 0.5 - 1e-9)
                                    : d.height - random.uniform(-1, 0.5 - 1e-9);
      break;
    case HardDamage::nan_velocity:
      v(Index(random.below(3)), Index(random.below(std::uint64_t(d.n)))) = not_a_number;
      break;
    case HardDamage::velocity_columns:
      v.conservativeResize(3, d.n + (chance(random, 0.5) ? 1 : -1));
      break;
    case HardDamage::small_box:
      geometry.lx = geometry.ly = minimum_side(d) * random.uniform(0.5, 0.999999);
      break;
    case HardDamage::thin_slab:
      if constexpr (C.slab) geometry.height = random.uniform(0.5, 0.999);
      break;
  }
  if (d.build_only) return run_hard<G, Policies>(geometry, d, r, v);
  CAPTURE(d);
  run_hard<G, Policies>(geometry, d, r, v);
}

template <std::size_t... I>
void run_hard_draw(HardDraw& d, std::index_sequence<I...>) {
  ((d.composition == I ? run_hard_composition<hard_compositions[I]>(d) : void()), ...);
}
void run_hard_draw(HardDraw& d) {
  run_hard_draw(d, std::make_index_sequence<hard_compositions.size()>());
}

// ---------------------------------------------------------------------------------------------
// Soft-sphere scenes
// ---------------------------------------------------------------------------------------------

enum class SoftStore { rough, unspun, smooth };  // spin + rough contacts, rough contacts, smooth
enum class SoftProbe { none, totals, map };

struct SoftComposition {
  SoftStore store;
  SoftProbe probe;
  bool vibrated;
  bool gravity;
};
// Every store with and without a probe, with both plate motions and with and without gravity;
// each of those with each other. Columns: store, probe, vibrated (else still), gravity.
constexpr std::array soft_compositions{
    SoftComposition{SoftStore::rough, SoftProbe::none, false, false},
    SoftComposition{SoftStore::rough, SoftProbe::map, true, true},
    SoftComposition{SoftStore::unspun, SoftProbe::none, false, true},
    SoftComposition{SoftStore::unspun, SoftProbe::totals, true, false},
    SoftComposition{SoftStore::smooth, SoftProbe::none, true, false},
    SoftComposition{SoftStore::smooth, SoftProbe::map, false, true},
};

enum class SoftDamage {
  none,
  outside,
  nan_position,
  thin_slab,
  small_box,
  overdamped,
  zero_young,
  negative_wall_damping
};

struct SoftDraw {
  std::uint64_t seed = 1;
  Index scene = 0;
  std::size_t composition = 0;  // into soft_compositions
  Index n = 0;
  double side = 0, height = 1.75, density = 0;
  double e = 1, e_wall = 1, tc = 0.01, tc_wall = 0.01;  // pair and plate contacts
  double shear = 0, wall_shear = 0;                     // γ_s, γ_sw (rough contacts)
  double peak_acceleration = 0, frequency = 1;          // A (2πν)² and ν of vibrated plates
  double g = 1;                                         // with gravity
  double bin = 1;                                       // of the map probe
  double steps_per_contact = 50, skin = 0.3, near_margin = 0.05;
  int threads = 1;
  double temperature = 1;  // initial kT/m; spins of the same order in units of 1/σ
  Index steps = 0;
  bool build_only = false;
  SoftDamage damage = SoftDamage::none;

  [[nodiscard]] const SoftComposition& c() const { return soft_compositions[composition]; }
};

std::ostream& operator<<(std::ostream& out, const SoftDraw& d) {
  static const char* stores[] = {"rough with spin", "rough contacts without spin", "smooth"};
  static const char* probes[] = {"none", "totals", "map"};
  const SoftComposition& c = d.c();
  out << "soft scene " << d.scene << " of GRANLAYER_FUZZ_SEED=" << d.seed << ": n=" << d.n
      << " L=" << d.side << " H=" << d.height << " density=" << d.density << " "
      << stores[int(c.store)] << " e=" << d.e << " tc=" << d.tc << " e_wall=" << d.e_wall
      << " tc_wall=" << d.tc_wall << " gamma_s=" << d.shear << " gamma_sw=" << d.wall_shear
      << (c.vibrated ? " vibrated" : " still") << " accel=" << d.peak_acceleration
      << " freq=" << d.frequency << " gravity=" << (c.gravity ? d.g : 0.0)
      << " probe=" << probes[int(c.probe)] << " bin=" << d.bin
      << " steps_per_contact=" << d.steps_per_contact << " skin=" << d.skin
      << " near_margin=" << d.near_margin << " threads=" << d.threads << " T=" << d.temperature
      << " steps=" << d.steps;
  static const char* damages[] = {
      "none",      "outside",    "NaN position", "thin slab",
      "small box", "overdamped", "zero Y",       "negative wall damping"};
  if (d.damage != SoftDamage::none) out << " damage=" << damages[int(d.damage)];
  return out;
}

// The Verlet list's cell grid needs two list ranges per side (the near list's grid is sized by
// the smaller of margin and skin, so it never needs more).
double minimum_side(const SoftDraw& d) { return 2 * (1 + d.skin); }

SoftDraw draw_soft(std::uint64_t seed, Index scene) {
  Random random = fuzz_stream(seed, scene, soft_stream);
  SoftDraw d;
  d.seed = seed;
  d.scene = scene;
  d.composition = std::size_t(random.below(soft_compositions.size()));
  d.e = draw_restitution(random);
  d.e_wall = chance(random, 0.5) ? d.e : draw_restitution(random);
  // Contact times short enough that no push of the plates or of the layer comes near half a
  // diameter of overlap (speeds here are a few σ/time, accelerations up to 50).
  d.tc = log_uniform(random, 0.003, 0.03);
  d.tc_wall = chance(random, 0.5) ? d.tc : log_uniform(random, 0.003, 0.03);
  if (d.c().store != SoftStore::smooth) {
    d.shear = chance(random, 0.2) ? 0.0 : log_uniform(random, 0.1, 0.5) / d.tc;
    d.wall_shear = chance(random, 0.2) ? 0.0 : log_uniform(random, 0.1, 0.5) / d.tc_wall;
  }
  d.frequency = random.uniform(1, 4);
  d.peak_acceleration = random.uniform(0, 40);
  d.g = random.uniform(0.5, 10);
  d.steps_per_contact = chance(random, 0.2) ? 50.0 : random.uniform(8, 80);
  d.skin = chance(random, 0.1) ? 0.0 : random.uniform(0.02, 1.0);
  const double u = random.uniform();
  d.near_margin = u < 0.2 ? 0.0 : d.skin * (u < 0.3 ? random.uniform(1, 2) : random.uniform(0, 1));
  d.threads = chance(random, 0.5) ? 1 : 2;
  d.temperature = log_uniform(random, 1e-3, 1.0);
  d.height = chance(random, 0.5) ? 1.75 : random.uniform(1.1, 3.0);
  d.n = draw_count(random, 2, 300);
  d.density = slab_close_packing(d.height).density *
              (chance(random, 0.3) ? random.uniform(0.85, 0.99) : random.uniform(0.01, 0.85));
  d.side = std::sqrt(double(d.n) / (d.density * d.height));
  if (d.side < minimum_side(d) || chance(random, 0.1)) {
    d.side = minimum_side(d) * (1 + log_uniform(random, 1e-9, 0.05));
    d.n = std::max<Index>(2, std::min(d.n, Index(d.density * d.side * d.side * d.height)));
  }
  d.bin = random.uniform(0.2, 1.0) * d.side;
  d.steps = draw_count(random, 100, 1500);
  return d;
}

template <class Store, class Contact, class PlatesT, class BodyForce, class ProbeT>
struct SoftFuzzPolicies {
  using store = Store;
  using collision = Contact;
  using plates = PlatesT;
  using body_force = BodyForce;
  using probe = ProbeT;
};

template <class Contact>
Contact make_contacts(const SoftDraw& d) {
  NormalContact<> sphere = contact_from_restitution(d.e, d.tc, ContactPartner::sphere);
  NormalContact<> plate = contact_from_restitution(d.e_wall, d.tc_wall, ContactPartner::plate);
  if (d.damage == SoftDamage::overdamped) sphere.damping = 2 * std::sqrt(sphere.young / 2) * 1.01;
  if (d.damage == SoftDamage::zero_young) sphere.young = 0;
  if (d.damage == SoftDamage::negative_wall_damping) plate.damping = -1;
  if constexpr (Contact::has_shear) {
    return {.sphere = sphere, .shear = d.shear, .plate = plate, .plate_shear = d.wall_shear};
  } else {
    return {.sphere = sphere, .plate = plate};
  }
}

// As for the event-driven scenes: the templates run, plain functions check.
struct SoftState {
  Index steps = 0;
  bool finite = true;
  double lowest = 0, highest = 0;  // sphere centres, above the bottom plate
};

void require_sound(const SoftDraw& d, const SoftState& s, Index steps) {
  REQUIRE(s.steps == steps);
  REQUIRE(s.finite);
  // Centres stay between the plates, overlapping them by far less than a radius.
  CHECK(s.lowest > 0.25);
  CHECK(s.highest < d.height - 0.25);
}

struct SoftEnd {
  double e0 = 0, change = 0;  // kinetic + gravitational + pair elastic energy: start, change
  double largest = 0;         // the energy in play, the largest seen
  double w0 = 0, w1 = 0;      // plate elastic energy at the start and at the end
  double dt = 0, time = 0;
  double speed0 = 0, speed = 0;  // the largest speed at the start and at the end
  bool probing = false;
  SoftEnergyAccounts<double> accounts;
  double probe_work[2] = {0, 0};  // what the probe heard of each plate
};

void check_budget(const SoftDraw& d, const SoftEnd& end) {
  const SoftComposition& c = d.c();
  const double k = d.steps_per_contact;
  // Verlet's energy fluctuates at O((ω dt)²) relative to the energy in play: below 2.5/k² for
  // binary contacts (the elastic gas of tests/physics/soft_sphere_test.cpp), and a packing's
  // stiffest modes are up to √(z/2) ≈ 2.4 times faster (z ≤ 12 contacts): 15/k², doubled.
  const double fluctuation = 30 / (k * k) * end.largest + 1e-12 * end.largest;
  CAPTURE(end.e0, end.change, end.largest);
  if (end.probing) {
    const auto& a = end.accounts;
    const double pairs = a.dissipated_pair_normal + a.dissipated_pair_tangential;
    const double plates_lost = a.dissipated_plate_normal + a.dissipated_plate_tangential;
    const double plate_work = a.plate_work[0] + a.plate_work[1];
    CAPTURE(plate_work, a.drive_work, pairs, plates_lost);
    REQUIRE(a.elapsed > 0);
    // The budgets of tests/physics/soft_sphere_test.cpp ("Plate work balances ..."): the
    // dashpots' losses are sampled at half-step velocities, an O(dt) error relative to the
    // energy that passes through the contacts, the larger the faster the damping: dt times
    // the fastest rate, of the normal motion (−ln e / t_c, pair or plate) or of the slip
    // (at most 7 γ_s between spinning spheres, 3.5 γ_sw at a plate), or dt / t_c = 1/k. Over
    // 12000 scenes (6000 with a probe) the residual stayed below half this tolerance.
    const double throughput = pairs + plates_lost + std::abs(plate_work) + std::abs(a.drive_work);
    const double rate = end.dt * std::max({-std::log(d.e) / d.tc, -std::log(d.e_wall) / d.tc_wall,
                                           7 * d.shear, 3.5 * d.wall_shear});
    const double tolerance = 2 * (rate + 1 / k) * throughput + fluctuation;
    CHECK(std::abs(plate_work - end.change - pairs) < tolerance);
    const double drive = a.drive_work - (end.change + end.w1 - end.w0) - pairs - plates_lost;
    CHECK(std::abs(drive) < tolerance);
    // The probe hears the work the accounts keep.
    for (int plate = 0; plate < 2; ++plate) {
      CHECK(std::abs(end.probe_work[plate] - a.plate_work[plate]) <= 1e-9 * throughput);
    }
  } else if (!c.vibrated) {
    // Still plates supply nothing: the energy can only fall, but for Verlet's fluctuation.
    CHECK(end.change < fluctuation);
  } else {
    // Moving plates: no speed beyond what the plates and gravity can have given.
    const double plate_speed = d.peak_acceleration / (2 * std::numbers::pi * d.frequency);
    const double fall = c.gravity ? d.g * end.time : 0.0;
    CHECK(end.speed < 10 * (end.speed0 + plate_speed + fall) + 1);
  }
}

template <class Engine>
double soft_energy(const Engine& engine) {
  return engine.kinetic_energy() + engine.potential_energy() + engine.pair_elastic_energy();
}

template <class Policies>
void run_soft(const SoftDraw& d, const Slab<>& slab, const typename Policies::store& store) {
  using Engine = TimeSteppedEngine<Policies>;
  using Probe = typename Policies::probe;
  typename Policies::plates plates{};
  if constexpr (Engine::plates_move) {
    plates = VibratedPlates<>::from_acceleration(d.peak_acceleration, d.frequency, 1.0);
  }
  typename Policies::body_force gravity{};
  if constexpr (Engine::has_gravity) gravity.acceleration = d.g;
  Probe probe = [&] {
    if constexpr (std::is_same_v<Probe, PlateWorkMap<>>) {
      return PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, std::min(d.bin, slab.lx)));
    } else {
      return Probe{};
    }
  }();
  Engine engine({.geometry = slab,
                 .particles = store,
                 .collision = make_contacts<typename Policies::collision>(d),
                 .options = {.steps_per_contact = d.steps_per_contact,
                             .skin = d.skin,
                             .near_margin = d.near_margin,
                             .threads = d.threads},
                 .plates = plates,
                 .body_force = gravity,
                 .probe = probe});
  if (d.build_only) return;
  SoftEnd end;
  end.e0 = soft_energy(engine);
  end.w0 = engine.plate_elastic_energy();
  end.speed0 = engine.particles().velocities().colwise().norm().maxCoeff();
  const double g0 = engine.potential_energy();
  // The energy in play: kinetic and elastic, and what gravity has exchanged.
  const auto in_play = [&] {
    return engine.kinetic_energy() + engine.pair_elastic_energy() + engine.plate_elastic_energy() +
           std::abs(engine.potential_energy() - g0);
  };
  end.largest = in_play();
  const Index part = d.steps / 8;
  for (int p = 0; p < 8; ++p) {
    if (p == 7) {
      engine.run_for(double(part) * engine.dt());
    } else {
      engine.run(part);
    }
    const auto& particles = engine.particles();
    SoftState s{engine.steps(),
                particles.positions().allFinite() && particles.velocities().allFinite(),
                particles.positions().row(2).minCoeff() - engine.plate_offset(),
                particles.positions().row(2).maxCoeff() - engine.plate_offset()};
    if constexpr (Engine::rotates)
      s.finite = s.finite && particles.angular_velocities().allFinite();
    require_sound(d, s, (p + 1) * part);
    end.largest = std::max(end.largest, in_play());
  }
  end.change = soft_energy(engine) - end.e0;
  end.w1 = engine.plate_elastic_energy();
  end.dt = engine.dt();
  end.time = engine.time();
  end.speed = engine.particles().velocities().colwise().norm().maxCoeff();
  if constexpr (Engine::probing) {
    end.probing = true;
    end.accounts = engine.energy_accounts();
    const PlateWorkTotals<>* totals = nullptr;
    if constexpr (std::is_same_v<Probe, PlateWorkMap<>>) {
      totals = &engine.probe().totals();
    } else {
      totals = &engine.probe();
    }
    for (int plate = 0; plate < 2; ++plate) end.probe_work[plate] = totals->work(plate);
  }
  check_budget(d, end);
}

template <class Store>
Store soft_store(Slab<>& slab, SoftDraw& d) {
  Random random = fuzz_stream(d.seed, d.scene, soft_start);
  Store store(d.n);
  store.positions() = place(slab, d.n, random);
  d.side = slab.lx;
  d.density = density_of(slab, d.n);
  thermal_velocities(store.velocities(), d.temperature, random);
  if constexpr (Store::template has<field::AngularVelocity>) {
    for (Index i = 0; i < d.n; ++i) {
      for (int c = 0; c < 3; ++c) {
        store.angular_velocities()(c, i) = std::sqrt(d.temperature) * random.normal();
      }
    }
  }
  switch (d.damage) {
    case SoftDamage::outside:  // a centre at or beyond a plate
      store.positions()(2, Index(random.below(std::uint64_t(d.n)))) =
          chance(random, 0.5) ? -random.uniform() : d.height + random.uniform();
      break;
    case SoftDamage::nan_position:
      store.positions()(Index(random.below(3)), Index(random.below(std::uint64_t(d.n)))) =
          not_a_number;
      break;
    case SoftDamage::thin_slab:
      slab.height = random.uniform(0.5, 0.999);
      break;
    case SoftDamage::small_box:
      slab.lx = slab.ly = 2 * (1 + d.skin) * random.uniform(0.5, 0.999999);
      break;
    default:
      break;
  }
  return store;
}

template <SoftComposition C>
void run_soft_composition(SoftDraw& d) {
  using Store =
      std::conditional_t<C.store == SoftStore::rough, RoughSphereStore<>, SoftSphereStore<>>;
  using Contact =
      std::conditional_t<C.store == SoftStore::smooth, SmoothSpringDashpot<>, SpringDashpot<>>;
  using Probe = std::conditional_t<
      C.probe == SoftProbe::none, NoEnergyProbe,
      std::conditional_t<C.probe == SoftProbe::totals, PlateWorkTotals<>, PlateWorkMap<>>>;
  using Policies = SoftFuzzPolicies<Store, Contact,
                                    std::conditional_t<C.vibrated, VibratedPlates<>, StillPlates<>>,
                                    std::conditional_t<C.gravity, Gravity<>, NoGravity>, Probe>;
  Slab<> slab{.lx = d.side, .ly = d.side, .height = d.height};
  const Store store = soft_store<Store>(slab, d);
  if (d.build_only) return run_soft<Policies>(d, slab, store);
  CAPTURE(d);
  run_soft<Policies>(d, slab, store);
}

template <std::size_t... I>
void run_soft_draw(SoftDraw& d, std::index_sequence<I...>) {
  ((d.composition == I ? run_soft_composition<soft_compositions[I]>(d) : void()), ...);
}
void run_soft_draw(SoftDraw& d) {
  run_soft_draw(d, std::make_index_sequence<soft_compositions.size()>());
}

// ---------------------------------------------------------------------------------------------
// Parameters out of range: one at a time, in an otherwise valid scene
// ---------------------------------------------------------------------------------------------

double above_one(Random& random) { return 1 + log_uniform(random, 1e-12, 10); }
double below_zero(Random& random) { return -log_uniform(random, 1e-12, 10); }

void refuse_hard(std::uint64_t seed, Index scene) {
  HardDraw d = draw_hard(seed, scene);
  d.build_only = true;
  Random random = fuzz_stream(seed, scene, refusal);
  const HardComposition& c = d.c();
  const bool kicked = c.forcing == global_kick || c.forcing == local_kick;
  const auto refused = [&](const std::string& parameter) {
    require_refused(d, parameter, [&] { run_hard_draw(d); });
  };
  for (;;) {
    switch (random.below(17)) {
      case 0:
        d.e = 0;
        return refused("restitution");
      case 1:
        d.e = above_one(random);
        return refused("restitution");
      case 2:
        d.e = not_a_number;
        return refused("restitution");
      case 3:
        d.e_wall = chance(random, 0.5) ? 0.0 : above_one(random);
        return refused("wall_restitution");
      case 4:
        d.tc = chance(random, 0.8) ? below_zero(random) : std::numeric_limits<double>::infinity();
        return refused("tc_duration");
      case 5:
        d.rebase_interval = -std::int64_t(random.below(3));
        return refused("rebase_interval");
      case 6:
        if (c.cells) break;
        d.skin = chance(random, 0.5) ? 0.0 : above_one(random);
        return refused("skin");
      case 7:
        if (c.forcing == unforced) break;
        d.kick = chance(random, 0.5) ? 0.0 : below_zero(random);
        return refused("kick");
      case 8:
        if (!kicked) break;
        d.kicks_per_collision = chance(random, 0.5) ? 0.0 : below_zero(random);
        return refused("kicks_per_collision");
      case 9:
        if (!kicked) break;
        d.damage = HardDamage::few_spheres;
        return refused("n");
      case 10:
        if (d.n < 2) break;
        d.damage = HardDamage::overlap;
        return refused("positions");
      case 11:
        if (!c.slab) break;
        d.damage = HardDamage::outside;
        return refused("positions");
      case 12:
        d.damage = HardDamage::nan_velocity;
        return refused("positions");
      case 13:
        d.damage = HardDamage::velocity_columns;
        return refused("velocities");
      case 14:
        d.damage = HardDamage::small_box;
        return refused("lx");
      case 15:
        if (!c.slab) break;
        d.damage = HardDamage::thin_slab;
        return refused("height");
      default:
        d.tc = not_a_number;
        return refused("tc_duration");
    }
  }
}

void refuse_soft(std::uint64_t seed, Index scene) {
  SoftDraw d = draw_soft(seed, scene);
  d.build_only = true;
  Random random = fuzz_stream(seed, scene, refusal);
  const SoftComposition& c = d.c();
  const auto refused = [&](const std::string& parameter) {
    require_refused(d, parameter, [&] { run_soft_draw(d); });
  };
  for (;;) {
    switch (random.below(17)) {
      case 0:
        d.steps_per_contact = 2 - log_uniform(random, 1e-9, 5);
        return refused("steps_per_contact");
      case 1:
        d.skin = chance(random, 0.5) ? below_zero(random) : 2 + log_uniform(random, 1e-9, 5);
        return refused("skin");
      case 2:
        d.near_margin = chance(random, 0.5) ? below_zero(random) : 2 + log_uniform(random, 1e-9, 5);
        return refused("near_margin");
      case 3:
        d.threads = -int(random.below(3));
        return refused("threads");
      case 4:
        d.e = chance(random, 0.5) ? 0.0 : above_one(random);
        return refused("restitution");
      case 5:
        d.tc_wall = chance(random, 0.5) ? 0.0 : below_zero(random);
        return refused("contact_time");
      case 6:
        if (c.store == SoftStore::smooth) break;
        d.shear = below_zero(random);
        return refused("gamma_s");
      case 7:
        if (!c.vibrated) break;
        d.peak_acceleration = below_zero(random);
        return refused("gamma_accel");
      case 8:
        if (!c.vibrated) break;
        d.frequency = chance(random, 0.5) ? 0.0 : below_zero(random);
        return refused("frequency");
      case 9:
        if (!c.gravity) break;
        d.g = below_zero(random);
        return refused("gravity");
      case 10:
        d.damage = SoftDamage::outside;
        return refused("positions");
      case 11:
        d.damage = SoftDamage::nan_position;
        return refused("positions");
      case 12:
        d.damage = SoftDamage::thin_slab;
        return refused("height");
      case 13:
        d.damage = SoftDamage::small_box;
        return refused("lx");
      case 14:
        d.damage = SoftDamage::overdamped;
        return refused("gamma_n");
      case 15:
        d.damage = SoftDamage::zero_young;
        return refused("young");
      default:
        d.damage = SoftDamage::negative_wall_damping;
        return refused("wall_gamma_n");
    }
  }
}

}  // namespace

TEST_CASE("Random event-driven scenes keep the engine's invariants", "[fuzz][event_driven]") {
  const std::uint64_t seed = fuzz_seed();
  for (Index scene = 0; scene < scene_count(); ++scene) {
    HardDraw d = draw_hard(seed, scene);
    run_hard_draw(d);
  }
}

TEST_CASE("Random soft-sphere scenes stay finite, between the plates and on budget",
          "[fuzz][time_stepped]") {
  const std::uint64_t seed = fuzz_seed();
  for (Index scene = 0; scene < scene_count(); ++scene) {
    SoftDraw d = draw_soft(seed, scene);
    run_soft_draw(d);
  }
}

TEST_CASE("Random parameters out of range are refused with ParameterError, never run",
          "[fuzz][errors]") {
  const std::uint64_t seed = fuzz_seed();
  for (Index scene = 0; scene < scene_count(); ++scene) {
    refuse_hard(seed, scene);
    refuse_soft(seed, scene);
  }
}

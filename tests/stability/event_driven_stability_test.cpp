// The event-driven engine's hard cases: contacts at one instant, grazing and touching starts,
// inelastic collapse, a packing near jamming and a long run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "granlayer/engine/event_driven.hpp"
#include "support/event_driven_start.hpp"
#include "granlayer/geometry/close_packing.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/temperature.hpp"
#include "stability/elastic_slab_run.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinULP;
using stability::energy_rounding_bound;
using stability::epsilon;

namespace {

// Collisions per sphere and unit time over √T of a hard-sphere fluid at `density` (σ = m = 1),
// after Enskog with the Carnahan–Starling contact value χ: ω/√T = 4 √π ρ χ(η).
double enskog_rate_over_root_temperature(double density) {
  const double eta = packing_fraction(density);
  const double contact = (1 - eta / 2) / std::pow(1 - eta, 3);
  return 4 * std::sqrt(std::numbers::pi) * density * contact;
}

// Runs `collisions` more collisions; returns the collisions per sphere and unit time they took,
// over √T. T is taken at the start: in a cooling gas it only falls, so the ratio never exceeds
// its largest value within the run. Collisions that took no time at all are an infinite rate.
template <class Engine>
double collision_rate_over_root_temperature(Engine& engine, std::int64_t collisions) {
  const double temperature = granular_temperature(engine.velocities()).total;
  const double start = engine.time();
  const std::int64_t done = engine.counts().collisions;
  engine.run_collisions(collisions);
  const double duration = engine.time() - start;
  if (duration <= 0) return std::numeric_limits<double>::infinity();
  const double per_sphere = 2.0 * double(engine.counts().collisions - done) / double(engine.size());
  return per_sphere / (duration * std::sqrt(temperature));
}

// Free flights begun: every sphere whose velocity changed starts one.
std::int64_t flights(const EventCounts& counts) {
  return 2 * counts.collisions + counts.wall_collisions;
}

}  // namespace

TEMPLATE_TEST_CASE("three spheres meeting at one instant are all resolved",
                   "[event_driven][stability]", CellPolicies, ListPolicies) {
  // Two spheres hit a resting middle one from both sides at the same instant. Each collision
  // is processed in turn; afterwards no pair approaches and none overlaps, energy is conserved.
  // Three collisions at unit speeds round energy and momentum by a few ε each, positions below
  // 12 by 12ε: the tolerances leave a factor of ten and more.
  const PeriodicBox<> box{.lx = 12, .ly = 12, .lz = 12};
  Matrix3X<double> r(3, 3);
  Matrix3X<double> v(3, 3);
  r << 3, 6, 9, 6, 6, 6, 6, 6, 6;
  v << 1, 0, -1, 0, 0, 0, 0, 0, 0;
  EventDrivenEngine<PeriodicBox<>, TestType> engine(
      {.geometry = box, .positions = r, .velocities = v});
  const double e0 = engine.kinetic_energy();
  engine.run_until(3.0);
  CHECK(engine.counts().collisions >= 2);
  CHECK_THAT(engine.kinetic_energy(), WithinRel(e0, 1e-14));
  CHECK_THAT(engine.momentum().norm(), WithinAbs(0.0, 1e-14));
  CHECK(engine.largest_overlap() < 1e-12);
  engine.check_invariants();
}

TEMPLATE_TEST_CASE("grazing collisions deflect by the exact angle", "[event_driven][stability]",
                   CellPolicies, ListPolicies) {
  // Sphere 0 moves along x at unit speed past sphere 1 at rest with impact parameter b. At
  // contact the normal makes angle asin(b) with x, and the elastic rule gives sphere 1 the
  // normal component: speed cos(asin b) = √(1 − b²). As b → 1 the exchange vanishes smoothly;
  // beyond b = 1 there is no collision. Rounding: the contact time rests on the discriminant
  // D = 1 − b², which the rounding of |r|² ≈ 17 (half an ulp, 1.8e-15) shifts by up to 1e-3 of
  // itself at b = 1 − 1e-12; the contact's x-separation √D, hence the exchanged speed, is then
  // good to about 6e-10.
  const PeriodicBox<> box{.lx = 12, .ly = 12, .lz = 12};
  for (const double b : {0.5, 0.99, 0.999999, 1 - 1e-12, 1 + 1e-12}) {
    Matrix3X<double> r(3, 2);
    Matrix3X<double> v(3, 2);
    r << 2, 6, 6, 6 + b, 6, 6;
    v << 1, 0, 0, 0, 0, 0;
    EventDrivenEngine<PeriodicBox<>, TestType> engine(
        {.geometry = box, .positions = r, .velocities = v});
    engine.run_until(5.0);
    CAPTURE(b);
    const double expected = b < 1 ? std::sqrt(1 - b * b) : 0.0;
    CHECK_THAT(engine.velocities().col(1).norm(), WithinAbs(expected, 1e-9));
    CHECK_THAT(engine.kinetic_energy(), WithinRel(0.5, 1e-14));
    CHECK(engine.counts().collisions == (b < 1 ? 1 : 0));
  }
}

TEMPLATE_TEST_CASE("spheres touching each other or a plate at the start are handled",
                   "[event_driven][stability]", CellPolicies, ListPolicies) {
  // A pair exactly in contact and approaching collides at t = 0; a sphere exactly on the plate
  // moving into it bounces at t = 0; neither sticks or collides twice at the same instant.
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  Matrix3X<double> r(3, 3);
  Matrix3X<double> v(3, 3);
  r << 3, 4, 7, 5, 5, 5, 0.875, 0.875, 0.5;
  v << 1, -1, 0.2, 0, 0, 0.1, 0, 0, -1;
  EventDrivenEngine<Slab<>, TestType> engine({.geometry = slab, .positions = r, .velocities = v});
  engine.run_until(1e-9);
  CHECK(engine.counts().collisions == 1);
  CHECK(engine.counts().wall_collisions == 1);
  // Exact: the normals are axes and every product is of small integers.
  CHECK_THAT(engine.velocities()(0, 0), WithinULP(-1.0, 0));
  CHECK_THAT(engine.velocities()(2, 2), WithinULP(1.0, 0));
  engine.run_until(3.0);
  CHECK(engine.largest_overlap() < 1e-12);
  engine.check_invariants();
}

TEMPLATE_TEST_CASE("a cooling inelastic gas keeps advancing time with the TC model",
                   "[event_driven][stability]", CellPolicies, ListPolicies) {
  // e = 0.5 without energy input collapses: collision rates diverge in finite time unless
  // collisions within tc of a sphere's previous one are elastic. With tc, the run finishes its
  // collisions, time advances, energy only decreases (up to the rounding of elastic collisions,
  // 4ε of a pair's energy each, see energy_rounding_bound), and nothing overlaps. A tenth of the
  // start's energy is a loose mark: each inelastic collision per sphere takes (1 − e²)/3 = 1/4
  // of T (Haff's cooling, counted in collisions), and the run has 1000 collisions per sphere.
  const PeriodicBox<> box = cubic_box_for_density<double>(400, 0.5);
  auto engine = thermal_start<TestType>(box, 400, 24, {.restitution = 0.5}, {.tc_duration = 1e-4});
  const double e0 = engine.kinetic_energy();
  double last_time = engine.time();
  double last_energy = e0;
  for (int block = 0; block < 10; ++block) {
    engine.run_collisions(20000);
    CHECK(engine.time() > last_time);
    CHECK(engine.kinetic_energy() <= last_energy * (1 + 4 * epsilon * 20000));
    last_time = engine.time();
    last_energy = engine.kinetic_energy();
  }
  CHECK(engine.kinetic_energy() < 0.1 * e0);
  CHECK(engine.largest_overlap() < 1e-9);
  CHECK(engine.counts().elastic_by_tc > 0);
}

TEMPLATE_TEST_CASE("inelastic collapse at e = 0.3: the TC model keeps collision rates a dense fluid's",
                   "[event_driven][stability]", CellPolicies, ListPolicies) {
  // A dense gas (ρ = 0.9, η = 0.47) at e = 0.3 without energy input cools, clusters, and
  // without the TC model collapses: a cluster collides infinitely often in finite time and the
  // clock stalls. The bound on the collision rate: Enskog's ω = 4 n σ² χ √(πT) rises with
  // clustering through n χ, and no cluster is denser than close packing. Spheres all at fcc
  // density with the Carnahan–Starling contact value (χ = 36 at η = 0.74) would collide at
  // 361 √T, 11 times the start's 33 √T; clusters are colder than the gas around them, which
  // keeps their share of the rate lower still. The true contact value diverges at close
  // packing, so this is a scale, not a theorem: below it the run behaves as a dense fluid,
  // while collapse passes it as its rate diverges. t_c = 1e-4 is 1/300 of the starting time
  // between collisions, as Luding and McNamara ask, so it makes elastic only the rapid
  // collisions of a collapsing cluster (about 2 %).
  const double bound = enskog_rate_over_root_temperature(bulk_close_packing_density);
  constexpr Index n = 1000;
  constexpr std::int64_t block = 1000;
  const PeriodicBox<> box = cubic_box_for_density<double>(n, 0.9);
  auto engine = thermal_start<TestType>(box, n, 28, {.restitution = 0.3}, {.tc_duration = 1e-4});
  double last_time = engine.time();
  double last_energy = engine.kinetic_energy();
  double peak = 0;
  for (int b = 0; b < 200; ++b) {
    const double rate = collision_rate_over_root_temperature(engine, block);
    CAPTURE(b, rate, bound);
    CHECK(rate < bound);
    peak = std::max(peak, rate);
    CHECK(engine.time() > last_time);
    // Elastic collisions round a pair's energy by at most 4ε of it, and a pair has less than
    // all of it; inelastic ones lose far more than they round.
    CHECK(engine.kinetic_energy() <= last_energy * (1 + 4 * epsilon * double(block)));
    last_time = engine.time();
    last_energy = engine.kinetic_energy();
  }
  REQUIRE(engine.counts().collisions == 200 * block);
  CHECK(engine.positions().allFinite());
  CHECK(engine.velocities().allFinite());
  CHECK(engine.largest_overlap() < 1e-9);
  CHECK(engine.counts().elastic_by_tc > 0);
  CHECK_NOTHROW(engine.check_invariants());

  // The same scene without the TC model passes the bound within the same number of collisions
  // (measured: its clock stalls after 3–6·10⁴ of them, over five seeds).
  auto collapsing = thermal_start<TestType>(box, n, 28, {.restitution = 0.3});
  bool passed = false;
  int b = 0;
  for (; b < 200 && !passed; ++b) {
    passed = collision_rate_over_root_temperature(collapsing, block) > bound;
  }
  CAPTURE(b, peak);
  CHECK(passed);
  CHECK(collapsing.counts().elastic_by_tc == 0);
}

TEMPLATE_TEST_CASE("a slab at 99 % of close packing runs without overlap, drift or queue growth",
                   "[event_driven][stability]", CellPolicies, ListPolicies) {
  // At H = 1.75 close packing is the rhombic bilayer, ρ = 1.152; lattice_placement's densest
  // start is the square bilayer, which holds up to 8/7 (99.2 % of it). 512 = 2 × 16² spheres
  // fill every site, 1.001 diameters apart in plane: each sphere rattles in a cage with gaps of
  // 10⁻³, colliding about a thousand times per unit time.
  constexpr Index n = 512;
  constexpr std::int64_t collisions = 1'000'000;  // four thousand per sphere
  const Slab<> slab = square_slab_for_density<double>(n, 0.99 * slab_close_packing(1.75).density);
  auto engine = thermal_start<TestType>(slab, n, 26);
  const double e0 = engine.kinetic_energy();
  for (int b = 0; b < 10; ++b) {
    engine.run_collisions(collisions / 10);
    CHECK(engine.largest_overlap() < 1e-9);
  }
  REQUIRE(engine.counts().collisions == collisions);
  CHECK_NOTHROW(engine.check_invariants());
  const double energy_change = engine.kinetic_energy() / e0 - 1;
  const double energy_bound = energy_rounding_bound(collisions, n);
  INFO("relative energy change " << energy_change << ", bound " << energy_bound);
  CHECK(std::abs(energy_change) <= energy_bound);

  // The queue's work per collision. A velocity change makes stale the predictions aimed at that
  // sphere; every sphere holds one prediction, so on average at most one aims at any sphere:
  // about one stale event per free flight (measured: 0.12). A free flight shorter than a cell
  // (here about 10⁻³) crosses at most one face per split axis, two in the slab; one shorter
  // than the skin (0.2) leaves its shell at most once. Either way at most two per flight.
  const EventCounts& counts = engine.counts();
  INFO("stale " << counts.stale << ", crossings " << counts.cell_crossings << ", flights "
                << flights(counts));
  CHECK(counts.stale <= flights(counts));
  CHECK(counts.cell_crossings <= 2 * flights(counts));
}

TEST_CASE("2e7 elastic collisions in the slab change only what rounding explains",
          "[event_driven][stability]") {
  // With a rebase every 2^16 events, some seven hundred of them; the long suite runs 10⁸
  // collisions at the default interval.
  stability::check_long_elastic_slab_run(20'000'000, std::int64_t(1) << 16);
}

namespace {

struct SettlingLayer : HardSpherePolicies {
  using body_force = Gravity<double>;
};
struct ShakenLayer : SettlingLayer {
  using plates = VibratedPlates<double>;
};

// Runs `engine` event by event to simulated time `until`, failing as soon as it has taken more
// than `budget` events (a stalling clock fails here rather than hanging), and checking the
// invariants every `chunk` of time.
template <class Engine>
void run_within_budget(Engine& engine, double until, double chunk, std::int64_t budget) {
  const std::int64_t start = engine.counts().events();
  double next_check = engine.time() + chunk;
  while (engine.time() < until) {
    if (!engine.step()) FAIL("no event left at time " << engine.time());
    if (engine.counts().events() - start > budget) {
      FAIL("more than " << budget << " events before time " << until << "; stuck at "
                        << engine.time());
    }
    if (engine.time() >= next_check) {
      REQUIRE_NOTHROW(engine.check_invariants());
      next_check += chunk;
    }
  }
}

}  // namespace

TEST_CASE("a strongly inelastic layer settling under gravity keeps advancing time",
          "[event_driven][stability][gravity]") {
  // e = e_wall = 0.5 on still plates: the layer falls, its bounces shrink geometrically, and
  // without a cure the resting spheres would collide ever more often. The resting rule lets
  // each resting sphere hop once per tc, and the TC model bounds the pairs' rates, so the run
  // needs of order N / tc events per unit time once settled: the budget is ten times that.
  const Index n = 200;
  const Slab<> slab = square_slab_for_density<double>(n, 0.7);
  const double tc = 1e-3;
  auto engine = thermal_start<SettlingLayer>(slab, n, 17, {.restitution = 0.5, .wall_restitution = 0.5},
                                             {.tc_duration = tc}, 1.0, {},
                                             Gravity<double>{.acceleration = 1});
  const double until = 20;
  run_within_budget(engine, until, 1.0, std::int64_t(10 * double(n) * until / tc));
  CHECK(granular_temperature(engine.velocities()).horizontal < 1e-3);  // settled
  CHECK(engine.counts().lifted > 0);
  CHECK(engine.largest_overlap() < 1e-9);
}

TEST_CASE("a dense, strongly inelastic layer on vibrated plates keeps advancing time",
          "[event_driven][stability][vibrated]") {
  // ρ = 0.80 (87 % of the gap's close packing), e = e_wall = 0.5, plates at Γ = 2: the layer
  // is thrown up and lands on the plate every period, crowded and cold, the case where an
  // oscillating wall locks into inelastic collapse. Same budget as above.
  const Index n = 200;
  const Slab<> slab = square_slab_for_density<double>(n, 0.8);
  const double tc = 1e-3;
  auto engine = thermal_start<ShakenLayer>(slab, n, 19, {.restitution = 0.5, .wall_restitution = 0.5},
                                           {.tc_duration = tc}, 0.01,
                                           VibratedPlates<double>::from_acceleration(2, 1, 1),
                                           Gravity<double>{.acceleration = 1});
  const double until = 5;  // periods
  run_within_budget(engine, until, 0.25, std::int64_t(10 * double(n) * until / tc));
  CHECK(engine.counts().wall_collisions > 0);
  CHECK(engine.largest_overlap() < 1e-9);
  CHECK(engine.velocities().allFinite());
}

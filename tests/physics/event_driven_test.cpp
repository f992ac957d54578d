// The event-driven engine against exact kinematics and conservation laws.
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/engine/event_driven.hpp"
#include "support/event_driven_start.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

struct HeapPolicies : ListPolicies {
  using queue = IndexedHeap<4>;
};

}  // namespace

TEMPLATE_TEST_CASE("two spheres collide when and how kinematics says", "[event_driven][physics]",
                   CellPolicies, ListPolicies) {
  // Approaching along x with closing speed 2 from centre distance 3: they touch after
  // (3 − 1)/2 = 1 time unit; with restitution e the closing speed becomes 2e.
  for (const double e : {1.0, 0.8}) {
    const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10};
    Matrix3X<double> r(3, 2);
    Matrix3X<double> v(3, 2);
    r << 3.5, 6.5, 5, 5, 5, 5;
    v << 1, -1, 0.3, 0.3, -0.2, -0.2;  // a common transverse drift changes nothing
    EventDrivenEngine<PeriodicBox<>, TestType> engine(
        {.geometry = box, .positions = r, .velocities = v, .collision = {.restitution = e}});
    engine.run_collisions(1);
    CHECK_THAT(engine.time(), WithinRel(1.0, 1e-14));
    const Matrix3X<double>& after = engine.velocities();
    CHECK_THAT(after(0, 1) - after(0, 0), WithinRel(2 * e, 1e-14));
    CHECK_THAT(after(1, 0), WithinAbs(0.3, 1e-15));
    CHECK_THAT(after(2, 1), WithinAbs(-0.2, 1e-15));
    CHECK_THAT(engine.momentum().norm(), WithinAbs(std::hypot(0.6, 0.4), 1e-14));
  }
}

TEMPLATE_TEST_CASE("a collision across the periodic boundary uses the nearest image",
                   "[event_driven]", CellPolicies, ListPolicies) {
  const PeriodicBox<> box{.lx = 6, .ly = 6, .lz = 6};
  Matrix3X<double> r(3, 2);
  Matrix3X<double> v(3, 2);
  r << 0.4, 5.4, 3, 3, 3, 3;  // 1.0 apart through the x = 0 face
  v << -1, 1, 0, 0, 0, 0;
  EventDrivenEngine<PeriodicBox<>, TestType> engine(
      {.geometry = box, .positions = r, .velocities = v});
  engine.run_collisions(1);
  CHECK_THAT(engine.time(), WithinAbs(0.0, 1e-15));  // touching and approaching: collide now
  CHECK_THAT(engine.velocities()(0, 0), WithinAbs(1.0, 1e-15));
}

TEMPLATE_TEST_CASE("an elastic slab conserves energy and in-plane momentum, with no overlap",
                   "[event_driven][physics]", CellPolicies, ListPolicies, HeapPolicies) {
  // Exact dynamics conserve energy up to rounding: each collision changes it by a few ulps, so
  // after K collisions the relative change is of order sqrt(K)·1e-16; 1e-11 for 3e5 is generous
  // yet ten thousand times tighter than any integrator error would be.
  for (const double density : {0.5, 0.80}) {
    CAPTURE(density);
    const Slab<> slab = square_slab_for_density<double>(600, density);
    auto engine = thermal_start<TestType>(slab, 600, 21);
    const double e0 = engine.kinetic_energy();
    const Vec3<double> p0 = engine.momentum();
    engine.run_collisions(300000);
    CHECK(std::abs(engine.kinetic_energy() / e0 - 1) < 1e-11);
    CHECK_THAT(engine.momentum().x() - p0.x(), WithinAbs(0.0, 1e-10));
    CHECK_THAT(engine.momentum().y() - p0.y(), WithinAbs(0.0, 1e-10));
    CHECK(engine.largest_overlap() < 1e-9);
    CHECK(engine.counts().wall_collisions > 0);
    engine.check_invariants();
  }
}

TEMPLATE_TEST_CASE("an elastic fluid in the periodic box conserves energy and momentum",
                   "[event_driven][physics]", CellPolicies, ListPolicies) {
  const PeriodicBox<> box = cubic_box_for_density<double>(500, 0.6);
  auto engine = thermal_start<TestType>(box, 500, 22);
  const double e0 = engine.kinetic_energy();
  engine.run_collisions(200000);
  CHECK(std::abs(engine.kinetic_energy() / e0 - 1) < 1e-11);
  CHECK_THAT(engine.momentum().norm(), WithinAbs(0.0, 1e-10));
  CHECK(engine.largest_overlap() < 1e-9);
  engine.check_invariants();
}

TEMPLATE_TEST_CASE("the clock rebase changes nothing but rounding", "[event_driven]",
                   CellPolicies, ListPolicies) {
  // Hard-sphere dynamics is chaotic: a rounding difference grows by a factor of order e per
  // collision of a sphere, so the two runs are compared after five collisions per sphere
  // (growth ≲ e^10 ≈ 2·10⁴ on differences of 1e-15).
  const Slab<> slab = square_slab_for_density<double>(300, 0.7);
  auto frequent = thermal_start<TestType>(slab, 300, 23, {}, {.rebase_interval = 100});
  auto rare = thermal_start<TestType>(slab, 300, 23);
  frequent.run_collisions(750);
  rare.run_collisions(750);
  CHECK_THAT(frequent.time(), WithinRel(rare.time(), 1e-9));
  CHECK((frequent.positions() - rare.positions()).cwiseAbs().maxCoeff() < 1e-6);
  frequent.check_invariants();
}

TEST_CASE("bad engine input is refused naming the parameter", "[event_driven][errors]") {
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  Matrix3X<double> r(3, 1);
  r << 5, 5, 0.875;
  Matrix3X<double> v = Matrix3X<double>::Zero(3, 1);
  CHECK_THROWS_AS(
      EventDrivenEngine<Slab<>>(
          {.geometry = slab, .positions = r, .velocities = v, .collision = {.restitution = 1.5}}),
      ParameterError);
  CHECK_THROWS_AS(EventDrivenEngine<Slab<>>({.geometry = slab,
                                             .positions = r,
                                             .velocities = Matrix3X<double>::Zero(3, 2)}),
                  ParameterError);
  CHECK_THROWS_AS(EventDrivenEngine<Slab<>>(
                      {.geometry = Slab<>{.lx = 2.5, .ly = 10}, .positions = r, .velocities = v}),
                  ParameterError);
  Matrix3X<double> outside = r;
  outside(2, 0) = 0.2;  // below σ/2: inside the bottom plate
  CHECK_THROWS_AS(
      EventDrivenEngine<Slab<>>({.geometry = slab, .positions = outside, .velocities = v}),
      ParameterError);
  CHECK_THROWS_AS(
      EventDrivenEngine<Slab<>>(
          {.geometry = slab, .positions = r, .velocities = v, .options = {.tc_duration = -1}}),
      ParameterError);
  Matrix3X<double> pair(3, 2);
  pair << 5, 5.9, 5, 5, 0.875, 0.875;  // 0.9 apart: overlapping
  CHECK_THROWS_AS(EventDrivenEngine<Slab<>>({.geometry = slab,
                                             .positions = pair,
                                             .velocities = Matrix3X<double>::Zero(3, 2)}),
                  ParameterError);
  CHECK_THROWS_AS(
      EventDrivenEngine<Slab<>>(
          {.geometry = slab, .positions = r, .velocities = v, .options = {.skin = 0}}),
      ParameterError);
}

TEST_CASE("cell and list schemes, heap and calendar queues give the same trajectory",
          "[event_driven]") {
  // The same exact dynamics by two neighbour schemes: equal up to rounding, compared before
  // chaos amplifies it (three collisions per sphere).
  const Slab<> slab = square_slab_for_density<double>(400, 0.75);
  auto cells = thermal_start<CellPolicies>(slab, 400, 25);
  auto lists = thermal_start<ListPolicies>(slab, 400, 25, {}, {.skin = 0.15});
  auto heap = thermal_start<HeapPolicies>(slab, 400, 25, {}, {.skin = 0.15});
  cells.run_collisions(600);
  lists.run_collisions(600);
  heap.run_collisions(600);
  // Same neighbour scheme, same events in the same order: identical to the last bit.
  CHECK(heap.positions() == lists.positions());
  CHECK_THAT(lists.time(), WithinRel(cells.time(), 1e-9));
  const Matrix3X<double> d = slab.lx * ((lists.positions() - cells.positions()) / slab.lx).array().round().matrix();
  CHECK((lists.positions() - cells.positions() - d).cwiseAbs().maxCoeff() < 1e-7);
  lists.check_invariants();
}

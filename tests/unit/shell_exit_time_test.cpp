// The neighbour schemes' region-exit times with a horizon: below the horizon they are the exact
// times, and a time the horizon lets a scheme skip is never reported earlier than the horizon.
// The exact time is checked against kinematics: at it the sphere is on its shell (or cell face).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/cell_crossing.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/geometry/slab.hpp"

using namespace granlayer;

namespace {

constexpr double never = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("a shell exit before the horizon is timed exactly, one after it is not reported early",
          "[shell_lists]") {
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  const double skin = 0.2;
  ShellLists lists;
  lists.setup(slab, 1, ShellListOptions{.skin = skin});
  const Vec3<double> centre(5, 5, 0.9);
  lists.insert(0, centre);
  lists.finish_insertion();

  Random random(17);
  int before = 0, beyond = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    // Anywhere inside the shell (in projection: the plates bound z), moving anyhow.
    const double angle = random.uniform(0.0, 2 * std::numbers::pi);
    const double radius = skin * std::sqrt(random.uniform(0.0, 1.0)) * 0.999;
    const Vec3<double> r = centre + Vec3<double>(radius * std::cos(angle), radius * std::sin(angle),
                                                 random.uniform(-0.3, 0.3));
    const Vec3<double> v(random.normal(), random.normal(), random.normal());
    int code = 0;
    const double exact = lists.exit_time(0, r, v, code);
    REQUIRE(std::isfinite(exact));
    // On the shell at the exact time, to rounding.
    Vec3<double> d = r + v * exact - centre;
    d.z() = 0;
    REQUIRE(d.norm() == Approx(skin).epsilon(1e-12));

    const double horizon = random.uniform(0.0, 2.0) * exact;
    const double bounded = lists.exit_time(0, r, v, code, horizon);
    if (exact < horizon) {
      ++before;
      REQUIRE(bounded == exact);
    } else {
      ++beyond;
      REQUIRE(bounded >= horizon);
    }
  }
  // Both branches were exercised in earnest.
  CHECK(before > 500);
  CHECK(beyond > 500);
}

TEST_CASE("a sphere at rest in its shell never leaves it, whatever the horizon", "[shell_lists]") {
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  ShellLists lists;
  lists.setup(slab, 1);
  lists.insert(0, Vec3<double>(5, 5, 0.9));
  lists.finish_insertion();
  int code = 0;
  const Vec3<double> r(5.1, 5, 0.9);
  CHECK(lists.exit_time(0, r, Vec3<double>::Zero(), code) == never);
  CHECK(lists.exit_time(0, r, Vec3<double>::Zero(), code, 1.0) == never);
  // Moving only along z: the shell is measured in the x–y plane, so z motion never leaves it.
  CHECK(lists.exit_time(0, r, Vec3<double>(0, 0, 3), code, 1.0) == never);
}

TEST_CASE("a cell exit is timed exactly whatever the horizon", "[cell_crossing]") {
  const Slab<> slab{.lx = 10, .ly = 10, .height = 1.75};
  CellCrossing cells;
  cells.setup(slab, 1);
  const Vec3<double> r(5.3, 5.6, 0.9);
  cells.insert(0, r);
  Random random(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3<double> v(random.normal(), random.normal(), random.normal());
    int code = 0, bounded_code = 0;
    const double exact = cells.exit_time(0, r, v, code);
    CHECK(cells.exit_time(0, r, v, bounded_code, 0.5 * exact) == exact);
    CHECK(bounded_code == code);
  }
}

// The earliest contact of a parabolic flight with a sinusoidally moving plate, against a
// brute-force search on a fine grid over random cases: the finder must never report a root the
// function does not have, never miss a crossing the grid sees, and never return a later one.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/plate_contact_time.hpp"

using namespace granlayer;
using plate_contact::earliest_contact;
using plate_contact::GapFunction;
using plate_contact::never;

namespace {

// The first grid cell [t_k, t_k+1] in which f goes from clearly positive to clearly negative
// (beyond `margin`), or `never`. Cells are so fine that f is nearly linear across each.
double grid_crossing(const GapFunction& f, double horizon, double margin, int cells) {
  double t_prev = 0, f_prev = f(0);
  for (int k = 1; k <= cells; ++k) {
    const double t = horizon * k / cells;
    const double value = f(t);
    if (f_prev > margin && value < -margin) return t;
    t_prev = t;
    f_prev = value;
  }
  (void)t_prev;
  return never;
}

// The first time the grid sees f clearly negative after having seen it clearly positive.
double grid_first_positive(const GapFunction& f, double horizon, double margin, int cells) {
  for (int k = 0; k <= cells; ++k) {
    const double t = horizon * k / cells;
    if (f(t) > margin) return t;
  }
  return never;
}

struct Scene {
  GapFunction f;
  double horizon;
  double scale;  // a length typical of the case, for tolerances
};

// The paper's vibrated layer in units of σ and seconds (g = 9.80 m/s² / 1.19063 mm), with a
// random plate phase, Γ up to 6, the sphere anywhere in the gap, speeds of up to 60 σ/s; half
// the cases start at contact moving away (a sphere just sent off the plate).
Scene vibrated_case(Random& random) {
  const double g = 9.80 / 1.19063e-3;
  const double nu = random.uniform(20, 120);
  const double omega = 2 * std::numbers::pi * nu;
  const double gamma = random.uniform(0, 6);
  const double amplitude = gamma * g / (omega * omega);
  const bool bottom = random.uniform() < 0.5;
  const bool at_contact = random.uniform() < 0.5;
  const double phase = random.uniform(0, 2 * std::numbers::pi);
  const double plate_rate = amplitude * omega * std::cos(phase);
  const double gap = at_contact ? 0.0 : random.uniform(0, 0.75);
  double relative = random.uniform(-60, 60);  // the gap's rate now
  if (at_contact) relative = std::abs(relative) * random.uniform();
  GapFunction f;
  f.c0 = gap;
  f.omega = omega;
  f.phase = phase;
  // Bottom: f = z − z_min − A sin θ; lid: f = z_max + A sin θ − z.
  f.q = bottom ? -amplitude : amplitude;
  f.c2 = bottom ? -g : g;
  f.c1 = relative - f.q * omega * std::cos(phase);
  (void)plate_rate;
  return {f, 3 / nu, 1.0};
}

// Unit-scale functions of every sign combination, gravity or none.
Scene generic_case(Random& random) {
  GapFunction f;
  f.c0 = random.uniform() < 0.3 ? 0.0 : random.uniform(0, 2);
  f.c1 = random.uniform(-3, 3);
  const double pick = random.uniform();
  f.c2 = pick < 0.25 ? 0.0 : random.uniform(-5, 5);
  f.q = random.uniform() < 0.2 ? 0.0 : random.uniform(-1, 1);
  f.omega = random.uniform(0.5, 20);
  f.phase = random.uniform(-10, 10);
  return {f, random.uniform(0.5, 10), 1.0};
}

void check_against_grid(const Scene& scene) {
  const GapFunction& f = scene.f;
  const int cells = 100000;
  const double margin = 1e-9 * scene.scale;
  const double found = earliest_contact(f, scene.horizon);
  const double crossing = grid_crossing(f, scene.horizon, margin, cells);
  const double cell = scene.horizon / cells;
  INFO("c0 " << f.c0 << " c1 " << f.c1 << " c2 " << f.c2 << " q " << f.q << " omega "
             << f.omega << " phase " << f.phase << " horizon " << scene.horizon << " found "
             << found << " grid " << crossing);
  if (crossing < never) {
    // A crossing the grid sees is never missed, and the finder's is no later than it.
    REQUIRE(found <= crossing);
  }
  if (found < never) {
    REQUIRE(found >= 0);
    REQUIRE(found < scene.horizon);
    // A genuine contact: the gap is closed there, and closing.
    const double slope_scale = std::abs(f.c1) + std::abs(f.c2) * scene.horizon +
                               std::abs(f.q) * f.omega + 1;
    REQUIRE(std::abs(f(found)) <= 1e-9 * scene.scale + 1e-12 * slope_scale);
    REQUIRE(f.rate(found) <= 1e-9 * slope_scale);
    // No clear crossing before it: the grid up to the cell before the root stays positive
    // once it has been positive.
    const double positive_from = grid_first_positive(f, scene.horizon, margin, cells);
    if (positive_from < found - 2 * cell) {
      const double earlier = grid_crossing(f, found - 2 * cell, margin, cells);
      REQUIRE(earlier == never);
    }
  }
}

}  // namespace

TEST_CASE("plate contact: the earliest root of the vibrated-plate gap, against a fine grid",
          "[plate_contact]") {
  Random random(2024);
  for (int k = 0; k < 800; ++k) check_against_grid(vibrated_case(random));
}

TEST_CASE("plate contact: unit-scale gaps of every sign, against a fine grid", "[plate_contact]") {
  Random random(77);
  for (int k = 0; k < 800; ++k) check_against_grid(generic_case(random));
}

TEST_CASE("plate contact: closed forms", "[plate_contact]") {
  SECTION("a still plate under gravity: the parabola's root") {
    // Falling from height 1 at rest: t = sqrt(2/g).
    const GapFunction f{.c0 = 1, .c1 = 0, .c2 = -9.8};
    CHECK(earliest_contact(f) == Approx(std::sqrt(2 / 9.8)).epsilon(1e-14));
  }
  SECTION("just bounced off a still plate: back after 2 v / g") {
    const GapFunction f{.c0 = 0, .c1 = 3, .c2 = -9.8};
    CHECK(earliest_contact(f) == Approx(2 * 3 / 9.8).epsilon(1e-14));
  }
  SECTION("a sphere at rest in mid-gap, no gravity, the plate swinging up to it") {
    // Bottom plate, sphere at rest 0.5 above it: 0.5 − 0.8 sin t first reaches 0 at
    // sin t = 0.625, on the rising quarter of the swing.
    const GapFunction f{.c0 = 0.5, .c1 = 0, .c2 = 0, .q = -0.8, .omega = 1, .phase = 0};
    CHECK(earliest_contact(f) == Approx(std::asin(0.625)).epsilon(1e-14));
  }
  SECTION("out of reach: a sphere at rest beyond the plate's swing never meets it") {
    const GapFunction f{.c0 = 1, .c1 = 0, .c2 = 0, .q = -0.5, .omega = 3, .phase = 0.3};
    CHECK(earliest_contact(f) == never);
  }
  SECTION("at the plate and closing: now") {
    const GapFunction f{.c0 = -1e-17, .c1 = -0.1, .c2 = -9.8};
    CHECK(earliest_contact(f) == 0);
  }
  SECTION("riding on the plate: the rounding-level maximum") {
    // Gap 0 and rate 0, pressed by gravity: the gap never opens; the contact is now.
    const GapFunction f{.c0 = 0, .c1 = 0, .c2 = -9.8};
    CHECK(earliest_contact(f) == 0);
  }
  SECTION("a horizon before the root: never") {
    const GapFunction f{.c0 = 1, .c1 = 0, .c2 = -9.8};
    CHECK(earliest_contact(f, 0.1) == never);
  }
}

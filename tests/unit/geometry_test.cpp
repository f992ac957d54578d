// Unit tests for granlayer/geometry/slab.hpp and periodic_box.hpp.

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granlayer::PeriodicBox;
using granlayer::Slab;
using Vec3d = granlayer::Vec3<double>;

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_value = std::numeric_limits<double>::infinity();
constexpr double eps = std::numeric_limits<double>::epsilon();

// `validate` of `g` must throw ParameterError whose parameter() is `name` and whose message
// quotes it.
template <class G>
void check_refused(const G& g, const std::string& name) {
  try {
    g.validate();
    FAIL("validate() accepted an invalid " << name);
  } catch (const granlayer::ParameterError& e) {
    CHECK(e.parameter() == name);
    CHECK_THAT(std::string(e.what()), Contains("'" + name + "'"));
  }
}

// d - m must be an integer multiple of L, to rounding of the larger of |d| and L.
void check_multiple_of(double d, double m, double length) {
  const double q = (d - m) / length;
  CHECK_THAT(q, WithinAbs(std::round(q), 8 * eps * std::max(1.0, std::abs(d) / length)));
}

// minimum_image along one periodic axis: within [-L/2, L/2] up to the rounding of d (one ulp of
// |d|: d - L round(d/L) is computed in floating point, so a d a rounding error below a half-odd
// multiple of L can come out a rounding error beyond -L/2), and d minus it a multiple of L.
void check_nearest_image(double d, double m, double length) {
  const double slack = 4 * eps * std::max(std::abs(d), length);
  CHECK(m >= -length / 2 - slack);
  CHECK(m <= length / 2 + slack);
  check_multiple_of(d, m, length);
}

// wrap along one periodic axis: in [0, L) exactly.
void check_folded(double x, double w, double length) {
  INFO("x = " << x << ", L = " << length << ", wrapped = " << w);
  CHECK(w >= 0.0);
  CHECK(w < length);
}

}  // namespace

TEST_CASE("Slab: validate accepts valid slabs, including the monolayer gap H = sigma",
          "[geometry][slab]") {
  CHECK_NOTHROW(Slab<>{.lx = 40, .ly = 40, .height = 1.75, .diameter = 1}.validate());
  CHECK_NOTHROW(Slab<>{.lx = 3, .ly = 5, .height = 1.0, .diameter = 1}.validate());
  CHECK_NOTHROW(Slab<>{.lx = 10, .ly = 10, .height = 2.0, .diameter = 2.0}.validate());
  CHECK_NOTHROW(Slab<float>{.lx = 10, .ly = 10, .height = 1.75f, .diameter = 1}.validate());
}

TEST_CASE("Slab: validate refuses each bad parameter by name", "[geometry][slab]") {
  const Slab<> good{.lx = 40, .ly = 30, .height = 1.75, .diameter = 1};
  struct Bad {
    std::string name;
    std::function<void(Slab<>&)> spoil;
  };
  const std::vector<Bad> cases{
      {"height", [](Slab<>& s) { s.height = 0.999; }},           // below one diameter
      {"height", [](Slab<>& s) { s.height = 1.5; s.diameter = 2; }},  // H < sigma = 2
      {"height", [](Slab<>& s) { s.height = 0; }},
      {"height", [](Slab<>& s) { s.height = -1.75; }},
      {"height", [](Slab<>& s) { s.height = nan_value; }},
      {"height", [](Slab<>& s) { s.height = inf_value; }},
      {"lx", [](Slab<>& s) { s.lx = 0; }},
      {"lx", [](Slab<>& s) { s.lx = -40; }},
      {"lx", [](Slab<>& s) { s.lx = nan_value; }},
      {"lx", [](Slab<>& s) { s.lx = inf_value; }},
      {"ly", [](Slab<>& s) { s.ly = 0; }},
      {"ly", [](Slab<>& s) { s.ly = -1e-300; }},
      {"ly", [](Slab<>& s) { s.ly = nan_value; }},
      {"diameter", [](Slab<>& s) { s.diameter = 0; }},
      {"diameter", [](Slab<>& s) { s.diameter = -1; }},
      {"diameter", [](Slab<>& s) { s.diameter = nan_value; }},
  };
  for (const Bad& c : cases) {
    Slab<> s = good;
    c.spoil(s);
    INFO("slab lx=" << s.lx << " ly=" << s.ly << " height=" << s.height
                    << " diameter=" << s.diameter);
    check_refused(s, c.name);
  }
  // The default slab has lx = ly = 0: it must be refused, not silently used.
  check_refused(Slab<>{}, "lx");
}

TEST_CASE("PeriodicBox: validate refuses each bad parameter by name", "[geometry][periodic_box]") {
  const PeriodicBox<> good{.lx = 10, .ly = 11, .lz = 12, .diameter = 1};
  CHECK_NOTHROW(good.validate());
  struct Bad {
    std::string name;
    std::function<void(PeriodicBox<>&)> spoil;
  };
  const std::vector<Bad> cases{
      {"lx", [](PeriodicBox<>& b) { b.lx = 0; }},
      {"lx", [](PeriodicBox<>& b) { b.lx = nan_value; }},
      {"ly", [](PeriodicBox<>& b) { b.ly = -2; }},
      {"ly", [](PeriodicBox<>& b) { b.ly = inf_value; }},
      {"lz", [](PeriodicBox<>& b) { b.lz = 0; }},
      {"lz", [](PeriodicBox<>& b) { b.lz = nan_value; }},
      {"diameter", [](PeriodicBox<>& b) { b.diameter = 0; }},
      {"diameter", [](PeriodicBox<>& b) { b.diameter = -0.5; }},
      {"diameter", [](PeriodicBox<>& b) { b.diameter = nan_value; }},
  };
  for (const Bad& c : cases) {
    PeriodicBox<> b = good;
    c.spoil(b);
    check_refused(b, c.name);
  }
}

TEST_CASE("Slab: z_min, z_max, lengths, volume and contains_center", "[geometry][slab]") {
  // Centres move in [sigma/2, H - sigma/2] (reference notes: a slab 0.75 sigma thick at
  // H = 1.75 sigma); V = Lx Ly H.
  const Slab<> s{.lx = 40, .ly = 30, .height = 1.75, .diameter = 1};
  CHECK_THAT(s.z_min(), WithinAbs(0.5, 0));
  CHECK_THAT(s.z_max(), WithinAbs(1.25, 0));
  CHECK_THAT(s.z_max() - s.z_min(), WithinRel(0.75, 1e-15));
  CHECK_THAT(s.volume(), WithinRel(40.0 * 30.0 * 1.75, 1e-15));
  const Vec3d l = s.lengths();
  CHECK_THAT(l.x(), WithinAbs(40, 0));
  CHECK_THAT(l.y(), WithinAbs(30, 0));
  CHECK_THAT(l.z(), WithinAbs(1.75, 0));

  const Slab<> wide{.lx = 8, .ly = 8, .height = 3.0, .diameter = 2.0};
  CHECK_THAT(wide.z_min(), WithinAbs(1.0, 0));
  CHECK_THAT(wide.z_max(), WithinAbs(2.0, 0));
  CHECK_THAT(wide.volume(), WithinRel(192.0, 1e-15));

  CHECK(s.contains_center(Vec3d(0, 0, 0.5)));
  CHECK(s.contains_center(Vec3d(0, 0, 1.25)));
  CHECK(s.contains_center(Vec3d(-100, 1e6, 0.875)));  // x and y are not checked: they wrap
  CHECK_FALSE(s.contains_center(Vec3d(1, 1, 0.49)));
  CHECK_FALSE(s.contains_center(Vec3d(1, 1, 1.26)));
  CHECK_FALSE(s.contains_center(Vec3d(1, 1, std::nextafter(0.5, 0.0))));
  CHECK_FALSE(s.contains_center(Vec3d(1, 1, std::nextafter(1.25, 2.0))));

  CHECK(Slab<>::periodic[0]);
  CHECK(Slab<>::periodic[1]);
  CHECK_FALSE(Slab<>::periodic[2]);
}

TEST_CASE("PeriodicBox: lengths, volume, every centre allowed", "[geometry][periodic_box]") {
  const PeriodicBox<> b{.lx = 2, .ly = 3, .lz = 4, .diameter = 1};
  CHECK_THAT(b.volume(), WithinRel(24.0, 1e-15));
  CHECK_THAT(b.lengths().z(), WithinAbs(4, 0));
  CHECK(b.contains_center(Vec3d(-50, 1e9, 3)));
  CHECK(PeriodicBox<>::periodic[0]);
  CHECK(PeriodicBox<>::periodic[1]);
  CHECK(PeriodicBox<>::periodic[2]);
}

TEST_CASE("Slab: minimum_image folds x and y into (-L/2, L/2) and leaves z alone",
          "[geometry][slab]") {
  const Slab<> s{.lx = 40, .ly = 17.5, .height = 1.75, .diameter = 1};
  // Hand-picked values: the half-box boundary, exact multiples, just past them, far images.
  const std::vector<double> picks{0.0,   1.0,   19.999, 20.0,  20.001, -20.0, -20.001,
                                  40.0,  -40.0, 60.0,   99.5,  -99.5,  1e6,   -1e6,
                                  1e-17, -1e-17};
  for (const double d : picks) {
    const Vec3d m = s.minimum_image(Vec3d(d, -d, 0.6));
    INFO("d = " << d);
    check_nearest_image(d, m.x(), s.lx);
    check_nearest_image(-d, m.y(), s.ly);
    CHECK_THAT(m.z(), WithinAbs(0.6, 0));  // z is bounded, never folded
  }
  // A separation already inside the half box is returned unchanged.
  const Vec3d inside = s.minimum_image(Vec3d(3.25, -8.0, -0.7));
  CHECK_THAT(inside.x(), WithinAbs(3.25, 0));
  CHECK_THAT(inside.y(), WithinAbs(-8.0, 0));
  CHECK_THAT(inside.z(), WithinAbs(-0.7, 0));
  // Large z separations are not folded either (z has no period).
  CHECK_THAT(s.minimum_image(Vec3d(0, 0, 123.0)).z(), WithinAbs(123.0, 0));

  // Random separations over many box lengths.
  granlayer::Random r(2, 0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3d d(r.uniform(-500, 500), r.uniform(-500, 500), r.uniform(-2, 2));
    const Vec3d m = s.minimum_image(d);
    check_nearest_image(d.x(), m.x(), s.lx);
    check_nearest_image(d.y(), m.y(), s.ly);
    CHECK_THAT(m.z(), WithinAbs(d.z(), 0));
  }
}

TEST_CASE("PeriodicBox: minimum_image is the shortest image along all three axes",
          "[geometry][periodic_box]") {
  const PeriodicBox<> b{.lx = 7, .ly = 9.5, .lz = 3.25, .diameter = 1};
  granlayer::Random r(3, 0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3d d(r.uniform(-100, 100), r.uniform(-100, 100), r.uniform(-100, 100));
    const Vec3d m = b.minimum_image(d);
    check_nearest_image(d.x(), m.x(), b.lx);
    check_nearest_image(d.y(), m.y(), b.ly);
    check_nearest_image(d.z(), m.z(), b.lz);
    // Independent reference: the shortest of the 27 images reachable by one box shift, of the
    // separation first reduced into [0, L) by fmod. Its length must equal |m|.
    Vec3d reduced;
    for (int a = 0; a < 3; ++a) {
      const double length = b.lengths()[a];
      reduced[a] = std::fmod(d[a], length);
    }
    double best = std::numeric_limits<double>::infinity();
    for (int sx = -1; sx <= 1; ++sx)
      for (int sy = -1; sy <= 1; ++sy)
        for (int sz = -1; sz <= 1; ++sz) {
          const Vec3d image = reduced + Vec3d(sx * b.lx, sy * b.ly, sz * b.lz);
          best = std::min(best, image.norm());
        }
    CHECK_THAT(m.norm(), WithinAbs(best, 1e-12));
  }
}

TEST_CASE("Slab: wrap folds x and y into 0 <= x < L for awkward values and leaves z alone",
          "[geometry][slab]") {
  const double length = 40;
  const Slab<> s{.lx = length, .ly = 1.75, .height = 1.75, .diameter = 1};
  const std::vector<double> awkward{0.0,
                                    -1e-17,  // folds onto L in floating point; must become 0
                                    -0.0,
                                    length,
                                    std::nextafter(length, 0.0),
                                    std::nextafter(length, 100.0),
                                    5.5 * length,
                                    -5.5 * length,
                                    -length,
                                    1e6 + 0.25,
                                    -1e20,
                                    1e20,
                                    -1e300,
                                    1e300,
                                    -std::numeric_limits<double>::denorm_min()};
  for (const double x : awkward) {
    const Vec3d w = s.wrap(Vec3d(x, x, 0.9));
    check_folded(x, w.x(), s.lx);
    check_folded(x, w.y(), s.ly);
    CHECK_THAT(w.z(), WithinAbs(0.9, 0));
  }
  // Exact values where the answer is known by hand.
  CHECK_THAT(s.wrap(Vec3d(5.5 * length, 0, 0)).x(), WithinAbs(0.5 * length, 1e-12));
  CHECK_THAT(s.wrap(Vec3d(length, 0, 0)).x(), WithinAbs(0.0, 0));
  CHECK_THAT(s.wrap(Vec3d(-1e-17, 0, 0)).x(), WithinAbs(0.0, 0));
  CHECK_THAT(s.wrap(Vec3d(-0.25, 0, 0)).x(), WithinAbs(length - 0.25, 1e-12));
  CHECK_THAT(s.wrap(Vec3d(12.5, 0, 0)).x(), WithinAbs(12.5, 0));  // already inside: unchanged
  // z is never folded, even far outside the plates.
  CHECK_THAT(s.wrap(Vec3d(1, 1, -7.5)).z(), WithinAbs(-7.5, 0));

  // Moderate values: in [0, L) and differing from the input by a multiple of L.
  granlayer::Random r(4, 0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3d p(r.uniform(-1000, 1000), r.uniform(-1000, 1000), r.uniform(0.5, 1.25));
    const Vec3d w = s.wrap(p);
    check_folded(p.x(), w.x(), s.lx);
    check_folded(p.y(), w.y(), s.ly);
    check_multiple_of(p.x(), w.x(), s.lx);
    check_multiple_of(p.y(), w.y(), s.ly);
    CHECK_THAT(w.z(), WithinAbs(p.z(), 0));
  }
}

TEST_CASE("Slab: wrap of the most negative double stays in 0 <= x < L",
          "[geometry][slab]") {
  // A floor-based fold, x - L*floor(x/L), overflows here (L*floor(x/L) = -inf, giving +inf);
  // fold_into_box uses the exact fmod remainder instead.
  const Slab<> s{.lx = 1.75, .ly = 1.75, .height = 1.75, .diameter = 1};
  const double x = -std::numeric_limits<double>::max();
  const Vec3d w = s.wrap(Vec3d(x, 0, 1));
  check_folded(x, w.x(), s.lx);
}

TEST_CASE("PeriodicBox: wrap folds all three axes into 0 <= x < L", "[geometry][periodic_box]") {
  const PeriodicBox<> b{.lx = 3, .ly = 0.1, .lz = 44, .diameter = 0.05};
  const std::vector<double> awkward{-1e-17, 3.0, 0.1, 44.0, -44.0, 16.5, -1e20, 1e18, -1e-300};
  for (const double x : awkward) {
    const Vec3d w = b.wrap(Vec3d(x, x, x));
    check_folded(x, w.x(), b.lx);
    check_folded(x, w.y(), b.ly);
    check_folded(x, w.z(), b.lz);
  }
  granlayer::Random r(5, 0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3d p(r.uniform(-50, 50), r.uniform(-50, 50), r.uniform(-500, 500));
    const Vec3d w = b.wrap(p);
    for (int a = 0; a < 3; ++a) {
      check_folded(p[a], w[a], b.lengths()[a]);
      check_multiple_of(p[a], w[a], b.lengths()[a]);
    }
  }
}

TEST_CASE("Slab<float>: minimum_image and wrap in single precision", "[geometry][slab]") {
  const Slab<float> s{.lx = 10.0f, .ly = 10.0f, .height = 1.75f, .diameter = 1.0f};
  const granlayer::Vec3<float> m = s.minimum_image({7.0f, -6.0f, 0.3f});
  CHECK_THAT(double(m.x()), WithinAbs(-3.0, 1e-6));
  CHECK_THAT(double(m.y()), WithinAbs(4.0, 1e-6));
  CHECK_THAT(double(m.z()), WithinAbs(0.3, 1e-7));
  const granlayer::Vec3<float> w = s.wrap({-1e-9f, 25.0f, 1.0f});
  CHECK(w.x() >= 0.0f);
  CHECK(w.x() < 10.0f);
  CHECK_THAT(double(w.y()), WithinAbs(5.0, 1e-6));
}

// The kick policies' own rules, through a recording stand-in for the engine: which spheres get
// kicked, how often, and with what distribution (the engine-level physics is in
// tests/physics/driven_test.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/forcing/concepts.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "support/kick_recorder.hpp"
#include "support/refusal.hpp"

using namespace granlayer;

namespace {

// The ring of spheres the kick rules act on (support/kick_recorder.hpp), its generator
// seeded with 99.
struct Recorder : testing::KickRecorder {
  explicit Recorder(Index n) : KickRecorder(n, 99) {}
};

static_assert(KickContext<Recorder>);
static_assert(EventForcing<GlobalKick, Recorder>);
static_assert(EventForcing<LocalKick, Recorder>);
static_assert(EventForcing<HotWall, Recorder>);

bool ring_neighbours(Index a, Index b, Index n) { return (a + 1) % n == b || (b + 1) % n == a; }

}  // namespace

TEMPLATE_TEST_CASE("pair kicks go to two spheres other than the colliding pair, equal and opposite",
                   "[kicks]", GlobalKick, LocalKick) {
  const Index n = 50;
  Recorder ctx(n);
  TestType forcing(KickOptions{.kick = 0.3});
  forcing.begin(ctx);
  const int collisions = 20000;
  double squares = 0;
  for (int c = 0; c < collisions; ++c) {
    const Index i = c % n, j = (c * 7 + 3) % n == i ? (i + 1) % n : (c * 7 + 3) % n;
    ctx.kicks.clear();
    forcing.after_pair_collision(ctx, i, j);
    REQUIRE(ctx.kicks.size() == 2);
    const auto& a = ctx.kicks[0];
    const auto& b = ctx.kicks[1];
    REQUIRE(a.who != b.who);
    REQUIRE(a.who != i);
    REQUIRE(a.who != j);
    REQUIRE(b.who != i);
    REQUIRE(b.who != j);
    REQUIRE(a.dv == -b.dv);
    if constexpr (std::is_same_v<TestType, LocalKick>) REQUIRE(ring_neighbours(a.who, b.who, n));
    squares += a.dv.squaredNorm();
  }
  // E|dv|² = 3 kick², with standard deviation √6 kick² per kick.
  const double mean = squares / collisions;
  CHECK(std::abs(mean - 3 * 0.09) < 5 * std::sqrt(6.0) * 0.09 / std::sqrt(double(collisions)));
}

TEST_CASE("kicks per collision are given exactly, fractions carried over", "[kicks]") {
  for (const double per_collision : {0.25, 1.0, 2.5}) {
    Recorder ctx(20);
    GlobalKick forcing(KickOptions{.kick = 0.1, .per_collision = per_collision});
    for (int c = 0; c < 1000; ++c) forcing.after_pair_collision(ctx, 0, 1);
    CHECK(ctx.kicks.size() == std::size_t(2 * std::floor(1000 * per_collision)));
  }
}

TEST_CASE("the hot wall returns each kick to the next sphere at a plate", "[kicks]") {
  Recorder ctx(10);
  HotWall wall({.kick = 0.5});
  Vec3<double> total = Vec3<double>::Zero();
  for (int hit = 0; hit < 1001; ++hit) {
    wall.after_wall_collision(ctx, hit % 10, hit % 2);
    total += ctx.kicks.back().dv;
    REQUIRE(ctx.kicks.back().dv.z() == 0);
    // After an even number of hits every kick has been returned; after an odd one, one is owed.
    if (hit % 2 == 1) {
      REQUIRE(total.norm() < 1e-15);
    } else {
      REQUIRE((total + wall.owed_kick()).norm() < 1e-15);
    }
  }
}

TEST_CASE("bad kick settings are refused naming the parameter", "[kicks][errors]") {
  auto names = [](auto make, const char* parameter) { testing::check_refused_naming(make, parameter); };
  names([] { GlobalKick(KickOptions{.kick = 0}); }, "kick");
  names([] { LocalKick(KickOptions{.kick = -1}); }, "kick");
  names([] { GlobalKick(KickOptions{.per_collision = 0}); }, "kicks_per_collision");
  names([] { HotWall({.kick = 0.0}); }, "kick");
  names([] { HotWall({.kick = 0.1, .per_collision = 2}); }, "kicks_per_collision");
  Recorder tiny(3);
  GlobalKick forcing;
  names([&] { forcing.begin(tiny); }, "n");
}

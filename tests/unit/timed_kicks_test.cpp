// The clock-paced pair kicks on their own, through a recording stand-in for the time-stepped
// engine: how many kicks each step gives, to which spheres, with what distribution, and what a
// checkpoint of them continues (the engine-level physics is in tests/physics/kicked_soft_test.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/forcing/concepts.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "support/kick_recorder.hpp"
#include "support/refusal.hpp"

using namespace granlayer;
using Catch::Matchers::WithinRel;

namespace {

// The ring of spheres the kick rules act on (support/kick_recorder.hpp), its generator
// seeded with 17.
struct StepRecorder : testing::KickRecorder {
  StepRecorder(Index n, double dt) : KickRecorder(n, 17, dt) {}
};

static_assert(KickContext<StepRecorder>);
static_assert(StepForcing<TimedKicks<GlobalKick>, StepRecorder>);
static_assert(StepForcing<TimedKicks<LocalKick>, StepRecorder>);
static_assert(!TimedKicks<GlobalKick>::draws_neighbours);
static_assert(TimedKicks<LocalKick>::draws_neighbours);

bool ring_neighbours(Index a, Index b, Index n) { return (a + 1) % n == b || (b + 1) % n == a; }

}  // namespace

TEMPLATE_TEST_CASE("timed pair kicks go to two distinct spheres, equal and opposite",
                   "[kicks][timed]", GlobalKick, LocalKick) {
  const Index n = 40;
  const double dt = 1e-3;
  StepRecorder ctx(n, dt);
  // 0.7 pair kicks per step: steps give none or one, never two.
  TimedKicks<TestType> forcing(TimedKickOptions{.kick = 0.3, .rate = 0.7 / (double(n) * dt)});
  forcing.begin(ctx);
  double squares = 0;
  Index kicked_steps = 0;
  for (int step = 0; step < 30000; ++step) {
    ctx.kicks.clear();
    forcing.apply(ctx, step * dt, dt);
    REQUIRE((ctx.kicks.empty() || ctx.kicks.size() == 2));
    if (ctx.kicks.empty()) continue;
    ++kicked_steps;
    const auto& a = ctx.kicks[0];
    const auto& b = ctx.kicks[1];
    REQUIRE(a.who != b.who);
    REQUIRE(a.dv == -b.dv);
    if constexpr (std::is_same_v<TestType, LocalKick>) REQUIRE(ring_neighbours(a.who, b.who, n));
    squares += a.dv.squaredNorm();
  }
  CHECK(kicked_steps == forcing.kicks());
  // E|dv|² = 3 kick², with standard deviation √6 kick² per kick.
  const double mean = squares / double(kicked_steps);
  CHECK(std::abs(mean - 3 * 0.09) < 5 * std::sqrt(6.0) * 0.09 / std::sqrt(double(kicked_steps)));
}

TEST_CASE("timed kicks come at rate × N × time, fractions carried from step to step",
          "[kicks][timed]") {
  const Index n = 25;
  const double dt = 1e-4;
  for (const double per_step : {0.013, 0.5, 1.0, 3.7}) {
    StepRecorder ctx(n, dt);
    const double rate = per_step / (double(n) * dt);
    TimedKicks<GlobalKick> forcing(TimedKickOptions{.kick = 0.1, .rate = rate});
    const int steps = 10007;
    for (int step = 0; step < steps; ++step) forcing.apply(ctx, step * dt, dt);
    const double owed = rate * double(n) * dt * steps;
    INFO("pair kicks per step: " << per_step);
    CHECK(ctx.kicks.size() == std::size_t(2 * forcing.kicks()));
    // Every kick owed is given, but for the fraction below one still carried.
    CHECK(forcing.credit() >= 0);
    CHECK(forcing.credit() < 1);
    CHECK_THAT(double(forcing.kicks()) + forcing.credit(), WithinRel(owed, 1e-12));
    CHECK(std::abs(double(forcing.kicks()) - std::floor(owed)) <= 1);
  }
}

TEST_CASE("a checkpoint of timed kicks continues their draws and credit", "[kicks][timed]") {
  const Index n = 30;
  const double dt = 1e-3;
  TimedKicks<LocalKick> forcing(TimedKickOptions{.kick = 0.2, .rate = 0.37 / (double(n) * dt)});
  StepRecorder ctx(n, dt);
  for (int step = 0; step < 101; ++step) forcing.apply(ctx, step * dt, dt);
  StateWriter writer;
  writer(forcing, ctx.random());
  TimedKicks<LocalKick> restored;
  StepRecorder restored_ctx(n, dt);
  StateReader reader(writer.bytes());
  reader(restored, restored_ctx.random());
  reader.expect_end();
  CHECK(restored.kicks() == forcing.kicks());
  CHECK(restored.credit() == forcing.credit());
  CHECK(restored.options().kick == forcing.options().kick);
  CHECK(restored.options().rate == forcing.options().rate);
  ctx.kicks.clear();
  for (int step = 101; step < 300; ++step) {
    forcing.apply(ctx, step * dt, dt);
    restored.apply(restored_ctx, step * dt, dt);
  }
  REQUIRE(ctx.kicks.size() == restored_ctx.kicks.size());
  for (std::size_t k = 0; k < ctx.kicks.size(); ++k) {
    REQUIRE(ctx.kicks[k].who == restored_ctx.kicks[k].who);
    REQUIRE(ctx.kicks[k].dv == restored_ctx.kicks[k].dv);
  }
}

TEST_CASE("bad timed kick settings are refused naming the parameter", "[kicks][timed][errors]") {
  auto names = [](auto make, const char* parameter) { testing::check_refused_naming(make, parameter); };
  names([] { TimedKicks<GlobalKick>(TimedKickOptions{.kick = 0}); }, "kick");
  names([] { TimedKicks<LocalKick>(TimedKickOptions{.kick = std::nan("")}); }, "kick");
  names([] { TimedKicks<GlobalKick>(TimedKickOptions{.rate = 0}); }, "kick_rate");
  names([] { TimedKicks<GlobalKick>(TimedKickOptions{.rate = -1}); }, "kick_rate");
  names([] { TimedKicks<GlobalKick>(TimedKickOptions{.rate = INFINITY}); }, "kick_rate");
  // More than one pair kick per sphere and step.
  StepRecorder fine(10, 1.0 / 1024);
  TimedKicks<GlobalKick> fast(TimedKickOptions{.rate = 1025});
  names([&] { fast.begin(fine); }, "kick_rate");
  TimedKicks<GlobalKick> limit(TimedKickOptions{.rate = 1024});
  CHECK_NOTHROW(limit.begin(fine));
  StepRecorder single(1, 1e-3);
  TimedKicks<GlobalKick> forcing;
  names([&] { forcing.begin(single); }, "n");
}

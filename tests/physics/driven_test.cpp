// Random driving (global kicks, local kicks, hot wall) and the global energy sink in the
// event-driven engine, against conservation laws and exact bookkeeping identities:
//  - pair kicks conserve momentum exactly (to rounding); the hot wall leaves the in-plane
//    momentum at its initial value plus the one kick still owed;
//  - energy in − energy out = change of kinetic energy, exactly (to rounding);
//  - the O(1) global sink gives the trajectory of rescaling every velocity and re-predicting
//    every event, and holds the kinetic energy to rounding;
//  - a driven inelastic gas reaches a steady state: injected and dissipated power agree and the
//    temperature does not drift, within errors from block averages.
#include <catch2/catch.hpp>

#include <cmath>
#include <type_traits>
#include <vector>

#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"

using namespace granlayer;
using Catch::Matchers::WithinRel;

namespace {

template <class F, class D = InelasticCollisions, class N = ShellLists>
struct Driven : HardSpherePolicies {
  using forcing = F;
  using dissipation = D;
  using neighbors = N;
};

// The reference for the O(1) sink: the same rule, carried out by kicking every sphere to its
// rescaled velocity, which re-predicts every event (O(N) per kick).
struct RecomputingSink {
  static constexpr bool elastic_collisions = true;
  double target_energy = 0;
  template <class Context>
  void begin(Context& ctx) {
    target_energy = kinetic(ctx);
  }
  template <class Context>
  void after_energy_input(Context& ctx) {
    const double f = std::sqrt(target_energy / kinetic(ctx));
    for (Index i = 0; i < ctx.size(); ++i) ctx.kick(i, (f - 1) * ctx.velocity(i));
  }
  template <class Context>
  static double kinetic(const Context& ctx) {
    double sum = 0;
    for (Index i = 0; i < ctx.size(); ++i) sum += ctx.velocity(i).squaredNorm();
    return 0.5 * sum;
  }
};

template <class Policies, class G>
EventDrivenEngine<G, Policies> start(const G& g, Index n, std::uint64_t seed, double e,
                                     typename Policies::forcing forcing = {},
                                     typename Policies::dissipation dissipation = {}) {
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(g, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  const EventDrivenOptions options{.tc_duration = e < 1 ? 1e-6 : 0.0};
  return EventDrivenEngine<G, Policies>({.geometry = g,
                                         .positions = r,
                                         .velocities = v,
                                         .collision = HardSphereCollision<>{e, e},
                                         .options = options,
                                         .forcing = forcing,
                                         .dissipation = dissipation,
                                         .seed = seed});
}

// Rounding bound for a sum of M vectors of size ~v: a few ulps of v per term, random signs.
double rounding_bound(double v, double terms) { return 64 * 2.2e-16 * v * std::sqrt(terms + 1); }

}  // namespace

TEMPLATE_TEST_CASE("pair kicks conserve momentum exactly", "[driven][physics]", GlobalKick,
                   LocalKick) {
  // In the periodic box every component is conserved; in the slab the in-plane ones.
  SECTION("periodic box") {
    const PeriodicBox<> box = cubic_box_for_density<double>(500, 0.5);
    auto engine = start<Driven<TestType>>(box, 500, 3, 0.9, TestType(KickOptions{.kick = 0.2}));
    const Vec3<double> p0 = engine.momentum();
    engine.run_collisions(100000);
    const double terms = double(engine.counts().collisions) * 2 * 3;  // kicks and collisions
    CHECK((engine.momentum() - p0).norm() < rounding_bound(3.0, terms));
    engine.check_invariants();
  }
  SECTION("slab") {
    const Slab<> slab = square_slab_for_density<double>(500, 0.6);
    auto engine = start<Driven<TestType>>(slab, 500, 5, 0.9, TestType(KickOptions{.kick = 0.2}));
    const Vec3<double> p0 = engine.momentum();
    engine.run_collisions(100000);
    const double terms = double(engine.counts().collisions) * 2 * 3;
    CHECK((engine.momentum() - p0).template head<2>().norm() < rounding_bound(3.0, terms));
    engine.check_invariants();
  }
}

TEST_CASE("the hot wall keeps the in-plane momentum one owed kick from its start", "[driven][physics]") {
  const Slab<> slab = square_slab_for_density<double>(400, 0.6);
  auto engine = start<Driven<HotWall>>(slab, 400, 7, 0.9, HotWall({.kick = 0.3}));
  const Vec3<double> p0 = engine.momentum();
  for (int block = 0; block < 100; ++block) {
    engine.run_collisions(1000);
    const Vec3<double> drift = engine.momentum() - p0;
    const Vec3<double> owed = -engine.forcing().owed_kick();  // what was given and not yet returned
    INFO("block " << block);
    REQUIRE((drift - owed).head<2>().norm() < rounding_bound(3.0, 2e5));
  }
  CHECK(engine.counts().wall_collisions > 10000);
}

TEMPLATE_TEST_CASE("energy in minus energy out is the change of kinetic energy", "[driven][physics]",
                   GlobalKick, LocalKick, HotWall) {
  // Exact bookkeeping: every velocity change is either a kick (in) or a dissipating collision
  // (out); the identity holds to the rounding of the sums.
  const Slab<> slab = square_slab_for_density<double>(400, 0.6);
  auto engine = start<Driven<TestType>>(slab, 400, 11, 0.8);
  const double e0 = engine.kinetic_energy();
  engine.run_collisions(100000);
  const auto accounts = engine.energy_accounts();
  CHECK(accounts.injected > 0);
  CHECK(accounts.dissipated > 0);
  const double change = engine.kinetic_energy() - e0;
  CHECK(std::abs(accounts.injected - accounts.dissipated - change) <
        1e-9 * (accounts.injected + accounts.dissipated));
}

TEMPLATE_TEST_CASE("the O(1) global sink gives the trajectory of rescaling everything",
                   "[driven][physics]", GlobalKick, LocalKick, HotWall) {
  // Same seed, same kicks: the only difference is how the rescaling is carried out. Chaos
  // amplifies rounding by about e per collision of a sphere, so compare after five collisions
  // per sphere (as the clock-rebase test does).
  const Slab<> slab = square_slab_for_density<double>(200, 0.6);
  auto fast = start<Driven<TestType, GlobalSink>>(slab, 200, 13, 1.0);
  auto slow = start<Driven<TestType, RecomputingSink>>(slab, 200, 13, 1.0);
  fast.run_collisions(500);
  slow.run_collisions(500);
  CHECK(fast.counts().wall_collisions == slow.counts().wall_collisions);
  CHECK_THAT(fast.time(), WithinRel(slow.time(), 1e-9));
  CHECK((fast.positions() - slow.positions()).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((fast.velocities() - slow.velocities()).cwiseAbs().maxCoeff() < 1e-7);
  CHECK(fast.scale() != 1.0);
  fast.check_invariants();
}

TEMPLATE_TEST_CASE("the global sink holds the kinetic energy to rounding", "[driven][physics]",
                   GlobalKick, HotWall) {
  const Slab<> slab = square_slab_for_density<double>(500, 0.7);
  auto engine = start<Driven<TestType, GlobalSink>>(slab, 500, 17, 1.0, TestType(), GlobalSink{});
  const double e0 = engine.kinetic_energy();
  engine.run_collisions(1000000);
  CHECK(std::abs(engine.kinetic_energy() / e0 - 1) < 1e-12);
  // Energy was injected and taken out again, in equal measure.
  const auto accounts = engine.energy_accounts();
  CHECK(accounts.injected > 0.01 * e0);
  CHECK_THAT(accounts.dissipated, WithinRel(accounts.injected, 1e-9));
  CHECK(engine.largest_overlap() < 1e-9);
  engine.check_invariants();
}

TEST_CASE("kicks come at the rate asked for", "[driven]") {
  // With one kick per collision every collision changes two more velocities; count them through
  // the energy input of kicks of known variance: E[injected per kick] = 3 kick² (two spheres,
  // three components, ½ each) for spheres whose velocities are uncorrelated with the kick.
  const PeriodicBox<> box = cubic_box_for_density<double>(500, 0.3);
  for (const double per_collision : {0.5, 1.0, 3.0}) {
    auto engine = start<Driven<GlobalKick, GlobalSink>>(
        box, 500, 19, 1.0, GlobalKick(KickOptions{.kick = 0.05, .per_collision = per_collision}));
    engine.run_collisions(200000);
    const double kicks = 200000 * per_collision;
    const double expected = 3 * 0.05 * 0.05 * kicks;
    // Each kick's energy 0.5(|v+dv|² − |v|²) + 0.5(|w−dv|² − |w|²) = dv·(v−w) + |dv|²: the
    // first term has mean 0 and variance 2 kick² T·3 per kick (T = 1): a 5-sigma window.
    const double sd = std::sqrt(kicks * (2 * 0.05 * 0.05 * 3 * 1.0 + 6 * std::pow(0.05, 4)));
    INFO("per_collision " << per_collision);
    CHECK(std::abs(engine.energy_accounts().injected - expected) < 5 * sd);
  }
}

TEMPLATE_TEST_CASE("a driven inelastic gas reaches a steady state", "[driven][physics]",
                   GlobalKick, LocalKick, HotWall) {
  // e = 0.9: after a transient, injected and dissipated power agree and the temperature is
  // stationary. Errors come from the samples themselves.
  const Slab<> slab = square_slab_for_density<double>(500, 0.6);
  TestType forcing = [] {
    if constexpr (std::is_same_v<TestType, HotWall>) {
      return HotWall({.kick = 0.5});
    } else {
      return TestType(KickOptions{.kick = 0.2});
    }
  }();
  auto engine = start<Driven<TestType>>(slab, 500, 23, 0.9, forcing);
  engine.run_collisions(200000);  // transient
  engine.start_measurement();
  std::vector<double> temperatures;
  for (int k = 0; k < 400; ++k) {
    engine.run_collisions(1000);
    temperatures.push_back(2 * engine.kinetic_energy() / (3.0 * 500));
  }
  const auto accounts = engine.energy_accounts();
  // Balance: injected − dissipated is the change of kinetic energy over the window, which in a
  // steady state is the difference of two samples of a fluctuating energy: within 4 √2 of its
  // standard deviation, measured from the samples.
  double mean = 0, squares = 0;
  for (const double t : temperatures) mean += t;
  mean /= double(temperatures.size());
  for (const double t : temperatures) squares += (t - mean) * (t - mean);
  const double energy_sd = 1.5 * 500 * std::sqrt(squares / double(temperatures.size() - 1));
  CHECK(std::abs(accounts.injected - accounts.dissipated) < 4 * std::sqrt(2.0) * energy_sd);
  CHECK(accounts.injected > 100 * energy_sd);  // so the balance is a real test
  // No drift: the third and fourth quarters agree within four standard errors of their
  // difference. The samples are correlated; the error of a quarter's mean is estimated by block
  // averaging the whole second half (more blocking levels than a quarter alone has, so slow
  // correlations are not missed) and scaled by √2 to a quarter's length.
  BlockAverage third, fourth, second_half;
  for (int k = 200; k < 300; ++k) third.add(temperatures[std::size_t(k)]);
  for (int k = 300; k < 400; ++k) fourth.add(temperatures[std::size_t(k)]);
  for (int k = 200; k < 400; ++k) second_half.add(temperatures[std::size_t(k)]);
  const double quarter_error = std::sqrt(2.0) * second_half.standard_error();
  CHECK(std::abs(third.mean() - fourth.mean()) < 4 * std::sqrt(2.0) * quarter_error);
  CHECK(engine.largest_overlap() < 1e-9);
  engine.check_invariants();  // and no sphere outside the plates
}

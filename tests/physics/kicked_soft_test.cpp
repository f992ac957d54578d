// Soft spheres driven by clock-paced pair kicks (forcing/timed_kicks.hpp): what a kick must
// conserve and put in, how many come, where local kicks land, and the steady state of a kicked
// inelastic gas, where what the kicks put in the contacts dissipate. References: a pair kick
// with independent N(0, kick²) components changes Σ½|v|² by |Δv|² + Δv·(v_a − v_b), whose mean
// is 3 kick² and whose variance is 6 kick⁴ + kick² E|v_a − v_b|²; the energy accounts of the
// engine close exactly in a scene without forces (the file comment of engine/time_stepped.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "support/soft_scenes.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter (m)

// Smooth spheres between still plates, no gravity, kicked, with energy accounts.
template <class Rule>
struct KickedGas : SmoothFree {
  using probe = PlateWorkTotals<>;
  using forcing = TimedKicks<Rule>;
};

SmoothSpringDashpot<> paper_smooth() { return SmoothSpringDashpot<>::paper(); }

// dt of the paper's contacts at the default 50 steps per contact.
double paper_dt() { return paper_smooth().contact_time() / TimeStepOptions<>{}.steps_per_contact; }

// A melted-enough gas: 300 spheres in 16σ × 16σ × 1.75σ (ρ = 0.67), T/m = 1e-4 m²/s².
template <class Rule>
TimeSteppedEngine<KickedGas<Rule>> kicked_gas(TimedKickOptions kicks, std::uint64_t seed = 3) {
  const Slab<> slab{.lx = 16 * sigma, .ly = 16 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  Random random(seed);
  SoftSphereStore<> store(300);
  store.positions() = lattice_placement(slab, 300, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  return TimeSteppedEngine<KickedGas<Rule>>({.geometry = slab,
                                             .particles = store,
                                             .collision = paper_smooth(),
                                             .forcing = TimedKicks<Rule>(kicks),
                                             .seed = seed});
}

// side × side spheres at rest on a square grid `spacing` σ apart, midway between the plates:
// spacing > 1 and short runs keep every sphere out of contact, so only the kicks act.
template <class Rule>
TimeSteppedEngine<KickedGas<Rule>> resting_grid(Index side, double spacing, TimedKickOptions kicks,
                                                int threads = 1) {
  const double l = double(side) * spacing * sigma;
  const Slab<> slab{.lx = l, .ly = l, .height = 1.75 * sigma, .diameter = sigma};
  SoftSphereStore<> store(side * side);
  for (Index i = 0; i < side; ++i) {
    for (Index j = 0; j < side; ++j) {
      store.positions().col(i * side + j) << (double(i) + 0.5) * spacing * sigma,
          (double(j) + 0.5) * spacing * sigma, 0.875 * sigma;
    }
  }
  store.velocities().setZero();
  return TimeSteppedEngine<KickedGas<Rule>>({.geometry = slab,
                                             .particles = store,
                                             .collision = paper_smooth(),
                                             .options = {.threads = threads},
                                             .forcing = TimedKicks<Rule>(kicks),
                                             .seed = 11});
}

double total_energy(const auto& engine) {
  return engine.kinetic_energy() + engine.pair_elastic_energy() + engine.plate_elastic_energy();
}

double standard_deviation(const std::vector<double>& samples) {
  double mean = 0;
  for (const double x : samples) mean += x / double(samples.size());
  double squares = 0;
  for (const double x : samples) squares += (x - mean) * (x - mean);
  return std::sqrt(squares / double(samples.size() - 1));
}

}  // namespace

TEMPLATE_TEST_CASE("Pair kicks conserve momentum to rounding", "[kicks][soft]", GlobalKick,
                   LocalKick) {
  SECTION("a kicked gas: the smooth plates push along z only, so x and y are conserved") {
    auto engine = kicked_gas<TestType>({.kick = 0.01, .rate = 50});
    const Vec3<double> p0 = engine.particles().velocities().rowwise().sum();
    for (int chunk = 0; chunk < 5; ++chunk) engine.run(1000);
    REQUIRE(engine.forcing().kicks() > 1000);
    const Vec3<double> p = engine.particles().velocities().rowwise().sum();
    const double scale = engine.particles().velocities().cwiseAbs().sum();
    CHECK(std::abs(p.x() - p0.x()) < 1e-12 * scale);
    CHECK(std::abs(p.y() - p0.y()) < 1e-12 * scale);
  }
  SECTION("spheres out of contact: all three components stay zero") {
    // 0.7 pair kicks per step.
    auto engine = resting_grid<TestType>(12, 1.2, {.kick = 0.001, .rate = 0.7 / (144 * paper_dt())});
    engine.run(300);
    REQUIRE(engine.forcing().kicks() > 150);
    const Vec3<double> p = engine.particles().velocities().rowwise().sum();
    const double scale = engine.particles().velocities().cwiseAbs().sum();
    REQUIRE(scale > 0);
    CHECK(p.cwiseAbs().maxCoeff() < 1e-14 * scale);
  }
}

TEST_CASE("The kick count is rate × N × elapsed time to within the credit", "[kicks][soft]") {
  const double rate = 37.5;  // per sphere per second: about 0.06 pair kicks per step
  auto engine = kicked_gas<GlobalKick>({.kick = 0.01, .rate = rate});
  // Runs of several lengths: the credit carries across run() calls as across steps.
  for (const Index steps : {1, 7, 100, 2500, 3}) {
    engine.run(steps);
    const double owed = rate * 300 * double(engine.steps()) * engine.dt();
    INFO("after " << engine.steps() << " steps");
    CHECK_THAT(double(engine.forcing().kicks()) + engine.forcing().credit(), WithinRel(owed, 1e-12));
    CHECK(engine.forcing().credit() >= 0);
    CHECK(engine.forcing().credit() < 1);
    CHECK(std::abs(double(engine.forcing().kicks()) - rate * 300 * engine.time()) < 1 + 1e-9);
  }
}

TEST_CASE("A pair kick puts in 3 kick² on average, all of it into the accounts",
          "[kicks][soft]") {
  // 20164 spheres 2σ apart, 100 pair kicks per step for 100 steps: each sphere takes part in
  // about one kick, none touches another or a plate.
  const Index side = 142;
  const double kick = 0.01;
  auto engine = resting_grid<GlobalKick>(
      side, 2.0, {.kick = kick, .rate = 100 / (double(side * side) * paper_dt())});
  engine.run(60);
  engine.run(40);
  const auto& accounts = engine.energy_accounts();
  const double kicks = double(engine.forcing().kicks());
  REQUIRE(kicks > 9990);
  // Nothing else acted: the kinetic energy (from zero) is what the accounts say the kicks put in.
  CHECK(accounts.plate_work[0] == 0);
  CHECK(accounts.plate_work[1] == 0);
  CHECK(accounts.dissipated_pair_normal == 0);
  CHECK(engine.pair_elastic_energy() == 0);
  CHECK_THAT(accounts.injected_by_kicks, WithinRel(engine.kinetic_energy(), 1e-12));
  // The mean per kick against 3 kick². Its variance per kick is 6 kick⁴ + kick² E|v_a − v_b|²,
  // kicks uncorrelated; E|v_a − v_b|² ≤ 2 E(|v_a|² + |v_b|²) = 12 kick² × (2k/N) at the k-th
  // kick, so over K kicks the variance of the sum is at most 6 kick⁴ K (1 + 2K/N).
  const double n = double(side * side);
  const double error = kick * kick * std::sqrt(6 * (1 + 2 * kicks / n) / kicks);
  CHECK_THAT(accounts.injected_by_kicks / kicks, WithinAbs(3 * kick * kick, 4 * error));
}

TEST_CASE("Local kick partners are neighbours in the Verlet list, global ones need not be",
          "[kicks][soft]") {
  // 144 spheres at rest 1.2σ apart (periodic): each listed with its four nearest, within
  // (1 + skin) σ = 1.3σ, and touching none. 0.7 pair kicks per step: none or one per step, so
  // the spheres whose velocity a step changed are its kicked pair.
  const double rate = 0.7 / (144 * paper_dt());
  // The pairs are those of a one-thread twin's list: on several threads each thread lists
  // its own pairs, of spheres it has renumbered.
  const auto kicked_pairs = [&](auto engine, const auto& twin) {
    std::set<std::pair<Index, Index>> listed;
    twin.neighbor_list().for_each_pair(twin.particles().positions(),
                                       [&](Index i, Index j, const Vec3<double>&) {
                                         listed.insert({std::min(i, j), std::max(i, j)});
                                       });
    const Index builds = engine.list_refreshes().rebuilds;
    std::vector<bool> found;
    for (int step = 0; step < 400; ++step) {
      const Matrix3X<double> before = engine.particles().velocities();
      engine.step();
      std::vector<Index> changed;
      for (Index i = 0; i < 144; ++i) {
        if ((engine.particles().velocities().col(i) - before.col(i)).squaredNorm() > 0) {
          changed.push_back(i);
        }
      }
      REQUIRE((changed.empty() || changed.size() == 2));
      if (changed.size() == 2) found.push_back(listed.count({changed[0], changed[1]}) == 1);
    }
    // The list stood still (it is the one read above).
    REQUIRE(engine.list_refreshes().rebuilds == builds);
    return found;
  };
  const TimedKickOptions kicks{.kick = 0.001, .rate = rate};
  const auto twin = resting_grid<LocalKick>(12, 1.2, kicks);
  const std::vector<bool> local = kicked_pairs(resting_grid<LocalKick>(12, 1.2, kicks), twin);
  const std::vector<bool> global = kicked_pairs(resting_grid<GlobalKick>(12, 1.2, kicks), twin);
  const std::vector<bool> local_two =
      kicked_pairs(resting_grid<LocalKick>(12, 1.2, kicks, /*threads=*/2), twin);
  REQUIRE(local.size() > 250);
  REQUIRE(global.size() > 250);
  REQUIRE(local_two.size() > 250);
  CHECK(std::count(local.begin(), local.end(), true) == std::ptrdiff_t(local.size()));
  CHECK(std::count(local_two.begin(), local_two.end(), true) == std::ptrdiff_t(local_two.size()));
  // A global pair is listed with probability 4/143: far fewer than all (the check can fail).
  CHECK(std::count(global.begin(), global.end(), true) < std::ptrdiff_t(global.size() / 5));
}

TEMPLATE_TEST_CASE("A kicked inelastic gas settles where the kicks balance the dissipation",
                   "[kicks][soft]", GlobalKick, LocalKick) {
  // Smooth spheres, e = 0.869 between spheres and 0.905 at the still plates, no gravity: the
  // kicks (3 kick² × rate = 1.5e-3 W/kg per sphere) alone keep it moving. It settles within
  // about 0.05 s (a few collisions per sphere, whose losses (1 − e²) outrun the start).
  const double kick = 0.01;
  auto engine = kicked_gas<TestType>({.kick = kick, .rate = 5});
  engine.run_for(0.2);
  struct Window {
    BlockAverage temperature;  // Σ½|v|² / N: kinetic energy per sphere per unit mass
    BlockAverage energy;       // kinetic plus elastic, in all
    double injected = 0, dissipated = 0, residual = 0, kicks = 0;
  };
  const auto window = [&]() {
    Window w;
    engine.start_measurement();
    const Index kicks_before = engine.forcing().kicks();
    const double e0 = total_energy(engine);
    for (int sample = 0; sample < 150; ++sample) {
      engine.run_for(0.002);
      w.temperature.add(engine.kinetic_energy() / 300);
      w.energy.add(total_energy(engine));
    }
    const auto& a = engine.energy_accounts();
    w.injected = a.injected_by_kicks;
    w.dissipated = a.dissipated_pair_normal + a.dissipated_plate_normal;
    w.residual = a.injected_by_kicks + a.drive_work - (total_energy(engine) - e0) - w.dissipated;
    w.kicks = double(engine.forcing().kicks() - kicks_before);
    return w;
  };
  const Window first = window();
  const Window second = window();
  for (const Window* w : {&first, &second}) {
    // The budget closes to O(dt), as the plates' own (the dashpots see half-step velocities).
    CHECK(std::abs(w->residual) < 0.01 * w->dissipated);
    // Steady: what came in went out, to within the energy's own fluctuation between the window's
    // ends (√2 times its standard deviation over the window), 4 of them.
    const double spread = std::sqrt(2.0) * standard_deviation(w->energy.samples());
    CHECK(std::abs(w->injected - w->dissipated) < 4 * spread + std::abs(w->residual));
    // What the kicks put in, against 3 kick² per kick: variance per kick 6 kick⁴ + kick² E|Δv|²
    // of the pair's relative velocity, at most 4 ⟨|v|²⟩ = 8 × the kinetic energy per sphere.
    const double per_kick_variance =
        6 * std::pow(kick, 4) + kick * kick * 8 * w->temperature.mean();
    CHECK_THAT(w->injected, WithinAbs(3 * kick * kick * w->kicks,
                                      4 * std::sqrt(per_kick_variance * w->kicks)));
  }
  // One temperature in both windows, within their block-averaged errors.
  const double error = std::hypot(first.temperature.standard_error(),
                                  second.temperature.standard_error());
  CHECK(std::abs(first.temperature.mean() - second.temperature.mean()) < 4 * error);
  CHECK(error < 0.1 * first.temperature.mean());
}

// The reference paper's vibrated layer (N = 2000, L = 44σ, H = 1.75σ, 60 Hz, Γ = 3, g = 9.80
// m/s²) run by both engines for the same simulated time: one plate period per iteration, from
// the same lattice start settled for 0.2 s by each engine. The event-driven engine runs smooth
// hard spheres with the restitutions the soft contacts give (0.869, 0.905) in granlayer-hard's
// units (σ, seconds); the soft engine the paper's rough spheres, and smooth ones. The counter
// `periods_per_second` compares them directly: simulated periods per wall-clock second.
//
// Also the cost of one sphere–plate time: the transcendental root search for a vibrated plate
// under gravity against the straight-line division of still plates without gravity.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <type_traits>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/engine/plate_contact_time.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;  // m
constexpr double g = 9.80;             // m/s²
constexpr double frequency = 60;       // Hz
constexpr double gamma_accel = 3;
constexpr Index spheres = 2000;
constexpr double settle = 0.2;  // s

struct HardLayer : HardSpherePolicies {
  using plates = VibratedPlates<double>;
  using body_force = Gravity<double>;
};
struct RoughLayer : SoftSpherePolicies<> {};
struct SmoothLayer : SoftSpherePolicies<> {
  using store = SoftSphereStore<>;
  using collision = SmoothSpringDashpot<>;
};

// The same start for every engine: the lattice of the runners, T/m = 1e-4 m²/s².
struct Start {
  Matrix3X<double> positions, velocities;  // in σ and σ/s
};
const Start& start() {
  static const Start s = [] {
    const Slab<> slab{.lx = 44, .ly = 44, .height = 1.75};
    Random random(1);
    Start out{lattice_placement(slab, spheres, random), Matrix3X<double>(3, spheres)};
    thermal_velocities(out.velocities, 1e-4 / (sigma * sigma), random);
    return out;
  }();
  return s;
}

EventDrivenEngine<Slab<>, HardLayer> hard_layer() {
  const Slab<> slab{.lx = 44, .ly = 44, .height = 1.75};
  const double g_sigma = g / sigma;
  EventDrivenEngine<Slab<>, HardLayer> engine(
      {.geometry = slab,
       .positions = start().positions,
       .velocities = start().velocities,
       .collision = {.restitution = 0.869, .wall_restitution = 0.905},
       .options = {.tc_duration = 1e-6},
       .plates = VibratedPlates<double>::from_acceleration(gamma_accel, frequency, g_sigma),
       .body_force = {.acceleration = g_sigma}});
  engine.run_until(settle);
  return engine;
}

template <class Policies>
TimeSteppedEngine<Policies> soft_layer() {
  const Slab<> slab{.lx = 44 * sigma, .ly = 44 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  typename Policies::store store(spheres);
  store.positions() = start().positions * sigma;
  store.velocities() = start().velocities * sigma;
  typename Policies::collision contacts;
  if constexpr (std::is_same_v<typename Policies::collision, SpringDashpot<>>) {
    contacts = SpringDashpot<>::paper();
  } else {
    contacts = SmoothSpringDashpot<>::paper();
  }
  TimeSteppedEngine<Policies> engine(
      {.geometry = slab,
       .particles = store,
       .collision = contacts,
       .plates = VibratedPlates<>::from_acceleration(gamma_accel, frequency, g),
       .body_force = {.acceleration = g}});
  engine.run_for(settle);
  return engine;
}

void BM_VibratedLayerHard(benchmark::State& state) {
  auto engine = hard_layer();
  const std::int64_t events0 = engine.counts().events();
  const std::int64_t collisions0 = engine.counts().collisions;
  double periods = 0;
  for (auto _ : state) {
    engine.run_until(engine.time() + 1 / frequency);
    periods += 1;
  }
  state.counters["periods_per_second"] = benchmark::Counter(periods, benchmark::Counter::kIsRate);
  state.counters["events_per_second"] =
      benchmark::Counter(double(engine.counts().events() - events0), benchmark::Counter::kIsRate);
  state.counters["collisions_per_second"] = benchmark::Counter(
      double(engine.counts().collisions - collisions0), benchmark::Counter::kIsRate);
  state.counters["events_per_period"] = double(engine.counts().events() - events0) / periods;
  if (engine.largest_overlap() > 1e-9) state.SkipWithError("overlap after the run");
}
BENCHMARK(BM_VibratedLayerHard)->Unit(benchmark::kMillisecond);

template <class Policies>
void BM_VibratedLayerSoft(benchmark::State& state) {
  auto engine = soft_layer<Policies>();
  const Index steps = engine.steps_for(1 / frequency);
  double periods = 0;
  for (auto _ : state) {
    engine.run(steps);
    periods += 1;
  }
  state.counters["periods_per_second"] = benchmark::Counter(periods, benchmark::Counter::kIsRate);
  state.counters["particle_steps_per_second"] = benchmark::Counter(
      periods * double(steps) * double(spheres), benchmark::Counter::kIsRate);
}
BENCHMARK_TEMPLATE(BM_VibratedLayerSoft, RoughLayer)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_VibratedLayerSoft, SmoothLayer)->Unit(benchmark::kMillisecond);

// Random sphere–plate cases of the layer: a sphere anywhere in the gap moving at up to
// 60 σ/s, the plate at any phase.
struct PlateCase {
  plate_contact::GapFunction gap;
  double z, vz;
};
std::vector<PlateCase> plate_cases() {
  Random random(3);
  std::vector<PlateCase> cases(1024);
  const double g_sigma = g / sigma;
  const auto plates = VibratedPlates<double>::from_acceleration(gamma_accel, frequency, g_sigma);
  for (PlateCase& c : cases) {
    c.z = 0.5 + random.uniform(0, 0.75);
    c.vz = random.uniform(-60, 60);
    const double phase = random.uniform(0, 2 * std::numbers::pi);
    c.gap = {.c0 = c.z - 0.5 - plates.amplitude * std::sin(phase), .c1 = c.vz, .c2 = -g_sigma,
             .q = -plates.amplitude, .omega = plates.angular_frequency(), .phase = phase};
  }
  return cases;
}

void BM_PlateContactVibrated(benchmark::State& state) {
  const std::vector<PlateCase> cases = plate_cases();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(plate_contact::earliest_contact(cases[k].gap, 0.05));
    k = (k + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlateContactVibrated);

void BM_PlateContactStill(benchmark::State& state) {
  const std::vector<PlateCase> cases = plate_cases();
  std::size_t k = 0;
  for (auto _ : state) {
    int plate = 0;
    benchmark::DoNotOptimize(free_flight::plate_collision_time(cases[k].z, cases[k].vz, 0.5, 1.25, plate));
    k = (k + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlateContactStill);

}  // namespace

BENCHMARK_MAIN();

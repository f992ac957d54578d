// The event-driven engine's innermost operations, each alone in cache: one pair collision-time
// prediction (free flight) and one plate-time prediction. A table of 4096
// random pairs at contact-range separations is cycled, so branches see a realistic mix of
// approaching, receding and missing pairs. Items are predictions.
#include <benchmark/benchmark.h>

#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/free_flight.hpp"

using namespace granlayer;

namespace {

struct PairSample {
  Vec3<double> r;
  Vec3<double> v;
};

std::vector<PairSample> pair_samples() {
  Random random(5);
  std::vector<PairSample> samples(4096);
  for (PairSample& s : samples) {
    // Separations between σ and 1.4σ in random directions, thermal relative velocities.
    Vec3<double> d(random.normal(), random.normal(), random.normal());
    s.r = d.normalized() * random.uniform(1.0, 1.4);
    s.v = Vec3<double>(random.normal(), random.normal(), random.normal()) * std::sqrt(2.0);
  }
  return samples;
}

void BM_FreeFlight_PairCollisionTime(benchmark::State& state) {
  const std::vector<PairSample> samples = pair_samples();
  std::size_t k = 0;
  double sink = 0;
  for (auto _ : state) {
    const PairSample& s = samples[k++ & 4095];
    const double t = free_flight::pair_collision_time(s.r, s.v, 1.0);
    sink += t < free_flight::never ? t : 0.0;
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FreeFlight_PlateCollisionTime(benchmark::State& state) {
  const std::vector<PairSample> samples = pair_samples();
  std::size_t k = 0;
  double sink = 0;
  for (auto _ : state) {
    const PairSample& s = samples[k++ & 4095];
    int plate = 0;
    sink += free_flight::plate_collision_time(0.5 + 0.5 * (s.r.z() + 1.4) / 2.8 * 0.75, s.v.z(),
                                              0.5, 1.25, plate);
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_FreeFlight_PairCollisionTime);
BENCHMARK(BM_FreeFlight_PlateCollisionTime);

BENCHMARK_MAIN();

// The event-driven engine's innermost operations, each alone in cache: one pair collision-time
// prediction (free flight), one plate-time prediction, and the earliest contact among a
// sphere's candidates, one at a time against batched (ContactBatch). A table of 2^15 random
// pairs at contact-range separations is cycled, so branches see a realistic mix of
// approaching, receding and missing pairs. Items are pair predictions.
#include <benchmark/benchmark.h>

#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/contact_batch.hpp"
#include "granlayer/engine/free_flight.hpp"

using namespace granlayer;

namespace {

// Large enough that a branch predictor cannot learn the sequence of outcomes (with a table of
// 4096 it does, and one-at-a-time prediction then looks four times faster than it is),
// small enough for the second-level cache.
constexpr std::size_t table_size = std::size_t(1) << 15;

struct PairSample {
  Vec3<double> r;
  Vec3<double> v;
};

std::vector<PairSample> pair_samples() {
  Random random(5);
  std::vector<PairSample> samples(table_size);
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
    const PairSample& s = samples[k++ & (table_size - 1)];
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
    const PairSample& s = samples[k++ & (table_size - 1)];
    int plate = 0;
    sink += free_flight::plate_collision_time(0.5 + 0.5 * (s.r.z() + 1.4) / 2.8 * 0.75, s.v.z(),
                                              0.5, 1.25, plate);
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations());
}

// The earliest of `state.range(0)` candidates (8 is a shell list at ρ = 0.75), tested one by one
// with early exits, as a prediction did before batching.
void BM_Candidates_OneByOne(benchmark::State& state) {
  const std::vector<PairSample> samples = pair_samples();
  const auto size = static_cast<std::size_t>(state.range(0));
  std::size_t k = 0;
  for (auto _ : state) {
    double best = free_flight::never;
    for (std::size_t c = 0; c < size; ++c) {
      const PairSample& s = samples[k++ & (table_size - 1)];
      best = std::min(best, free_flight::pair_collision_time(s.r, s.v, 1.0, best));
    }
    benchmark::DoNotOptimize(best);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_Candidates_Batched(benchmark::State& state) {
  const std::vector<PairSample> samples = pair_samples();
  const auto size = static_cast<std::size_t>(state.range(0));
  std::size_t k = 0;
  ContactBatch batch;
  for (auto _ : state) {
    double best = free_flight::never;
    std::int32_t who = -1;
    for (std::size_t c = 0; c < size; ++c) {
      const PairSample& s = samples[k++ & (table_size - 1)];
      batch.add(std::int32_t(c), s.r, s.v);
    }
    batch.take_earliest(1.0, best, who);
    benchmark::DoNotOptimize(best);
    benchmark::DoNotOptimize(who);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_FreeFlight_PairCollisionTime);
BENCHMARK(BM_FreeFlight_PlateCollisionTime);
BENCHMARK(BM_Candidates_OneByOne)->Arg(8)->Arg(16)->Arg(32);
BENCHMARK(BM_Candidates_Batched)->Arg(8)->Arg(16)->Arg(32);

BENCHMARK_MAIN();

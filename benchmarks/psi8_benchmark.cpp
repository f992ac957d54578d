// Ψ8 measurement: Psi8Meter (column cell grid, e^{8iθ} by squarings) against the O(N²) loop with
// atan2 that one writes from the definition.
//
// Scenes as in cell_grid_benchmark.cpp: the paper's slab (H = 1.75σ) holding the two-layer
// square crystal at ρ = 0.75 (Lattice, Ψ8 = 1, particles in site order) or a random insertion at
// ρ = 0.4 (Disordered, particles in insertion order; insertion jams near 0.48 in this slab).
// Counters: "psi8", the measured global value, and "neighbours", the mean n_i within the 1.35σ
// cutoff.
#include <benchmark/benchmark.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/psi8.hpp"
#include "scenes.hpp"

namespace {

using granlayer::Index;

using bench::Disordered;
using bench::Lattice;
using bench::Scene;
using bench::scene;

template <class S>
S psi8_cutoff(const granlayer::Slab<S>& slab) {
  return static_cast<S>(granlayer::Psi8Meter<granlayer::Slab<S>>::default_cutoff *
                        double(slab.diameter));
}

// Global Ψ8 straight from the definition: every pair, the bond angle by atan2. Pairs are visited
// once (j > i) and the term is added at both ends, since e^{8i(θ+π)} = e^{8iθ}; without that the
// baseline would be a further factor two slower and the comparison unfair to it.
template <class S>
double brute_force_psi8(const granlayer::Slab<S>& slab, const granlayer::Matrix3X<S>& positions) {
  const Index n = positions.cols();
  const S cutoff = psi8_cutoff(slab);
  const S cutoff2 = cutoff * cutoff;
  std::vector<std::complex<double>> sums(static_cast<std::size_t>(n));
  std::vector<int> counts(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i) {
    for (Index j = i + 1; j < n; ++j) {
      const granlayer::Vec3<S> d =
          slab.minimum_image((positions.col(i) - positions.col(j)).eval());
      const S r2 = d.x() * d.x() + d.y() * d.y();
      if (r2 >= cutoff2 || r2 == S(0)) continue;
      const double theta = std::atan2(double(d.y()), double(d.x()));
      const std::complex<double> term = std::polar(1.0, 8.0 * theta);
      sums[static_cast<std::size_t>(i)] += term;
      sums[static_cast<std::size_t>(j)] += term;
      ++counts[static_cast<std::size_t>(i)];
      ++counts[static_cast<std::size_t>(j)];
    }
  }
  std::complex<double> total{0.0, 0.0};
  for (std::size_t i = 0; i < sums.size(); ++i) {
    if (counts[i] > 0) total += sums[i] / double(counts[i]);
  }
  return n == 0 ? 0.0 : std::abs(total) / double(n);
}

// The two must agree before their speeds are compared; they round differently (squarings
// against atan2 and polar), hence the tolerance.
constexpr double agreement = 1e-5;

template <class S, class Start>
void BM_Psi8_Measure(benchmark::State& state) {
  const Index n = state.range(0);
  const Scene<S>& s = scene<S, Start>(n);
  granlayer::Psi8Meter<granlayer::Slab<S>> meter(s.slab);
  granlayer::Psi8 result;
  for (auto _ : state) {
    result = meter.measure(s.positions);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * n);
  const auto& counts = meter.neighbor_counts();
  state.counters["psi8"] = result.global;
  state.counters["neighbours"] =
      double(std::accumulate(counts.begin(), counts.end(), std::int64_t(0))) / double(n);
}

template <class S, class Start>
void BM_Psi8_BruteForce(benchmark::State& state) {
  const Index n = state.range(0);
  const Scene<S>& s = scene<S, Start>(n);
  const double reference = granlayer::measure_psi8(s.slab, s.positions).global;
  double global = brute_force_psi8(s.slab, s.positions);
  if (std::abs(global - reference) > agreement) {
    state.SkipWithError(("brute force Psi8 " + std::to_string(global) + " != meter " +
                         std::to_string(reference))
                            .c_str());
  }
  for (auto _ : state) {
    global = brute_force_psi8(s.slab, s.positions);
    benchmark::DoNotOptimize(global);
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["psi8"] = global;
}

void meter_ladder(benchmark::internal::Benchmark* b) { b->RangeMultiplier(2)->Range(512, 65536); }
void brute_ladder(benchmark::internal::Benchmark* b) { b->RangeMultiplier(2)->Range(512, 4096); }

}  // namespace

BENCHMARK_TEMPLATE(BM_Psi8_Measure, float, Lattice)->Apply(meter_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_Measure, double, Lattice)->Apply(meter_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_Measure, float, Disordered)->Apply(meter_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_Measure, double, Disordered)->Apply(meter_ladder);

BENCHMARK_TEMPLATE(BM_Psi8_BruteForce, float, Lattice)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_BruteForce, double, Lattice)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_BruteForce, float, Disordered)->Apply(brute_ladder);
BENCHMARK_TEMPLATE(BM_Psi8_BruteForce, double, Disordered)->Apply(brute_ladder);

BENCHMARK_MAIN();

// Ψ8 of a disordered configuration is of order 1/√N. For uniform random points (an ideal gas)
// the statistics are exact: each bond b = (i, j) carries the phase e^{8iθ_b}, uniform and
// independent of every other bond's phase and of the neighbour counts, and enters Σ_i ψ8_i with
// weight w_b = 1/n_i + 1/n_j. Hence
//     E |Σ_i ψ8_i|² = E Σ_b w_b²,   i.e.   E[Ψ8²] = E[V],   V = Σ_b w_b² / N².
// Ψ8² is then the squared modulus of a sum of many independent phases: exponentially
// distributed with mean V, so the mean of Ψ8²/V over M configurations has relative standard
// deviation 1/√M. The test asks for agreement within 4/√M.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/psi8.hpp"

using namespace granlayer;

TEST_CASE("Psi8 of an ideal gas has the variance of independent bond phases", "[psi8][physics]") {
  const int configurations = 600;
  const Index n = 400;
  const double cutoff = 1.35;
  for (const double areal_density : {0.3, 1.0}) {
    const double side = std::sqrt(double(n) / areal_density);
    const Slab<> slab{.lx = side, .ly = side, .height = 1.75};
    Psi8Meter<Slab<>> meter(slab, cutoff);
    Random random(99);
    double sum_ratio_numerator = 0;   // Σ Ψ8²
    double sum_ratio_denominator = 0; // Σ V
    Matrix3X<double> p(3, n);
    for (int c = 0; c < configurations; ++c) {
      for (Index i = 0; i < n; ++i) {
        p.col(i) = Vec3<double>(random.uniform(0, side), random.uniform(0, side),
                                random.uniform(0.5, 1.25));
      }
      // Neighbour counts and bonds by brute force, independently of the meter.
      std::vector<int> count(std::size_t(n), 0);
      std::vector<std::pair<Index, Index>> bonds;
      for (Index i = 0; i < n; ++i) {
        for (Index j = i + 1; j < n; ++j) {
          double dx = p(0, i) - p(0, j);
          double dy = p(1, i) - p(1, j);
          dx -= side * std::round(dx / side);
          dy -= side * std::round(dy / side);
          if (dx * dx + dy * dy < cutoff * cutoff) {
            bonds.emplace_back(i, j);
            ++count[std::size_t(i)];
            ++count[std::size_t(j)];
          }
        }
      }
      double v = 0;
      for (const auto& [i, j] : bonds) {
        const double w = 1.0 / count[std::size_t(i)] + 1.0 / count[std::size_t(j)];
        v += w * w;
      }
      sum_ratio_denominator += v / double(n * n);
      const double psi = meter.measure(p).global;
      sum_ratio_numerator += psi * psi;
    }
    const double ratio = sum_ratio_numerator / sum_ratio_denominator;
    CAPTURE(areal_density, ratio, std::sqrt(sum_ratio_numerator / configurations));
    CHECK(std::abs(ratio - 1.0) < 4.0 / std::sqrt(double(configurations)));
  }
}

TEST_CASE("Psi8 of an ideal gas falls as 1/sqrt(N)", "[psi8][physics]") {
  // At fixed areal density E[N Ψ8²] = N E[V] is independent of N (every bond weight is O(1)
  // and there are O(N) bonds). Compare N = 256 and N = 4096: each mean of Ψ8² has relative
  // error 1/√M, so their ratio agrees with 1 within 4·√2/√M.
  const int configurations = 400;
  const double areal_density = 1.0;
  Random random(7);
  std::vector<double> scaled;
  for (const Index n : {Index(256), Index(4096)}) {
    const double side = std::sqrt(double(n) / areal_density);
    const Slab<> slab{.lx = side, .ly = side, .height = 1.75};
    Psi8Meter<Slab<>> meter(slab);
    Matrix3X<double> p(3, n);
    double sum = 0;
    for (int c = 0; c < configurations; ++c) {
      for (Index i = 0; i < n; ++i) {
        p.col(i) = Vec3<double>(random.uniform(0, side), random.uniform(0, side), 0.875);
      }
      const double psi = meter.measure(p).global;
      sum += double(n) * psi * psi;
    }
    scaled.push_back(sum / configurations);
  }
  CAPTURE(scaled[0], scaled[1]);
  CHECK(std::abs(scaled[1] / scaled[0] - 1.0) < 4.0 * std::sqrt(2.0 / configurations));
}

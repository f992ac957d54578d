#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/core/random.hpp"
#include "granlayer/observe/block_average.hpp"

using namespace granlayer;

TEST_CASE("block average of independent samples gives sd over root n", "[block_average]") {
  // For independent unit normals the error of the mean is 1/√n; the blocking estimate of it
  // is itself uncertain by about 1/√(2·min_blocks) at the coarsest level it considers, and
  // taking the largest level biases it upward: allow [0.8, 1.6] of the exact value.
  Random random(1);
  BlockAverage series;
  const int n = 1 << 14;
  for (int k = 0; k < n; ++k) series.add(random.normal());
  const double exact = 1 / std::sqrt(double(n));
  CHECK(series.standard_error() > 0.8 * exact);
  CHECK(series.standard_error() < 1.6 * exact);
  CHECK(std::abs(series.mean()) < 5 * exact);
}

TEST_CASE("block average sees the correlation of an AR(1) series", "[block_average]") {
  // x_k = φ x_{k−1} + ε_k with unit-variance noise: the mean's error is
  // sd · √((1 + φ)/(1 − φ)) / √n with sd² = 1/(1 − φ²); the naive sd/√n is √((1+φ)/(1−φ)) times
  // too small (√19 ≈ 4.4 for φ = 0.9).
  Random random(2);
  const double phi = 0.9;
  BlockAverage series;
  const int n = 1 << 16;
  double x = 0;
  for (int k = 0; k < n; ++k) {
    x = phi * x + random.normal();
    series.add(x);
  }
  const double sd = 1 / std::sqrt(1 - phi * phi);
  const double exact = sd * std::sqrt((1 + phi) / (1 - phi)) / std::sqrt(double(n));
  CHECK(series.standard_error() > 0.7 * exact);
  CHECK(series.standard_error() < 1.5 * exact);
}

TEST_CASE("block average of fewer than two samples has no error bar", "[block_average]") {
  BlockAverage series;
  CHECK(series.standard_error() == 0);
  series.add(3);
  CHECK(series.mean() == 3);
  CHECK(series.standard_error() == 0);
}

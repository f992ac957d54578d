// Velocity kurtosis and histogram against distributions with known moments: a Maxwellian
// (kurtosis 3, density 1/√(2π) at the centre) and a uniform one (kurtosis 9/5), with
// tolerances from the sampling error of the estimators.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/observe/velocity_distribution.hpp"

using namespace granlayer;

TEST_CASE("a Maxwellian has kurtosis 3 and a Gaussian histogram", "[velocity_distribution]") {
  const Index n = 200000;
  Random random(41);
  Matrix3X<double> v(3, n);
  for (Index i = 0; i < n; ++i) {
    v.col(i) = Vec3<double>(random.normal(), 2 * random.normal(), 0.5 * random.normal()) +
               Vec3<double>(0.3, -1, 2);  // a mean flow and unequal temperatures
  }
  const VelocityKurtosis k = velocity_kurtosis(v);
  // The kurtosis estimate of a Gaussian has standard error √(24/M) for M values. Pooling x and
  // y with different variances is not Gaussian: its kurtosis is 3(σx⁴ + σy⁴)·2/(σx² + σy²)².
  const double pooled = 3.0 * (1 + 16) * 2 / ((1 + 4) * (1 + 4));
  CHECK(std::abs(k.horizontal - pooled) < 5 * std::sqrt(24.0 / (2 * n)) * pooled / 3);
  CHECK(std::abs(k.vertical - 3) < 5 * std::sqrt(24.0 / n));
  const int bins = 50;
  const std::vector<double> h = velocity_histogram(v, 2, bins, 5.0);
  // The central bins hold the standard normal density; a bin's count is binomial.
  const double width = 10.0 / bins;
  for (const int bin : {24, 25}) {
    const double centre = -5 + (bin + 0.5) * width;
    const double expected = std::exp(-0.5 * centre * centre) / std::sqrt(2 * std::numbers::pi);
    const double p = expected * width;
    const double sd = std::sqrt(p * (1 - p) / double(n)) / width;
    CHECK(std::abs(h[std::size_t(bin)] - expected) < 5 * sd + 0.01 * expected);
  }
  double integral = 0;
  for (const double d : h) integral += d * width;
  CHECK(integral > 0.999);
  CHECK(integral <= 1.0 + 1e-12);
}

TEST_CASE("a uniform distribution has kurtosis 9/5", "[velocity_distribution]") {
  const Index n = 200000;
  Random random(43);
  Matrix3X<double> v(3, n);
  for (Index i = 0; i < n; ++i) {
    v.col(i) = Vec3<double>(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
  }
  const VelocityKurtosis k = velocity_kurtosis(v);
  // Delta method with the uniform law's moments μ2 = 1/3, μ4 = 1/5, μ6 = 1/7, μ8 = 1/9: the
  // estimate's variance is [(μ8 − μ4²)/μ2⁴ − 4μ4(μ6 − μ2μ4)/μ2⁵ + 4μ4²(μ4 − μ2²)/μ2⁶]/M.
  const double m2 = 1.0 / 3, m4 = 0.2, m6 = 1.0 / 7, m8 = 1.0 / 9;
  const double per_value = (m8 - m4 * m4) / std::pow(m2, 4) - 4 * m4 * (m6 - m2 * m4) / std::pow(m2, 5) +
                           4 * m4 * m4 * (m4 - m2 * m2) / std::pow(m2, 6);
  CHECK(std::abs(k.horizontal - 1.8) < 5 * std::sqrt(per_value / (2.0 * n)));
  CHECK(std::abs(k.vertical - 1.8) < 5 * std::sqrt(per_value / double(n)));
}

TEST_CASE("histogram settings are checked", "[velocity_distribution][errors]") {
  const Matrix3X<double> v = Matrix3X<double>::Zero(3, 4);
  CHECK_THROWS_AS(velocity_histogram(v, 3), ParameterError);
  CHECK_THROWS_AS(velocity_histogram(v, 0, 0), ParameterError);
  CHECK(velocity_kurtosis(Matrix3X<double>(3, 0)).vertical == 0);
}

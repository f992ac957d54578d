// Unit tests for granlayer/analysis/three_segment_fit.hpp.
//
// The data imitate a density scan of a thin layer: densities 0.70 to 0.82 in steps of 0.005,
// Ψ8 rising from 0.1 to 0.7 across the coexistence region (a step), P/T flat across it (a
// plateau). Noise-free data must give back the model to rounding; the statistical checks use
// fixed seeds, with bounds derived in each test from the spread expected of a correct fit.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "granlayer/analysis/three_segment_fit.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinULP;
using granlayer::fit_three_segments;
using granlayer::Random;
using granlayer::SegmentShape;
using granlayer::ThreeSegmentFit;
using granlayer::ThreeSegmentFitOptions;

namespace {

// A known three-segment curve: knots x1 < x2, the value at x1, and the three slopes.
struct Curve {
  double x1, x2, value, below, between, above;
  [[nodiscard]] double operator()(double x) const {
    if (x < x1) return value + below * (x - x1);
    if (x > x2) return value + between * (x2 - x1) + above * (x - x2);
    return value + between * (x - x1);
  }
};

// Ψ8-like: 0.1 in the liquid, 0.7 in the crystal.
Curve psi8_step(double x1, double x2) { return {x1, x2, 0.1, 0.0, 0.6 / (x2 - x1), 0.0}; }

// P/T-like: rising in the liquid, flat at coexistence, rising faster in the crystal.
Curve pressure_plateau(double x1, double x2) { return {x1, x2, 12.0, 150.0, 0.0, 600.0}; }

// Densities 0.700, 0.705, ..., 0.820 (25 points).
std::vector<double> density_scan(double spacing = 0.005) {
  std::vector<double> x;
  const auto n = static_cast<int>(std::lround(0.12 / spacing));
  for (int k = 0; k <= n; ++k) x.push_back(0.70 + spacing * k);
  return x;
}

std::vector<double> values(const Curve& curve, const std::vector<double>& x) {
  std::vector<double> y;
  for (const double xi : x) y.push_back(curve(xi));
  return y;
}

// The model's segments, compared with the curve it was fitted to.
void check_recovers(const ThreeSegmentFit& fit, const Curve& curve, double tolerance) {
  CHECK_THAT(fit.low, WithinAbs(curve.x1, tolerance));
  CHECK_THAT(fit.high, WithinAbs(curve.x2, tolerance));
  CHECK_THAT(fit.value_at_low, WithinAbs(curve(curve.x1), tolerance));
  CHECK_THAT(fit.value_at_high, WithinAbs(curve(curve.x2), tolerance));
  const double slopes[] = {curve.below, curve.between, curve.above};
  for (std::size_t k = 0; k < 3; ++k) {
    // The flat segments are flat by construction, not by the fit.
    if (slopes[k] == 0) {
      CHECK_THAT(fit.slopes[k], WithinULP(0.0, 0));
    } else {
      CHECK_THAT(fit.slopes[k], WithinRel(slopes[k], tolerance));
    }
  }
  // The model away from the knots, outside the data included.
  for (const double x : {0.65, 0.7, 0.7531, 0.76, 0.8, 0.9}) {
    CHECK_THAT(fit(x), WithinAbs(curve(x), tolerance * (1 + std::abs(curve(x)))));
  }
}

double standard_deviation(const std::vector<double>& v, double mean) {
  double squares = 0;
  for (const double t : v) squares += (t - mean) * (t - mean);
  return std::sqrt(squares / double(v.size() - 1));
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (const double t : v) sum += t;
  return sum / double(v.size());
}

void check_parameter_error(const std::function<void()>& f, const std::string& name) {
  try {
    f();
    FAIL("no ParameterError for " << name);
  } catch (const granlayer::ParameterError& e) {
    CHECK(e.parameter() == name);
    CHECK_THAT(std::string(e.what()), Contains("'" + name + "'"));
  }
}

}  // namespace

TEST_CASE("three-segment fit recovers a noise-free step", "[three_segment_fit]") {
  // Knots on data points, and data points off the regular scan on every segment.
  const Curve curve = psi8_step(0.75, 0.77);
  std::vector<double> x = density_scan();
  for (const double extra : {0.7123, 0.7512, 0.7633, 0.7781, 0.8137}) x.push_back(extra);
  const std::vector<double> y = values(curve, x);
  const ThreeSegmentFit fit =
      fit_three_segments(x, y, {}, SegmentShape::step, {.bootstrap_samples = 10});
  CHECK(fit.shape == SegmentShape::step);
  check_recovers(fit, curve, 1e-6);
  CHECK(fit.degrees_of_freedom == int(x.size()) - 4);
  CHECK(fit.chi_squared < 1e-12);
  CHECK_THAT(fit.error_scale, WithinULP(1.0, 0));
  // Zero residuals: every bootstrap sample is the model itself.
  CHECK(fit.low_error < 1e-6);
  CHECK(fit.high_error < 1e-6);
}

TEST_CASE("three-segment fit recovers a noise-free plateau", "[three_segment_fit]") {
  const Curve curve = pressure_plateau(0.75, 0.77);
  std::vector<double> x = density_scan();
  for (const double extra : {0.7123, 0.7512, 0.7633, 0.7781, 0.8137}) x.push_back(extra);
  const std::vector<double> y = values(curve, x);
  // With error bars: the weights change nothing when the model fits exactly.
  const std::vector<double> error(x.size(), 0.1);
  const ThreeSegmentFit fit =
      fit_three_segments(x, y, error, SegmentShape::plateau, {.bootstrap_samples = 0});
  CHECK(fit.shape == SegmentShape::plateau);
  check_recovers(fit, curve, 1e-6);
  CHECK(fit.degrees_of_freedom == int(x.size()) - 5);
  CHECK(fit.chi_squared < 1e-12);
  CHECK_THAT(fit.error_scale, WithinULP(1.0, 0));
  CHECK_THAT(fit.low_error, WithinULP(0.0, 0));
  CHECK_THAT(fit.high_error, WithinULP(0.0, 0));
}

TEST_CASE("three-segment fit finds knots between the data points", "[three_segment_fit]") {
  // The knots are continuous parameters: 0.7537 and 0.7712 lie 1.3 and 1.8 thousandths from
  // the nearest scan point, and must come back to rounding, not to the nearest point.
  const std::vector<double> x = density_scan();
  SECTION("step") {
    const Curve curve = psi8_step(0.7537, 0.7712);
    const ThreeSegmentFit fit =
        fit_three_segments(x, values(curve, x), {}, SegmentShape::step, {.bootstrap_samples = 0});
    check_recovers(fit, curve, 1e-6);
  }
  SECTION("plateau") {
    const Curve curve = pressure_plateau(0.7537, 0.7712);
    const ThreeSegmentFit fit = fit_three_segments(x, values(curve, x), {}, SegmentShape::plateau,
                                                   {.bootstrap_samples = 0});
    check_recovers(fit, curve, 1e-6);
  }
}

TEST_CASE("three-segment fit: knots are unbiased and bootstrap errors match their spread",
          "[three_segment_fit]") {
  // 200 independent noisy scans, each fitted with its own bootstrap. Over the realizations, the
  // knots' mean must lie within 3 standard errors of the truth, and the mean reported error must
  // match the observed standard deviation of the knots.
  //
  // The tolerance of that ratio: the observed standard deviation of 200 roughly normal values
  // is uncertain by 1/√(2·199) ≈ 5 %; the mean of 200 bootstrap errors (20 refits each) by
  // about 1 %. Where the error bars are right, error_scale = max(1, √(χ²/ν)) inflates the
  // bootstrap on average by E[max(0, Z)]/√(2ν) ≈ 6 % (ν ≈ 20); and the bootstrap of a nonlinear
  // estimate is only first-order right. [0.7, 1.4] is about ±6 standard deviations around the
  // expected 1.0–1.06. Errors wrong in kind fall far outside: no refit (0), variances for
  // deviations (< 0.01), error bars half the noise used without error_scale (0.5).
  const std::vector<double> x = density_scan();
  const int realizations = 200;
  const ThreeSegmentFitOptions base{.bootstrap_samples = 20, .grid = 30};

  struct Case {
    const char* name;
    SegmentShape shape;
    Curve curve;
    double noise;
    double stated;  // error bars given to the fit, 0 for none
  };
  const Case cases[] = {
      {"step, error bars half the noise", SegmentShape::step, psi8_step(0.7537, 0.7712), 0.02,
       0.01},
      {"step without error bars", SegmentShape::step, psi8_step(0.7537, 0.7712), 0.02, 0.0},
      {"plateau, error bars as the noise", SegmentShape::plateau, pressure_plateau(0.7537, 0.7712),
       0.15, 0.15},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      Random random(11);
      const std::vector<double> truth = values(c.curve, x);
      const std::vector<double> error(c.stated > 0 ? x.size() : 0, c.stated);
      std::vector<double> lows, highs, low_errors, high_errors;
      for (int r = 0; r < realizations; ++r) {
        std::vector<double> y = truth;
        for (double& v : y) v += c.noise * random.normal();
        ThreeSegmentFitOptions options = base;
        options.seed = std::uint64_t(r) + 1;
        const ThreeSegmentFit fit = fit_three_segments(x, y, error, c.shape, options);
        lows.push_back(fit.low);
        highs.push_back(fit.high);
        low_errors.push_back(fit.low_error);
        high_errors.push_back(fit.high_error);
      }
      const std::vector<double>* knots[] = {&lows, &highs};
      const std::vector<double>* errors[] = {&low_errors, &high_errors};
      const double truths[] = {c.curve.x1, c.curve.x2};
      for (std::size_t k = 0; k < 2; ++k) {
        const double mean = mean_of(*knots[k]);
        const double spread = standard_deviation(*knots[k], mean);
        const double reported = mean_of(*errors[k]);
        INFO(c.name << (k == 0 ? ", low" : ", high") << " knot: mean " << mean << ", spread "
                    << spread << ", mean reported error " << reported);
        CHECK(std::abs(mean - truths[k]) < 3 * spread / std::sqrt(double(realizations)));
        CHECK(reported / spread > 0.7);
        CHECK(reported / spread < 1.4);
      }
    }
  }
}

TEST_CASE("three-segment fit scales errors by the misfit", "[three_segment_fit]") {
  // 241 points, ν = 237: √(χ²/ν) of a correct model is 1 ± 1/√(2ν) = 1 ± 0.046 (standard
  // deviation). Bounds at 4 of those.
  const std::vector<double> x = density_scan(0.0005);
  const Curve curve = psi8_step(0.7537, 0.7712);
  const std::vector<double> truth = values(curve, x);
  const double stated = 0.01;
  const std::vector<double> error(x.size(), stated);
  const ThreeSegmentFitOptions options{.bootstrap_samples = 0};
  Random random(5);
  const auto noisy = [&](double noise) {
    std::vector<double> y = truth;
    for (double& v : y) v += noise * random.normal();
    return y;
  };

  const double width = 4 / std::sqrt(2.0 * double(x.size() - 4));
  SECTION("noise twice the stated errors") {
    const std::vector<double> y = noisy(2 * stated);
    const ThreeSegmentFit fit = fit_three_segments(x, y, error, SegmentShape::step, options);
    CHECK(fit.degrees_of_freedom == int(x.size()) - 4);
    CHECK_THAT(fit.error_scale, WithinAbs(2.0, 2 * width));
    CHECK_THAT(fit.error_scale,
               WithinRel(std::sqrt(fit.chi_squared / fit.degrees_of_freedom), 1e-12));
    // χ² is the weighted sum of squares of the reported model's residuals.
    double chi2 = 0;
    for (std::size_t i = 0; i < x.size(); ++i) chi2 += std::pow((y[i] - fit(x[i])) / stated, 2);
    CHECK_THAT(fit.chi_squared, WithinRel(chi2, 1e-9));
  }
  SECTION("noise as stated") {
    const ThreeSegmentFit fit =
        fit_three_segments(x, noisy(stated), error, SegmentShape::step, options);
    CHECK(fit.error_scale >= 1.0);
    CHECK(fit.error_scale < 1 + width);
  }
  SECTION("noise below the stated errors: never shrunk") {
    const ThreeSegmentFit fit =
        fit_three_segments(x, noisy(0.5 * stated), error, SegmentShape::step, options);
    REQUIRE(fit.chi_squared / fit.degrees_of_freedom < 1);
    CHECK_THAT(fit.error_scale, WithinULP(1.0, 0));
  }
  SECTION("no error bars: no scale") {
    // Unweighted, χ² is in units of y² and says nothing about error bars.
    const ThreeSegmentFit fit = fit_three_segments(x, noisy(3.0), {}, SegmentShape::step, options);
    REQUIRE(fit.chi_squared / fit.degrees_of_freedom > 4);
    CHECK_THAT(fit.error_scale, WithinULP(1.0, 0));
  }
}

TEST_CASE("three-segment fit weights each point by 1/error²", "[three_segment_fit]") {
  // A point with error e/√2 adds to χ² exactly what two copies of it with error e add, so both
  // data sets have the same χ² surface and the same fit; only the degrees of freedom differ.
  // "Same" is to the precision of a minimum found from rounded χ² values: about
  // √(ε·χ²-scale/curvature) ≈ 1e-8 in the knots here, 1e-4 of their statistical errors (~1e-3).
  // Weights of 1/e, or none, move the knots by a fair fraction of those errors.
  const std::vector<double> x = density_scan();
  Random random(4);
  for (const SegmentShape shape : {SegmentShape::step, SegmentShape::plateau}) {
    const Curve curve =
        shape == SegmentShape::step ? psi8_step(0.7537, 0.7712) : pressure_plateau(0.7537, 0.7712);
    const double noise = shape == SegmentShape::step ? 0.02 : 0.15;
    std::vector<double> y = values(curve, x), error(x.size(), noise);
    for (double& v : y) v += noise * random.normal();
    std::vector<double> xd = x, yd = y, ed = error;
    for (const std::size_t k : {9, 10, 13, 14}) {  // points around the knots
      xd.push_back(x[k]);
      yd.push_back(y[k]);
      ed.push_back(noise);
      error[k] = noise / std::sqrt(2.0);
    }
    const ThreeSegmentFitOptions options{.bootstrap_samples = 0};
    const ThreeSegmentFit single = fit_three_segments(x, y, error, shape, options);
    const ThreeSegmentFit doubled = fit_three_segments(xd, yd, ed, shape, options);
    CHECK_THAT(single.low, WithinAbs(doubled.low, 1e-7));
    CHECK_THAT(single.high, WithinAbs(doubled.high, 1e-7));
    CHECK_THAT(single.value_at_low, WithinAbs(doubled.value_at_low, 1e-6 * (1 + curve.value)));
    CHECK_THAT(single.chi_squared, WithinRel(doubled.chi_squared, 1e-9));
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK_THAT(single.slopes[k],
                 WithinAbs(doubled.slopes[k], 1e-6 * (1 + std::abs(doubled.slopes[k]))));
    }
    CHECK(doubled.degrees_of_freedom == single.degrees_of_freedom + 4);
  }
}

TEST_CASE("three-segment fit does not depend on the order of the points", "[three_segment_fit]") {
  const std::vector<double> x = density_scan();
  Random random(3);
  for (const SegmentShape shape : {SegmentShape::step, SegmentShape::plateau}) {
    const Curve curve =
        shape == SegmentShape::step ? psi8_step(0.7537, 0.7712) : pressure_plateau(0.7537, 0.7712);
    const double noise = shape == SegmentShape::step ? 0.02 : 0.15;
    std::vector<double> y = values(curve, x), error;
    for (double& v : y) v += noise * random.normal();
    for (std::size_t i = 0; i < x.size(); ++i)
      error.push_back(noise * (1 + 0.5 * random.uniform()));
    const ThreeSegmentFitOptions options{.bootstrap_samples = 20, .seed = 9};
    const ThreeSegmentFit sorted = fit_three_segments(x, y, error, shape, options);

    // Fisher–Yates with our own generator (std::shuffle's result is implementation-defined).
    std::vector<std::size_t> order(x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (std::size_t i = order.size() - 1; i > 0; --i)
      std::swap(order[i], order[random.below(i + 1)]);
    std::vector<double> xs, ys, es;
    for (const std::size_t k : order) {
      xs.push_back(x[k]);
      ys.push_back(y[k]);
      es.push_back(error[k]);
    }
    REQUIRE_FALSE(std::is_sorted(xs.begin(), xs.end()));
    const ThreeSegmentFit shuffled = fit_three_segments(xs, ys, es, shape, options);
    CHECK_THAT(shuffled.low, WithinRel(sorted.low, 1e-12));
    CHECK_THAT(shuffled.high, WithinRel(sorted.high, 1e-12));
    CHECK_THAT(shuffled.low_error, WithinRel(sorted.low_error, 1e-12));
    CHECK_THAT(shuffled.high_error, WithinRel(sorted.high_error, 1e-12));
    CHECK_THAT(shuffled.value_at_low, WithinRel(sorted.value_at_low, 1e-12));
    CHECK_THAT(shuffled.value_at_high, WithinRel(sorted.value_at_high, 1e-12));
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK_THAT(shuffled.slopes[k],
                 WithinAbs(sorted.slopes[k], 1e-12 * std::abs(sorted.slopes[k])));
    }
    CHECK_THAT(shuffled.chi_squared, WithinRel(sorted.chi_squared, 1e-12));
    CHECK_THAT(shuffled.error_scale, WithinRel(sorted.error_scale, 1e-12));
  }
}

TEST_CASE("three-segment fit of data that do not fix the knots stays well defined",
          "[three_segment_fit]") {
  // Flat data: any knots fit equally well. The fit must still return knots inside the data,
  // in order, and the flat line.
  const std::vector<double> x = density_scan();
  const std::vector<double> y(x.size(), 0.4);
  for (const SegmentShape shape : {SegmentShape::step, SegmentShape::plateau}) {
    const ThreeSegmentFit fit = fit_three_segments(x, y, {}, shape, {.bootstrap_samples = 5});
    CHECK(fit.low >= x.front());
    CHECK(fit.high <= x.back());
    CHECK(fit.low < fit.high);
    for (const double slope : fit.slopes) CHECK_THAT(slope, WithinAbs(0.0, 1e-9));
    CHECK_THAT(fit(0.76), WithinAbs(0.4, 1e-12));
    CHECK(std::isfinite(fit.low_error));
    CHECK(std::isfinite(fit.high_error));
  }
}

TEST_CASE("three-segment fit rejects bad input, naming the parameter", "[three_segment_fit]") {
  const std::vector<double> x = density_scan();
  const std::vector<double> y = values(psi8_step(0.75, 0.77), x);
  const std::vector<double> error(x.size(), 0.01);
  const auto fit = [](std::vector<double> xs, std::vector<double> ys, std::vector<double> es,
                      SegmentShape shape = SegmentShape::step,
                      ThreeSegmentFitOptions options = {}) {
    options.bootstrap_samples = std::min(options.bootstrap_samples, 2);
    return [=] { (void)fit_three_segments(xs, ys, es, shape, options); };
  };
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto with = [](std::vector<double> v, std::size_t i, double value) {
    v[i] = value;
    return v;
  };
  const std::vector<double> shorter(y.begin(), y.end() - 1);

  check_parameter_error(fit(x, shorter, {}), "y");
  check_parameter_error(fit(x, y, std::vector<double>(x.size() + 1, 0.01)), "y_error");
  // One more point than parameters: 5 for a step, 6 for a plateau.
  const std::vector<double> x5(x.begin(), x.begin() + 5), y5(y.begin(), y.begin() + 5);
  check_parameter_error(fit({0.7, 0.71, 0.72, 0.73}, {1, 2, 3, 4}, {}), "x");
  CHECK_NOTHROW(fit(x5, y5, {})());
  check_parameter_error(fit(x5, y5, {}, SegmentShape::plateau), "x");
  check_parameter_error(fit({0.7, 0.7, 0.71, 0.72, 0.72, 0.71}, {1, 2, 3, 4, 5, 6}, {}), "x");
  check_parameter_error(fit(with(x, 3, nan), y, {}), "x");
  check_parameter_error(fit(with(x, 0, inf), y, {}), "x");
  check_parameter_error(fit(x, with(y, 7, nan), {}), "y");
  check_parameter_error(fit(x, y, with(error, 2, 0.0)), "y_error");
  check_parameter_error(fit(x, y, with(error, 2, -0.01)), "y_error");
  check_parameter_error(fit(x, y, with(error, 2, nan)), "y_error");
  check_parameter_error(fit(x, y, with(error, 2, inf)), "y_error");
  check_parameter_error(fit(x, y, {}, SegmentShape::step, {.grid = 9}), "grid");
  check_parameter_error(fit(x, y, {}, SegmentShape::step, {.grid = 10001}), "grid");
  check_parameter_error(fit(x, y, {}, SegmentShape::step, {.bootstrap_samples = -1}),
                        "bootstrap_samples");
  check_parameter_error(fit(x, y, {}, SegmentShape::step, {.bootstrap_samples = 1}),
                        "bootstrap_samples");
  CHECK_NOTHROW(fit(x, y, error, SegmentShape::plateau, {.grid = 10})());
}

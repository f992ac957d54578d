// Unit tests for granlayer/analysis/three_segment_fit.hpp.
//
// The data imitate a density scan of a thin layer: densities 0.70 to 0.82 in steps of 0.005,
// Ψ8 rising from 0.1 to 0.7 across the coexistence region (a step, or, with the liquid and
// crystal branches still rising, the general shape), P/T flat across it (a plateau). Noise-free
// data must give back the model to rounding; the statistical checks use fixed seeds, with bounds
// derived in each test from the spread expected of a correct fit.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "granlayer/analysis/detail/three_segment_fit_sums.hpp"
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

// Ψ8-like with no flat segment: 0.1 at x1 and 0.6 at x2, the liquid below rising slowly and the
// crystal above still ordering.
Curve psi8_rising(double x1, double x2) { return {x1, x2, 0.1, 1.0, 0.5 / (x2 - x1), 3.0}; }

// Each shape's curve with knots between the scan points, and a noise level that leaves the knots
// well determined.
Curve curve_of(SegmentShape shape) {
  switch (shape) {
    case SegmentShape::step:
      return psi8_step(0.7537, 0.7712);
    case SegmentShape::plateau:
      return pressure_plateau(0.7537, 0.7712);
    case SegmentShape::general:
      break;
  }
  return psi8_rising(0.7537, 0.7712);
}
double noise_of(SegmentShape shape) { return shape == SegmentShape::plateau ? 0.15 : 0.02; }

constexpr SegmentShape all_shapes[] = {SegmentShape::step, SegmentShape::plateau,
                                       SegmentShape::general};

// Densities off the regular scan, one or more on every segment.
const std::vector<double> off_scan{0.7123, 0.7512, 0.7633, 0.7781, 0.8137};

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
  x.insert(x.end(), off_scan.begin(), off_scan.end());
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
  x.insert(x.end(), off_scan.begin(), off_scan.end());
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

TEST_CASE("three-segment fit recovers a noise-free general shape", "[three_segment_fit]") {
  const Curve curve = psi8_rising(0.75, 0.77);
  std::vector<double> x = density_scan();
  x.insert(x.end(), off_scan.begin(), off_scan.end());
  const std::vector<double> y = values(curve, x);
  const ThreeSegmentFit fit =
      fit_three_segments(x, y, {}, SegmentShape::general, {.bootstrap_samples = 10});
  CHECK(fit.shape == SegmentShape::general);
  check_recovers(fit, curve, 1e-6);
  CHECK(fit.degrees_of_freedom == int(x.size()) - 6);
  CHECK(fit.chi_squared < 1e-12);
  CHECK_THAT(fit.error_scale, WithinULP(1.0, 0));
  CHECK(fit.low_error < 1e-6);
  CHECK(fit.high_error < 1e-6);

  // Why the shape exists: a step levels the still-rising crystal at its mean, which the middle
  // segment reaches only above the kink. The bias, 0.003 here, is about three times the knot's
  // statistical error at the noise of the tests below (about 0.001); the check asks for twice.
  const ThreeSegmentFit step =
      fit_three_segments(x, y, {}, SegmentShape::step, {.bootstrap_samples = 0});
  CHECK(step.high > curve.x2 + 0.002);
}

TEST_CASE("three-segment fit: the general shape fits a step or a plateau as they do",
          "[three_segment_fit]") {
  // The general shape contains the other two, so on their noise-free data it must find the same
  // knots, with the flat segments flat to the precision slopes are recovered with elsewhere
  // (1e-6 of the largest slope). A general fit that kept a flat top would not pass the
  // recovery test above; one that could not flatten would miss the knots here.
  const std::vector<double> x = density_scan();
  const ThreeSegmentFitOptions options{.bootstrap_samples = 0};
  for (const SegmentShape shape : {SegmentShape::step, SegmentShape::plateau}) {
    const Curve curve = curve_of(shape);
    const std::vector<double> y = values(curve, x);
    const ThreeSegmentFit own = fit_three_segments(x, y, {}, shape, options);
    const ThreeSegmentFit general = fit_three_segments(x, y, {}, SegmentShape::general, options);
    INFO((shape == SegmentShape::step ? "step" : "plateau") << " data");
    CHECK_THAT(general.low, WithinAbs(own.low, 1e-6));
    CHECK_THAT(general.high, WithinAbs(own.high, 1e-6));
    CHECK_THAT(general.low, WithinAbs(curve.x1, 1e-6));
    CHECK_THAT(general.high, WithinAbs(curve.x2, 1e-6));
    const double largest = std::max({std::abs(curve.below), curve.between, curve.above});
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK_THAT(general.slopes[k], WithinAbs(own.slopes[k], 1e-6 * largest));
    }
    CHECK(general.degrees_of_freedom == int(x.size()) - 6);
  }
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
  SECTION("general") {
    const Curve curve = psi8_rising(0.7537, 0.7712);
    const ThreeSegmentFit fit = fit_three_segments(x, values(curve, x), {}, SegmentShape::general,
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
  // is uncertain by 1/√(2·199) ≈ 5 %. Each reported error is the standard deviation of B refits
  // (20; 10 for the slower general shape), low on average by the factor c4(B) (1.3 %, 2.7 %),
  // and the mean of 200 of them is uncertain by about 1/√(2·(B − 1)·200) (1 %, 2 %). Where the
  // error bars are right, error_scale = max(1, √(χ²/ν)) inflates the bootstrap on average by
  // E[max(0, Z)]/√(2ν) ≈ 6 % (ν = 19 to 21); and the bootstrap of a nonlinear estimate is only
  // first-order right. [0.7, 1.4] lies at least 5 standard deviations from the expected
  // 0.97–1.06. Errors wrong in kind fall far outside: no refit (0), variances for deviations
  // (< 0.01), error bars half the noise used without error_scale (0.5).
  const std::vector<double> x = density_scan();
  const int realizations = 200;

  struct Case {
    const char* name;
    SegmentShape shape;
    Curve curve;
    double noise;
    double stated;  // error bars given to the fit, 0 for none
    int refits;     // bootstrap samples per fit
  };
  const Case cases[] = {
      {"step, error bars half the noise", SegmentShape::step, psi8_step(0.7537, 0.7712), 0.02, 0.01,
       20},
      {"step without error bars", SegmentShape::step, psi8_step(0.7537, 0.7712), 0.02, 0.0, 20},
      {"plateau, error bars as the noise", SegmentShape::plateau, pressure_plateau(0.7537, 0.7712),
       0.15, 0.15, 20},
      {"general, error bars as the noise", SegmentShape::general, psi8_rising(0.7537, 0.7712), 0.02,
       0.02, 10},
      {"general without error bars", SegmentShape::general, psi8_rising(0.7537, 0.7712), 0.02, 0.0,
       10},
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
        const ThreeSegmentFitOptions options{
            .bootstrap_samples = c.refits, .seed = std::uint64_t(r) + 1, .grid = 30};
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

TEST_CASE("three-segment fit: a general knot between equal slopes shows in its error",
          "[three_segment_fit]") {
  // Ψ8 with one kink: the crystal goes on at the slope of the coexistence region, so the data
  // fix one knot and the other joins two equal slopes where only the noise places it. Either
  // knot can take the kink, so both scatter over the few hundredths of density on either side
  // of it; on the same scans with the crystal's kink, both are held to about 0.001. Averaged
  // over 20 scans (each reported error scatters by about half its size from scan to scan, so a
  // mean is good to ~10 %), the errors must grow fivefold, where about tenfold is expected. A
  // fit that pinned the loose knot (at a grid end, say) would report a small error and fail.
  const std::vector<double> x = density_scan();
  const Curve kinked = psi8_rising(0.7537, 0.7712);
  Curve straight = kinked;
  straight.above = straight.between;
  const double noise = 0.02;
  const std::vector<double> error(x.size(), noise);
  const int scans = 20;
  Random random(8);
  double held_low = 0, held_high = 0, loose_low = 0, loose_high = 0;
  for (int r = 0; r < scans; ++r) {
    std::vector<double> z(x.size());
    for (double& v : z) v = random.normal();
    const ThreeSegmentFitOptions options{
        .bootstrap_samples = 10, .seed = std::uint64_t(r) + 1, .grid = 30};
    const auto fit = [&](const Curve& curve) {
      std::vector<double> y = values(curve, x);
      for (std::size_t i = 0; i < y.size(); ++i) y[i] += noise * z[i];
      return fit_three_segments(x, y, error, SegmentShape::general, options);
    };
    const ThreeSegmentFit held = fit(kinked), loose = fit(straight);
    held_low += held.low_error / scans;
    held_high += held.high_error / scans;
    loose_low += loose.low_error / scans;
    loose_high += loose.high_error / scans;
  }
  INFO("mean errors with the kink " << held_low << ", " << held_high << "; without " << loose_low
                                    << ", " << loose_high);
  CHECK(loose_low > 5 * held_low);
  CHECK(loose_high > 5 * held_high);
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
  for (const SegmentShape shape : all_shapes) {
    const Curve curve = curve_of(shape);
    const double noise = noise_of(shape);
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
  for (const SegmentShape shape : all_shapes) {
    const Curve curve = curve_of(shape);
    const double noise = noise_of(shape);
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
  for (const SegmentShape shape : all_shapes) {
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

TEST_CASE("three-segment sums leave out a column the others determine", "[three_segment_fit]") {
  // One point below t1 and none between the knots: B0 (non-zero at that point only), B1 (t2 − t1
  // at every other point) and the constant are collinear, so B0 or B1 carries no information.
  // B0, with the smaller sum of squares about its mean (one point against six), must get slope
  // 0 exactly, and the rest must be the fit without it: to rounding from the direct sums, to
  // the running sums' rounding level from those (as the knot search sees them). Taking the
  // collinear column in would instead give slopes of order 1/rounding.
  using granlayer::detail::direct_solution;
  using granlayer::detail::FreeSlopes;
  using granlayer::detail::LinearSolution;
  granlayer::detail::SegmentPoints p;
  p.centre = 0.76;
  p.half_range = 0.06;
  for (const double x : {0.70, 0.74, 0.75, 0.77, 0.79, 0.80, 0.82}) {
    p.u.push_back(x - p.centre);
    p.w.push_back(1.0);
  }
  const std::vector<double> y{0.13, 0.31, 0.37, 0.52, 0.61, 0.68, 0.83};
  const double t1 = 0.71 - p.centre, t2 = 0.73 - p.centre;
  const FreeSlopes all{true, true, true}, without_first{false, true, true};
  const granlayer::detail::RunningSums r = granlayer::detail::running_sums(p, y);

  const LinearSolution reference = direct_solution(p, y, r.y_mean, without_first, t1, t2);
  const LinearSolution direct = direct_solution(p, y, r.y_mean, all, t1, t2);
  const LinearSolution searched = granlayer::detail::solve_columns(
      granlayer::detail::running_columns(r, all, t1, 1, t2, 1), r.w.back(), r.wv.back(), r.wvv,
      r.tolerance);
  REQUIRE(reference.chi_squared > 1e-4);  // a real residual: the comparison means something
  for (const LinearSolution* s : {&direct, &searched}) {
    const double precision = s == &direct ? 1e-12 : 1e-9;
    CHECK_THAT(s->slope[0], WithinULP(0.0, 0));
    for (std::size_t k = 1; k < 3; ++k) {
      CHECK_THAT(s->slope[k], WithinRel(reference.slope[k], precision));
    }
    CHECK_THAT(s->intercept, WithinAbs(reference.intercept, precision));
    CHECK_THAT(s->chi_squared, WithinRel(reference.chi_squared, precision));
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
  // One more point than parameters: 5 for a step, 6 for a plateau, 7 for the general shape.
  const auto first = [](const std::vector<double>& v, std::ptrdiff_t n) {
    return std::vector<double>(v.begin(), v.begin() + n);
  };
  check_parameter_error(fit({0.7, 0.71, 0.72, 0.73}, {1, 2, 3, 4}, {}), "x");
  CHECK_NOTHROW(fit(first(x, 5), first(y, 5), {})());
  check_parameter_error(fit(first(x, 5), first(y, 5), {}, SegmentShape::plateau), "x");
  CHECK_NOTHROW(fit(first(x, 6), first(y, 6), {}, SegmentShape::plateau)());
  check_parameter_error(fit(first(x, 6), first(y, 6), {}, SegmentShape::general), "x");
  CHECK_THROWS_WITH(fit(first(x, 6), first(y, 6), {}, SegmentShape::general)(),
                    Contains("has 6 points; allowed: at least 7"));
  CHECK_NOTHROW(fit(first(x, 7), first(y, 7), {}, SegmentShape::general)());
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
  CHECK_NOTHROW(fit(x, y, error, SegmentShape::general, {.grid = 10})());
}

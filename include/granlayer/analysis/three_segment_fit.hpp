#pragma once
/// \file
/// Coexistence boundaries from a continuous fit of three straight segments joined at two knots.
///
/// Across the liquid–crystal coexistence region of a thin granular layer, the order parameter
/// Ψ8 against density is flat (liquid), rises, and is flat again (crystal): a *step*. The
/// pressure over temperature P/T rises, stays on the coexistence plateau, and rises again: a
/// *plateau*. Either curve is fitted by a continuous model of three straight segments joined at
/// knots x1 < x2, and the knots estimate the two coexisting densities.
///
/// For fixed knots the model is linear in its other parameters, so those are profiled out by
/// weighted linear least squares and only the knots are searched: every pair on a uniform grid
/// over [min x, max x], then a local pattern search from the best pair. The profile χ² has kinks
/// where a knot crosses a data point and can have several minima, which is why the search starts
/// global rather than from a guess. The knots' errors come from a bootstrap.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

namespace granlayer {

/// Which of the segments are flat.
enum class SegmentShape {
  step,     ///< flat, sloped, flat: y = a + s·clamp(x − x1, 0, x2 − x1) (Ψ8 against density)
  plateau,  ///< sloped, flat, sloped: y = c + s1·min(x − x1, 0) + s3·max(x − x2, 0) (P/T)
};

/// Settings of fit_three_segments.
struct ThreeSegmentFitOptions {
  int bootstrap_samples = 200;  ///< refits for the knot errors: 0 (no errors) or [2, 10^6]
  std::uint64_t seed = 1;       ///< seed of the bootstrap's Random
  int grid = 120;               ///< intervals of the knot grid over [min x, max x]: [10, 10^4]
};

/// A fitted three-segment model. x and y are in the units of the data.
struct ThreeSegmentFit {
  /// The shape fitted.
  SegmentShape shape = SegmentShape::step;
  double low = 0;                  ///< first knot x1
  double high = 0;                 ///< second knot x2 > x1
  double low_error = 0;            ///< bootstrap standard deviation of x1 (0 without bootstrap)
  double high_error = 0;           ///< bootstrap standard deviation of x2 (0 without bootstrap)
  double value_at_low = 0;         ///< the model at x1
  double value_at_high = 0;        ///< the model at x2
  std::array<double, 3> slopes{};  ///< below x1, between, above x2; flat ones exactly 0
  double chi_squared = 0;          ///< Σ w·(y − model)², w = 1/y_error² (1 without errors)
  int degrees_of_freedom = 0;      ///< points minus fitted parameters, knots included (4 or 5)
  double error_scale = 1;          ///< √(χ²/dof) if above 1 and errors were given, else 1

  /// The fitted model at `x`; beyond the knots the outer segments continue as straight lines.
  [[nodiscard]] double operator()(double x) const {
    if (x < low) return value_at_low + slopes[0] * (x - low);
    if (x > high) return value_at_high + slopes[2] * (x - high);
    return value_at_low + slopes[1] * (x - low);
  }
};

namespace detail {

// The points sorted by x, with x measured from the middle of its range: the running sums below
// then carry no large offset, so sums over a segment (differences of running sums) keep their
// precision.
struct SegmentPoints {
  std::vector<double> u;      // x − centre, ascending
  std::vector<double> w;      // weights
  std::vector<double> error;  // y errors, empty for an unweighted fit
  double centre = 0;
  double half_range = 0;
};

// Weighted sums of the knot-dependent columns of the design (one for a step, two for a plateau):
// Σw·c, Σw·c², Σw·c·v per column, Σw·c₀·c₁, and whether any point has the column non-zero.
struct ColumnSums {
  std::array<double, 2> s{}, ss{}, sv{};
  double cross = 0;
  std::array<bool, 2> used{};
};

struct LinearSolution {
  double chi_squared = 0;
  double intercept = 0;
  std::array<double, 2> slope{};
};

// Least squares for a constant plus the used columns, from their sums (sw = Σw, sv = Σw·v,
// svv = Σw·v²). A column whose sum of squares about its mean is at most `tolerance` is taken as
// absent, with slope 0: the data cannot tell it from the constant.
inline LinearSolution solve_columns(const ColumnSums& c, double sw, double sv, double svv,
                                    double tolerance) {
  std::array<double, 2> css{}, b{};
  std::array<bool, 2> active{};
  for (std::size_t j = 0; j < 2; ++j) {
    css[j] = c.ss[j] - c.s[j] * c.s[j] / sw;
    b[j] = c.sv[j] - c.s[j] * sv / sw;
    active[j] = c.used[j] && css[j] > tolerance;
  }
  LinearSolution out;
  if (active[0] && active[1]) {
    const double c01 = c.cross - c.s[0] * c.s[1] / sw;
    const double det = css[0] * css[1] - c01 * c01;
    if (det > 1e-12 * css[0] * css[1]) {
      out.slope[0] = (css[1] * b[0] - c01 * b[1]) / det;
      out.slope[1] = (css[0] * b[1] - c01 * b[0]) / det;
    } else {
      active[css[0] >= css[1] ? 1 : 0] = false;  // collinear: keep the better-determined one
    }
  }
  if (active[0] != active[1]) {
    const std::size_t j = active[0] ? 0 : 1;
    out.slope[j] = b[j] / css[j];
  }
  const double explained = out.slope[0] * b[0] + out.slope[1] * b[1];
  out.chi_squared = std::max(0.0, svv - sv * sv / sw - explained);
  out.intercept = (sv - out.slope[0] * c.s[0] - out.slope[1] * c.s[1]) / sw;
  return out;
}

// Running sums over the sorted points of one data set y: entry k sums the first k points.
// v = y − (weighted mean of y).
struct RunningSums {
  std::vector<double> w, wu, wuu, wv, wuv;
  double wvv = 0;
  double y_mean = 0;
  double tolerance = 0;  // rounding level of sums of squares built from these
};

inline RunningSums running_sums(const SegmentPoints& p, const std::vector<double>& y) {
  const std::size_t n = p.u.size();
  RunningSums r;
  double sw = 0, swy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sw += p.w[i];
    swy += p.w[i] * y[i];
  }
  r.y_mean = swy / sw;
  for (auto* s : {&r.w, &r.wu, &r.wuu, &r.wv, &r.wuv}) s->assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = p.w[i], u = p.u[i], v = y[i] - r.y_mean;
    r.w[i + 1] = r.w[i] + w;
    r.wu[i + 1] = r.wu[i] + w * u;
    r.wuu[i + 1] = r.wuu[i] + w * u * u;
    r.wv[i + 1] = r.wv[i] + w * v;
    r.wuv[i + 1] = r.wuv[i] + w * u * v;
    r.wvv += w * v * v;
  }
  // Every column sum is a combination of terms bounded by Σw·(2·half_range)², each with a
  // rounding error of up to n ulps; below that a column is indistinguishable from zero.
  const double range = 2 * p.half_range;
  r.tolerance = 8 * double(n + 1) * std::numeric_limits<double>::epsilon() * sw * range * range;
  return r;
}

// Column sums at knots t1 < t2 (centred), where k1 and k2 points lie below t1 and t2, from the
// running sums in O(1).
inline ColumnSums running_columns(const RunningSums& r, SegmentShape shape, double t1,
                                  std::size_t k1, double t2, std::size_t k2) {
  const std::size_t n = r.w.size() - 1;
  auto sum = [](const std::vector<double>& s, std::size_t a, std::size_t b) { return s[b] - s[a]; };
  // Σw·(u − t), Σw·(u − t)², Σw·(u − t)·v over points [a, b).
  auto shifted = [&](std::size_t a, std::size_t b, double t, double& s, double& ss, double& sv) {
    const double w = sum(r.w, a, b), wu = sum(r.wu, a, b);
    s = wu - t * w;
    ss = sum(r.wuu, a, b) - 2 * t * wu + t * t * w;
    sv = sum(r.wuv, a, b) - t * sum(r.wv, a, b);
  };
  ColumnSums c;
  if (shape == SegmentShape::step) {
    // u − t1 between the knots, t2 − t1 above.
    shifted(k1, k2, t1, c.s[0], c.ss[0], c.sv[0]);
    const double d = t2 - t1, w_above = sum(r.w, k2, n);
    c.s[0] += d * w_above;
    c.ss[0] += d * d * w_above;
    c.sv[0] += d * sum(r.wv, k2, n);
    c.used[0] = k1 < n;
  } else {
    // u − t1 below the first knot; u − t2 above the second.
    shifted(0, k1, t1, c.s[0], c.ss[0], c.sv[0]);
    shifted(k2, n, t2, c.s[1], c.ss[1], c.sv[1]);
    c.used = {k1 > 0, k2 < n};
  }
  return c;
}

// The knot-dependent columns at one point (centred u).
inline std::array<double, 2> columns_at(SegmentShape shape, double u, double t1, double t2) {
  if (shape == SegmentShape::step) return {std::clamp(u - t1, 0.0, t2 - t1), 0.0};
  return {std::min(u - t1, 0.0), std::max(u - t2, 0.0)};
}

// The linear part at knots t1 < t2, from sums over the points themselves (no running-sum
// differences) and with χ² summed from the residuals: the accurate version for the result.
inline LinearSolution direct_solution(const SegmentPoints& p, const std::vector<double>& y,
                                      double y_mean, SegmentShape shape, double t1, double t2) {
  ColumnSums c;
  double sw = 0, sv = 0, svv = 0;
  for (std::size_t i = 0; i < p.u.size(); ++i) {
    const double w = p.w[i], v = y[i] - y_mean;
    const auto col = columns_at(shape, p.u[i], t1, t2);
    sw += w;
    sv += w * v;
    svv += w * v * v;
    for (std::size_t j = 0; j < 2; ++j) {
      c.s[j] += w * col[j];
      c.ss[j] += w * col[j] * col[j];
      c.sv[j] += w * col[j] * v;
      c.used[j] = c.used[j] || col[j] != 0;
    }
    c.cross += w * col[0] * col[1];
  }
  LinearSolution out = solve_columns(c, sw, sv, svv, 0.0);
  out.chi_squared = 0;
  for (std::size_t i = 0; i < p.u.size(); ++i) {
    const auto col = columns_at(shape, p.u[i], t1, t2);
    const double r = y[i] - y_mean - out.intercept - out.slope[0] * col[0] - out.slope[1] * col[1];
    out.chi_squared += p.w[i] * r * r;
  }
  return out;
}

// Knots (centred) minimising the profile χ² of data set y: every pair of a uniform grid, then a
// pattern search over the eight neighbours, halving the step when none improves, down to 1e-9
// of the range. Ties keep the first pair met, scanning t1 and then t2 upwards.
inline std::pair<double, double> search_knots(const SegmentPoints& p, const RunningSums& r,
                                              SegmentShape shape, int grid) {
  const double lo = p.u.front(), hi = p.u.back(), range = hi - lo;
  const auto below = [&](double t) {
    return std::size_t(std::lower_bound(p.u.begin(), p.u.end(), t) - p.u.begin());
  };
  const double sw = r.w.back(), sv = r.wv.back();
  const auto chi2 = [&](double t1, std::size_t k1, double t2, std::size_t k2) {
    return solve_columns(running_columns(r, shape, t1, k1, t2, k2), sw, sv, r.wvv, r.tolerance)
        .chi_squared;
  };

  const auto points = std::size_t(grid) + 1;
  std::vector<double> knot(points);
  std::vector<std::size_t> count(points);
  for (std::size_t i = 0; i < points; ++i) {
    knot[i] = i + 1 == points ? hi : lo + range * double(i) / double(grid);
    count[i] = below(knot[i]);
  }
  double best = std::numeric_limits<double>::infinity();
  double t1 = lo, t2 = hi;
  for (std::size_t i = 0; i + 1 < points; ++i) {
    for (std::size_t j = i + 1; j < points; ++j) {
      const double c = chi2(knot[i], count[i], knot[j], count[j]);
      if (c < best) {
        best = c;
        t1 = knot[i];
        t2 = knot[j];
      }
    }
  }

  const double tolerance = 1e-9 * range;
  double step = range / double(grid);
  // Each move lowers χ², so the loop ends; the cap only guards against rounding noise on a flat
  // χ² letting it wander.
  for (int iteration = 0; iteration < 100000 && step > tolerance; ++iteration) {
    double next = best, n1 = t1, n2 = t2;
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        const double c1 = std::clamp(t1 + a * step, lo, hi), c2 = std::clamp(t2 + b * step, lo, hi);
        if (c2 - c1 < tolerance) continue;
        const double c = chi2(c1, below(c1), c2, below(c2));
        if (c < next) {
          next = c;
          n1 = c1;
          n2 = c2;
        }
      }
    }
    if (next < best) {
      best = next;
      t1 = n1;
      t2 = n2;
    } else {
      step *= 0.5;
    }
  }
  return {t1, t2};
}

[[noreturn]] inline void throw_fit_error(const std::string& parameter, const std::string& what) {
  throw ParameterError(parameter,
                       "granlayer: fit_three_segments: parameter '" + parameter + "' " + what);
}

inline void check_finite_entries(const std::string& parameter, std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw_fit_error(parameter, "[" + std::to_string(i) + "] = " + format_value(values[i]) +
                                     " is out of range; allowed: finite");
    }
  }
}

}  // namespace detail

/// Fits the three-segment model of `shape` to the points (x[i], y[i]) and returns its knots,
/// with bootstrap errors, and the rest of the model.
///
/// `y_error`: the standard errors of y, empty for an unweighted fit (all weights 1); otherwise
/// one per point, each > 0 and finite, and the weights are 1/y_error². x need not be sorted.
///
/// The knots lie in [min x, max x] with x1 < x2, and the local search refines them down to steps
/// of 1e-9 of the range (the grid of `options.grid` intervals must resolve the segments for the
/// global search to find the best minimum). The data do not always determine both: with no data
/// beyond a plateau's knot, that outer slope is set to 0; with a single point beyond it, with no
/// data between the knots, or with a zero fitted slope, moving the knot over some interval leaves
/// χ² unchanged. The fit then returns the first best grid pair (scanning x1, then x2, upwards)
/// refined, and the bootstrap errors show how loosely the knots are held.
///
/// Errors: each of `options.bootstrap_samples` synthetic data sets is refitted from scratch
/// (global search included), and low_error, high_error are the standard deviations of the
/// refitted knots. With y_error given, the synthetic data are model(x) + error_scale·y_error·z
/// with z standard normal (a parametric bootstrap), and error_scale = max(1, √(χ²/dof)): the
/// usual scale-factor practice of inflating error bars that the model does not fit within,
/// never shrinking them. Without y_error, the residuals, scaled by √(n/dof) because fitted
/// residuals are smaller than the noise, are resampled with replacement onto the model.
///
/// Throws ParameterError, naming the parameter, when x and y (or a non-empty y_error) differ in
/// size, there are fewer than 5 points for a step or 6 for a plateau (one more than its
/// parameters), x has fewer than 4 distinct values, a value is not finite, an error is not > 0,
/// or an option is out of its range.
[[nodiscard]] inline ThreeSegmentFit fit_three_segments(
    std::span<const double> x, std::span<const double> y, std::span<const double> y_error,
    SegmentShape shape, const ThreeSegmentFitOptions& options = {}) {
  const int samples = options.bootstrap_samples;
  if (!(samples == 0 || (samples >= 2 && samples <= 1000000))) {
    detail::throw_fit_error("bootstrap_samples", "= " + std::to_string(samples) +
                                                     " is out of range; allowed: 0 (no error "
                                                     "estimate) or [2, 10^6]");
  }
  require_in_range("grid", options.grid, 10, 10000, "[10, 10^4]");
  const std::size_t n = x.size();
  if (y.size() != n) {
    detail::throw_fit_error("y", "has " + std::to_string(y.size()) +
                                     " values; allowed: as many as 'x' (" + std::to_string(n) +
                                     ")");
  }
  const bool weighted = !y_error.empty();
  if (weighted && y_error.size() != n) {
    detail::throw_fit_error("y_error",
                            "has " + std::to_string(y_error.size()) +
                                " values; allowed: none (unweighted) or as many as 'x' (" +
                                std::to_string(n) + ")");
  }
  const int parameters = shape == SegmentShape::step ? 4 : 5;
  if (n < std::size_t(parameters) + 1) {
    detail::throw_fit_error("x", "has " + std::to_string(n) + " points; allowed: at least " +
                                     std::to_string(parameters + 1) + " for this shape");
  }
  detail::check_finite_entries("x", x);
  detail::check_finite_entries("y", y);
  for (std::size_t i = 0; weighted && i < n; ++i) {
    if (!(y_error[i] > 0) || !std::isfinite(y_error[i])) {
      detail::throw_fit_error("y_error", "[" + std::to_string(i) +
                                             "] = " + detail::format_value(y_error[i]) +
                                             " is out of range; allowed: > 0 and finite");
    }
  }

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  int distinct = 1;
  for (std::size_t i = 1; i < n; ++i) distinct += x[order[i]] != x[order[i - 1]] ? 1 : 0;
  if (distinct < 4) {
    detail::throw_fit_error(
        "x", "has " + std::to_string(distinct) + " distinct values; allowed: at least 4");
  }

  detail::SegmentPoints points;
  const double x_min = x[order.front()], x_max = x[order.back()];
  points.centre = 0.5 * (x_min + x_max);
  points.half_range = 0.5 * (x_max - x_min);
  std::vector<double> ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = order[i];
    points.u.push_back(x[k] - points.centre);
    ys[i] = y[k];
    if (weighted) points.error.push_back(y_error[k]);
    points.w.push_back(weighted ? 1 / (y_error[k] * y_error[k]) : 1.0);
  }

  const detail::RunningSums sums = detail::running_sums(points, ys);
  const auto [t1, t2] = detail::search_knots(points, sums, shape, options.grid);
  const double y_mean = sums.y_mean;
  const detail::LinearSolution linear = detail::direct_solution(points, ys, y_mean, shape, t1, t2);

  ThreeSegmentFit fit;
  fit.shape = shape;
  // Clamped so that rounding in undoing the centring cannot put a knot outside the data.
  const auto uncentred = [&](double t) { return std::clamp(t + points.centre, x_min, x_max); };
  fit.low = uncentred(t1);
  fit.high = uncentred(t2);
  fit.value_at_low = y_mean + linear.intercept;
  if (shape == SegmentShape::step) {
    fit.slopes = {0.0, linear.slope[0], 0.0};
    fit.value_at_high = fit.value_at_low + linear.slope[0] * (t2 - t1);
  } else {
    fit.slopes = {linear.slope[0], 0.0, linear.slope[1]};
    fit.value_at_high = fit.value_at_low;
  }
  fit.chi_squared = linear.chi_squared;
  fit.degrees_of_freedom = static_cast<int>(n) - parameters;
  const double reduced = fit.chi_squared / fit.degrees_of_freedom;
  fit.error_scale = weighted && reduced > 1 ? std::sqrt(reduced) : 1.0;
  if (samples == 0) return fit;

  std::vector<double> model(n), residual(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto col = detail::columns_at(shape, points.u[i], t1, t2);
    model[i] = y_mean + linear.intercept + linear.slope[0] * col[0] + linear.slope[1] * col[1];
    residual[i] = ys[i] - model[i];
  }
  // The model's constant makes the residuals sum to zero, so resampling them adds no offset.
  const double residual_scale = std::sqrt(double(n) / fit.degrees_of_freedom);
  Random random(options.seed);
  std::vector<double> synthetic(n), lows, highs;
  for (int b = 0; b < samples; ++b) {
    for (std::size_t i = 0; i < n; ++i) {
      synthetic[i] = weighted ? model[i] + fit.error_scale * points.error[i] * random.normal()
                              : model[i] + residual_scale * residual[random.below(n)];
    }
    const auto [low, high] =
        detail::search_knots(points, detail::running_sums(points, synthetic), shape, options.grid);
    lows.push_back(low);
    highs.push_back(high);
  }
  const auto standard_deviation = [](const std::vector<double>& v) {
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    double squares = 0;
    for (const double t : v) squares += (t - mean) * (t - mean);
    return std::sqrt(squares / double(v.size() - 1));
  };
  fit.low_error = standard_deviation(lows);
  fit.high_error = standard_deviation(highs);
  return fit;
}

}  // namespace granlayer

#pragma once
/// \file
/// Coexistence boundaries from a continuous fit of three straight segments joined at two knots.
///
/// Across the liquid–crystal coexistence region of a thin granular layer, the order parameter
/// Ψ8 against density is flat (liquid), rises, and is flat again (crystal): a *step*. The
/// pressure over temperature P/T rises, stays on the coexistence plateau, and rises again: a
/// *plateau*. Either curve is fitted by a continuous model of three straight segments joined at
/// knots x1 < x2, and the knots estimate the two coexisting densities; where no segment is flat,
/// the *general* shape leaves all three slopes free.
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

#include "granlayer/analysis/detail/three_segment_fit_sums.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

namespace granlayer {

/// Which of the segments are flat (slope held at 0).
enum class SegmentShape {
  step,     ///< flat, sloped, flat: y = a + s·clamp(x − x1, 0, x2 − x1) (Ψ8 against density)
  plateau,  ///< sloped, flat, sloped: y = c + s1·min(x − x1, 0) + s3·max(x − x2, 0) (P/T)
  /// none flat: y = c + s1·min(x − x1, 0) + s2·clamp(x − x1, 0, x2 − x1) + s3·max(x − x2, 0).
  /// For Ψ8 of a thin layer, which keeps rising with density above the coexistence window as
  /// the crystal orders further: the flat top of `step` levels that rising branch at its mean,
  /// which the middle segment reaches only beyond the kink, so x2 comes out too high; with the
  /// outer segments free to slope, x2 stays on the kink. Six parameters, so at least 7 points.
  /// A knot joining two segments of equal slope is no kink: where the data show no change of
  /// slope, the noise alone places the knot (see fit_three_segments).
  general,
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
  std::array<double, 3> slopes{};  ///< below x1, between, above x2; the shape's flat ones exactly 0
  double chi_squared = 0;          ///< Σ w·(y − model)², w = 1/y_error² (1 without errors)
  int degrees_of_freedom = 0;      ///< points minus fitted parameters, knots included (4, 5, 6)
  double error_scale = 1;          ///< √(χ²/dof) if above 1 and errors were given, else 1

  /// The fitted model at `x`; beyond the knots the outer segments continue as straight lines.
  [[nodiscard]] double operator()(double x) const {
    if (x < low) return value_at_low + slopes[0] * (x - low);
    if (x > high) return value_at_high + slopes[2] * (x - high);
    return value_at_low + slopes[1] * (x - low);
  }
};

namespace detail {

// The segments whose slopes `shape` fits: below x1, between the knots, above x2.
inline FreeSlopes free_slopes(SegmentShape shape) {
  switch (shape) {
    case SegmentShape::step:
      return {false, true, false};
    case SegmentShape::plateau:
      return {true, false, true};
    case SegmentShape::general:
      break;
  }
  return {true, true, true};
}

// Knots (centred) minimising the profile χ² of data set y: every pair of a uniform grid, then a
// pattern search over the eight neighbours, halving the step when none improves, down to 1e-9
// of the range. Ties keep the first pair met, scanning t1 and then t2 upwards.
inline std::pair<double, double> search_knots(const SegmentPoints& p, const RunningSums& r,
                                              const FreeSlopes& free, int grid) {
  const double lo = p.u.front(), hi = p.u.back(), range = hi - lo;
  const auto below = [&](double t) {
    return std::size_t(std::lower_bound(p.u.begin(), p.u.end(), t) - p.u.begin());
  };
  const double sw = r.w.back(), sv = r.wv.back();
  const auto chi2 = [&](double t1, std::size_t k1, double t2, std::size_t k2) {
    return solve_columns<false>(running_columns(r, free, t1, k1, t2, k2), sw, sv, r.wvv,
                                r.tolerance)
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
/// beyond a knot, that outer slope is set to 0; with a single point beyond it, with no data
/// between the knots, or with the same fitted slope on both sides of a knot (for a step or a
/// plateau, a zero fitted slope), moving the knot over some interval leaves χ² unchanged. The
/// fit then returns the first best grid pair (scanning x1, then x2, upwards) refined, and the
/// bootstrap errors show how loosely the knots are held. Any slope that the data cannot tell
/// from the constant and the other slopes is set to 0.
///
/// For `general`, the usual such case is data with no change of slope at one of the knots (a
/// crystal branch that goes on at the slope of the coexistence region, say): the noise alone
/// places that knot, either knot may take the one real kink, and the bootstrap errors of both
/// grow to the size of the interval they wander over, several times those of knots at real
/// kinks. With fewer than 6 distinct x values, the data cannot fix the six parameters of
/// `general` at all: any knots between suitable points fit equally well, and the slopes, though
/// the model passes as close to the data, are arbitrary (huge where a knot ends up next to a
/// point).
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
/// size, there are fewer than 5 points for a step, 6 for a plateau or 7 for `general` (one more
/// than its parameters), x has fewer than 4 distinct values, a value is not finite, an error is
/// not positive, or an option is out of its range.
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
  // The constant, the two knots and the free slopes.
  const detail::FreeSlopes free = detail::free_slopes(shape);
  const int parameters = 3 + static_cast<int>(std::count(free.begin(), free.end(), true));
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
  const auto [t1, t2] = detail::search_knots(points, sums, free, options.grid);
  const double y_mean = sums.y_mean;
  const detail::LinearSolution linear = detail::direct_solution(points, ys, y_mean, free, t1, t2);

  ThreeSegmentFit fit;
  fit.shape = shape;
  // Clamped so that rounding in undoing the centring cannot put a knot outside the data.
  const auto uncentred = [&](double t) { return std::clamp(t + points.centre, x_min, x_max); };
  fit.low = uncentred(t1);
  fit.high = uncentred(t2);
  fit.value_at_low = y_mean + linear.intercept;
  fit.slopes = linear.slope;
  fit.value_at_high = fit.value_at_low + linear.slope[1] * (t2 - t1);
  fit.chi_squared = linear.chi_squared;
  fit.degrees_of_freedom = static_cast<int>(n) - parameters;
  const double reduced = fit.chi_squared / fit.degrees_of_freedom;
  fit.error_scale = weighted && reduced > 1 ? std::sqrt(reduced) : 1.0;
  if (samples == 0) return fit;

  std::vector<double> model(n), residual(n);
  for (std::size_t i = 0; i < n; ++i) {
    model[i] = y_mean + linear.intercept +
               linear.linear_part(detail::columns_at(free, points.u[i], t1, t2));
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
        detail::search_knots(points, detail::running_sums(points, synthetic), free, options.grid);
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

#pragma once
/// \file
/// The linear part of the three-segment fit at fixed knots, from weighted sums.
///
/// With the knots t1 < t2 fixed, every shape is the constant plus some of three columns,
///   B0 = min(u − t1, 0),   B1 = clamp(u − t1, 0, t2 − t1),   B2 = max(u − t2, 0),
/// whose slopes are the model's slopes below t1, between the knots and above t2. A shape frees a
/// subset of them (the others are held at 0), so one least-squares solve over at most three
/// columns serves every shape. Two sets of sums feed it: running sums over the sorted points give
/// any knot pair's sums in O(1) for the search, and direct sums over the points give the
/// accurate solution for the result.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

namespace granlayer::detail {

/// Number of knot-dependent columns, one per segment.
inline constexpr std::size_t segment_columns = 3;

/// Which of B0, B1, B2 the fit may use (true) and which it holds at slope 0.
using FreeSlopes = std::array<bool, segment_columns>;

/// The points sorted by x, with x measured from the middle of its range: the running sums below
/// then carry no large offset, so sums over a segment (differences of running sums) keep their
/// precision.
struct SegmentPoints {
  std::vector<double> u;      ///< x − centre, ascending
  std::vector<double> w;      ///< weights
  std::vector<double> error;  ///< y errors, empty for an unweighted fit
  double centre = 0;          ///< middle of the range of x
  double half_range = 0;      ///< half the range of x
};

/// Weighted sums of the columns: Σw·c, Σw·c·v per column, Σw·cᵢ·cⱼ for every pair, and whether
/// any point has the column non-zero. Columns not freed keep zero sums and are unused.
struct ColumnSums {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();   ///< Σw·cᵢ
  Eigen::Vector3d sv = Eigen::Vector3d::Zero();  ///< Σw·cᵢ·v
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();  ///< Σw·cᵢ·cⱼ
  std::array<bool, segment_columns> used{};      ///< column non-zero at some point
};

/// The least-squares constant and slopes (0 for every column left out) and their χ².
struct LinearSolution {
  double chi_squared = 0;                       ///< Σw·(v − constant − Σ slopeⱼ·columnⱼ)²
  double intercept = 0;                         ///< the constant, in units of v
  std::array<double, segment_columns> slope{};  ///< of B0, B1, B2

  /// Σ slopeⱼ·columnⱼ, summed in column order.
  [[nodiscard]] double linear_part(const Eigen::Vector3d& columns) const {
    double sum = 0;
    for (std::size_t j = 0; j < segment_columns; ++j) sum += slope[j] * columns[Eigen::Index(j)];
    return sum;
  }
};

/// solve_columns for Q used columns: `column` lists them in the order they enter, `spread` gives
/// their sums of squares about their means. Without `Slopes`, only χ² is filled in.
template <int Q, bool Slopes>
LinearSolution solve_used_columns(const ColumnSums& c,
                                  const std::array<Eigen::Index, segment_columns>& column,
                                  const std::array<double, segment_columns>& spread, double sw,
                                  double sv, double svv, double tolerance) {
  // The upper triangle of the centred normal equations bordered by the data: rows and columns
  // 0 to Q − 1 the used columns in the order they enter, Q the data.
  Eigen::Matrix<double, Q + 1, Q + 1> a;
  for (int p = 0; p < Q; ++p) {
    const Eigen::Index i = column[std::size_t(p)];
    a(p, p) = spread[std::size_t(p)];
    for (int r = p + 1; r < Q; ++r) {
      const Eigen::Index j = column[std::size_t(r)];
      a(p, r) = c.ss(i, j) - c.s[i] * c.s[j] / sw;
    }
    a(p, Q) = c.sv[i] - c.s[i] * sv / sw;
  }
  a(Q, Q) = svv - sv * sv / sw;

  // Gaussian elimination: once column k is in, rows below k hold the sums of squares and
  // products left over about the constant and columns 0 to k.
  std::array<bool, segment_columns> in{};
  for (int k = 0; k < Q; ++k) {
    const double d = a(k, k);
    if (!(d > tolerance && d > 1e-12 * spread[std::size_t(k)])) continue;
    in[std::size_t(k)] = true;
    for (int i = k + 1; i <= Q; ++i) {
      const double regression = a(k, i) / d;
      for (int j = i; j <= Q; ++j) a(i, j) -= regression * a(k, j);
    }
  }

  LinearSolution out;
  out.chi_squared = std::max(0.0, a(Q, Q));
  if constexpr (!Slopes) return out;
  // Back substitution over the columns that are in.
  std::array<double, segment_columns> entered{};
  for (int k = Q - 1; k >= 0; --k) {
    if (!in[std::size_t(k)]) continue;
    double t = a(k, Q);
    for (int j = k + 1; j < Q; ++j) t -= a(k, j) * entered[std::size_t(j)];
    entered[std::size_t(k)] = t / a(k, k);
    out.slope[std::size_t(column[std::size_t(k)])] = entered[std::size_t(k)];
  }
  double offset = 0;
  for (std::size_t j = 0; j < segment_columns; ++j) offset += out.slope[j] * c.s[Eigen::Index(j)];
  out.intercept = (sv - offset) / sw;
  return out;
}

/// Least squares for a constant plus the used columns, from their sums (sw = Σw, sv = Σw·v,
/// svv = Σw·v²).
///
/// The columns enter one at a time, in order of decreasing sum of squares about their means
/// (ties in column order), by elimination on the centred normal equations bordered by the data.
/// A column whose sum of squares left over (about the constant and the columns already in) is
/// at most `tolerance`, or at most 1e-12 of its sum of squares about its mean, is left out with
/// slope 0: the data cannot tell it from the constant and the better-determined columns. Of two
/// collinear columns, the one with the larger sum of squares stays. Without `Slopes` (for the
/// knot search), only χ² is filled in.
template <bool Slopes = true>
LinearSolution solve_columns(const ColumnSums& c, double sw, double sv, double svv,
                             double tolerance) {
  std::array<double, segment_columns> own{};
  std::size_t q = 0;
  for (std::size_t j = 0; j < segment_columns; ++j) {
    if (!c.used[j]) continue;
    const auto i = Eigen::Index(j);
    own[j] = c.ss(i, i) - c.s[i] * c.s[i] / sw;
    ++q;
  }
  // Each used column's place: the number of used columns entering before it.
  std::array<Eigen::Index, segment_columns> column{};
  std::array<double, segment_columns> spread{};
  for (std::size_t j = 0; j < segment_columns; ++j) {
    if (!c.used[j]) continue;
    std::size_t place = 0;
    for (std::size_t i = 0; i < segment_columns; ++i) {
      place += c.used[i] && (own[i] > own[j] || (own[i] == own[j] && i < j)) ? 1 : 0;
    }
    column[place] = Eigen::Index(j);
    spread[place] = own[j];
  }
  switch (q) {
    case 0:
      return solve_used_columns<0, Slopes>(c, column, spread, sw, sv, svv, tolerance);
    case 1:
      return solve_used_columns<1, Slopes>(c, column, spread, sw, sv, svv, tolerance);
    case 2:
      return solve_used_columns<2, Slopes>(c, column, spread, sw, sv, svv, tolerance);
    default:
      return solve_used_columns<3, Slopes>(c, column, spread, sw, sv, svv, tolerance);
  }
}

/// Running sums over the sorted points of one data set y: entry k sums the first k points.
/// v = y − (weighted mean of y).
struct RunningSums {
  std::vector<double> w, wu, wuu, wv, wuv;
  double wvv = 0;
  double y_mean = 0;
  double tolerance = 0;  ///< rounding level of sums of squares built from these
};

/// The running sums of data set `y` over the points `p`.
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

/// Sums of the free columns at knots t1 < t2 (centred), where k1 and k2 points lie below t1 and
/// t2, from the running sums in O(1).
inline ColumnSums running_columns(const RunningSums& r, const FreeSlopes& free, double t1,
                                  std::size_t k1, double t2, std::size_t k2) {
  const std::size_t n = r.w.size() - 1;
  auto sum = [](const std::vector<double>& s, std::size_t a, std::size_t b) { return s[b] - s[a]; };
  ColumnSums c;
  // Σw·(u − t), Σw·(u − t)², Σw·(u − t)·v over points [a, b) into column j.
  auto shifted = [&](std::size_t a, std::size_t b, double t, Eigen::Index j) {
    const double w = sum(r.w, a, b), wu = sum(r.wu, a, b);
    c.s[j] = wu - t * w;
    c.ss(j, j) = sum(r.wuu, a, b) - 2 * t * wu + t * t * w;
    c.sv[j] = sum(r.wuv, a, b) - t * sum(r.wv, a, b);
  };
  const double d = t2 - t1;
  if (free[0]) {  // u − t1 below the first knot
    shifted(0, k1, t1, 0);
    c.used[0] = k1 > 0;
  }
  if (free[1]) {  // u − t1 between the knots, t2 − t1 above
    shifted(k1, k2, t1, 1);
    const double w_above = sum(r.w, k2, n);
    c.s[1] += d * w_above;
    c.ss(1, 1) += d * d * w_above;
    c.sv[1] += d * sum(r.wv, k2, n);
    c.used[1] = k1 < n;
  }
  if (free[2]) {  // u − t2 above the second knot
    shifted(k2, n, t2, 2);
    c.used[2] = k2 < n;
  }
  // B0 is zero wherever B1 or B2 is not, so B1·B2 (= (t2 − t1)·B2) is the only product.
  if (free[1] && free[2]) c.ss(1, 2) = c.ss(2, 1) = d * c.s[2];
  return c;
}

/// The free columns at one point (centred u); the others 0.
inline Eigen::Vector3d columns_at(const FreeSlopes& free, double u, double t1, double t2) {
  return {free[0] ? std::min(u - t1, 0.0) : 0.0, free[1] ? std::clamp(u - t1, 0.0, t2 - t1) : 0.0,
          free[2] ? std::max(u - t2, 0.0) : 0.0};
}

/// The linear part at knots t1 < t2, from sums over the points themselves (no running-sum
/// differences) and with χ² summed from the residuals: the accurate version for the result.
inline LinearSolution direct_solution(const SegmentPoints& p, const std::vector<double>& y,
                                      double y_mean, const FreeSlopes& free, double t1, double t2) {
  ColumnSums c;
  double sw = 0, sv = 0, svv = 0;
  for (std::size_t i = 0; i < p.u.size(); ++i) {
    const double w = p.w[i], v = y[i] - y_mean;
    const Eigen::Vector3d col = columns_at(free, p.u[i], t1, t2);
    sw += w;
    sv += w * v;
    svv += w * v * v;
    c.s += w * col;
    c.sv += w * col * v;
    c.ss += w * col * col.transpose();
    for (std::size_t j = 0; j < segment_columns; ++j) {
      c.used[j] = c.used[j] || col[Eigen::Index(j)] != 0;
    }
  }
  LinearSolution out = solve_columns(c, sw, sv, svv, 0.0);
  out.chi_squared = 0;
  for (std::size_t i = 0; i < p.u.size(); ++i) {
    const double r =
        y[i] - y_mean - out.intercept - out.linear_part(columns_at(free, p.u[i], t1, t2));
    out.chi_squared += p.w[i] * r * r;
  }
  return out;
}

}  // namespace granlayer::detail

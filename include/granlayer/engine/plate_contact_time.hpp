#pragma once
/// \file
/// When a sphere in parabolic flight meets a plate that oscillates sinusoidally: the earliest
/// root of a transcendental equation, found without ever skipping one.
///
/// The gap between the sphere's centre and its contact height at the plate, counted positive
/// while they are apart, is, t from now,
///
///     f(t) = c0 + c1 t + ½ c2 t² + q [sin(ω t + φ) − sin φ]
///
/// (the sphere's flight under gravity, c2 = ∓g, minus the plate's motion A sin(ω(T + t))). The
/// search relies on one fact: f'' = c2 − q ω² sin(ω t + φ) changes sign only where
/// sin(ω t + φ) = c2 / (q ω²), at most twice a period, and those times are known in closed
/// form. Between two of them f' is monotone, so it has at most one root, which splits the
/// stretch into at most two pieces on which f itself is monotone; a monotone piece holds at most
/// one root, and a sign change brackets it. Taking the pieces in order gives the earliest root.
/// The envelopes c0 + c1 t + ½ c2 t² ± |q| bound the stretch worth searching.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace granlayer::plate_contact {

inline constexpr double never = std::numeric_limits<double>::infinity();

/// f(t) = c0 + c1 t + ½ c2 t² + q [sin(ω t + φ) − sin φ], so that f(0) = c0 exactly and the
/// rate at t = 0 is c1 + q ω cos φ.
struct GapFunction {
  double c0 = 0;     ///< gap now (length)
  double c1 = 0;     ///< the sphere's own rate (length / time)
  double c2 = 0;     ///< the sphere's own acceleration along the gap (length / time²)
  double q = 0;      ///< the plate's amplitude, signed as it enters the gap (length)
  double omega = 0;  ///< the plate's angular frequency (1 / time), >= 0
  double phase = 0;  ///< φ, the plate's phase now (radians)

  /// f, f' and f'' at one time.
  struct Point {
    double value, rate, curvature;
  };
  /// f, f' and f'' at t, given sin φ and cos φ (a search computes them once), from one sine and
  /// cosine of x = ωt: sin(x + φ) − sin φ = cos φ sin x + sin φ (cos x − 1), and
  /// cos x − 1 = −sin² x / (1 + cos x) where that has no cancellation, so f keeps its digits
  /// when ωt is small.
  [[nodiscard]] Point at(double t, double sin_phase, double cos_phase) const {
    const double x = omega * t;
    const double sx = std::sin(x), cx = std::cos(x);
    const double versine = cx < 0 ? cx - 1 : -sx * sx / (1 + cx);
    const double sin_theta = sin_phase * cx + cos_phase * sx;
    const double cos_theta = cos_phase * cx - sin_phase * sx;
    return {c0 + t * (c1 + 0.5 * c2 * t) + q * (cos_phase * sx + sin_phase * versine),
            c1 + c2 * t + q * omega * cos_theta, c2 - q * omega * omega * sin_theta};
  }
  [[nodiscard]] Point at(double t) const { return at(t, std::sin(phase), std::cos(phase)); }
  [[nodiscard]] double operator()(double t) const { return at(t).value; }
  [[nodiscard]] double rate(double t) const { return at(t).rate; }
  [[nodiscard]] double curvature(double t) const { return at(t).curvature; }
};

namespace detail {

// The real roots of a + b t + ½ c t², smaller first; `count` is how many (0, 1 or 2; a linear
// function has one, in `lo`). Written in the forms that lose no digits to cancellation.
struct QuadraticRoots {
  int count = 0;
  double lo = never, hi = never;
};
inline QuadraticRoots quadratic_roots(double a, double b, double c) {
  if (c == 0) {
    if (b == 0) return {};
    return {1, -a / b, -a / b};
  }
  const double discriminant = b * b - 2 * a * c;
  if (discriminant < 0) return {};
  const double w = -(b + std::copysign(std::sqrt(discriminant), b));  // −b ∓ √D, no cancellation
  const double r1 = w / c;
  const double r2 = w != 0 ? 2 * a / w : r1;
  return {2, std::min(r1, r2), std::max(r1, r2)};
}

// The root of a function monotone on [lo, hi] whose values there have opposite signs
// (g(lo) > 0 >= g(hi) when `falling`, the reverse otherwise): Newton steps kept inside the
// bracket, bisection when a step leaves it. Converges to the last bits of t and returns the
// bracket's far end (g <= 0 when falling): a sphere is never left short of the plate.
// `value_and_slope(t)` gives both at once; `t` is the first guess, inside the bracket.
template <class G>
double monotone_root(const G& value_and_slope, double lo, double hi, bool falling, double t) {
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const auto [value, slope] = value_and_slope(t);
    if (value == 0) return t;
    if ((value > 0) == falling) {
      lo = t;
    } else {
      hi = t;
    }
    if (hi - lo <= 4 * std::numeric_limits<double>::epsilon() * std::abs(hi)) break;
    double next = slope != 0 ? t - value / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == t) break;
    t = next;
  }
  return hi;
}

// Up to when a root of f can still come (see earliest_contact), or `never` when none can.
inline double search_end(const GapFunction& f, double lower_c0, double upper_c0) {
  const double amplitude = std::abs(f.q);
  const double period = f.omega > 0 ? 2 * std::numbers::pi / f.omega : never;
  if (f.c2 > 0 || (f.c2 == 0 && f.c1 > 0)) {
    // The lower envelope grows without bound: past its last root f > 0 for good.
    const QuadraticRoots roots = quadratic_roots(lower_c0, f.c1, f.c2);
    return roots.count == 0 ? never : std::max(0.0, roots.hi);
  }
  if (f.c2 == 0 && f.c1 == 0) return amplitude > 0 ? period : never;  // periodic, or constant
  // f falls without bound: the gap has closed once the upper envelope is negative for good,
  // and f has turned downwards by the time f' <= c1 + c2 t + |q| ω is negative. Twice the
  // later of the two, plus a period, is a generous end: the search stops at the first root.
  const QuadraticRoots roots = quadratic_roots(upper_c0, f.c1, f.c2);
  const double envelope_end = roots.count == 0 ? 0 : std::max(0.0, roots.hi);
  const double speed_bound = f.c1 + amplitude * f.omega;
  double turned = 0;
  if (f.c2 < 0) {
    turned = std::max(0.0, speed_bound / -f.c2);
  } else if (speed_bound >= 0) {
    turned = period;  // c2 = 0, c1 < 0: f' < 0 within every period
  }
  return 2 * std::max(envelope_end, turned) + (amplitude > 0 ? period : 0.0);
}

}  // namespace detail

/// Earliest t in [0, horizon) at which the gap closes while closing, i.e. f reaches 0 with
/// f' < 0; `never` if there is none before `horizon`.
///
///  - f(0) <= 0 while closing (a sphere found at or past the plate by rounding) gives 0: a
///    sphere never tunnels;
///  - f(0) <= 0 while opening (a sphere just sent off the plate) is passed over until the gap
///    closes again;
///  - a gap that reopened by rounding only, and reaches a maximum still <= 0 (a sphere riding
///    on the plate), gives the time of that maximum: the engine then collides it there with
///    no approach speed, and its resting rule lifts it off (engine/event_driven.hpp).
inline double earliest_contact(const GapFunction& f, double horizon = never);

/// earliest_contact with sin φ and cos φ of the gap function's phase given: a caller asking
/// about both plates at one phase computes them once.
inline double earliest_contact(const GapFunction& f, double horizon, double sin_phase,
                               double cos_phase) {
  if (f.c0 <= 0) {
    const double rate_now = f.c1 + f.q * f.omega * cos_phase;
    if (rate_now < 0 || (rate_now == 0 && f.c2 - f.q * f.omega * f.omega * sin_phase < 0)) {
      return 0;
    }
  }
  const double amplitude = std::abs(f.q);
  if (f.c0 > 0 && horizon < never) {
    // Most calls ask about a horizon (the sphere's next other event) far shorter than a period.
    // Taylor's bound on the plate term, q [sin(ωt + φ) − sin φ] >= q ω cos φ t − |q| ω² t²/2,
    // bounds f from below by a quadratic: a gap it keeps open until the horizon is settled
    // without the search.
    const detail::QuadraticRoots bound = detail::quadratic_roots(
        f.c0, f.c1 + f.q * f.omega * cos_phase, f.c2 - amplitude * f.omega * f.omega);
    double closes = never;
    for (const double r : {bound.lo, bound.hi}) {
      if (r >= 0 && r < closes) closes = r;
    }
    if (closes >= horizon) return never;
  }
  // q [sin(ωt + φ) − sin φ] lies in −q sin φ + [−|q|, |q|]: the envelopes of f are
  // c0 − q sin φ ± |q| + c1 t + ½ c2 t².
  const double shift = -f.q * sin_phase;
  const double lower_c0 = f.c0 + shift - amplitude;
  const double upper_c0 = f.c0 + shift + amplitude;
  // No root before the lower envelope first reaches 0.
  double from = 0;
  if (f.c0 > 0 && lower_c0 > 0) {
    const detail::QuadraticRoots roots = detail::quadratic_roots(lower_c0, f.c1, f.c2);
    from = never;
    for (const double r : {roots.lo, roots.hi}) {
      if (r >= 0 && r < from) from = r;
    }
    if (roots.count == 0) return never;
  }
  const double until = std::min(horizon, detail::search_end(f, lower_c0, upper_c0));
  if (!(from < until)) return never;

  // Times where f'' changes sign, as phases θ = ωt + φ: asin(s) and π − asin(s) (mod 2π).
  const double bend_ratio = amplitude > 0 && f.omega > 0 ? f.c2 / (f.q * f.omega * f.omega) : 2.0;
  const bool bends = std::abs(bend_ratio) < 1;
  const double turn = bends ? std::asin(bend_ratio) : 0;
  auto next_bend = [&](double t) {
    if (!bends) return never;
    constexpr double two_pi = 2 * std::numbers::pi;
    const double theta = f.omega * t + f.phase;
    double best = never;
    for (const double base : {turn, std::numbers::pi - turn}) {
      double candidate = base + two_pi * std::ceil((theta - base) / two_pi);
      if (candidate <= theta) candidate += two_pi;
      best = std::min(best, (candidate - f.phase) / f.omega);
    }
    return std::max(best, std::nextafter(t, never));
  };
  using Point = GapFunction::Point;
  auto at = [&](double t) { return f.at(t, sin_phase, cos_phase); };
  struct ValueAndSlope {
    double value, slope;
  };
  auto gap_and_rate = [&](double t) {
    const Point p = at(t);
    return ValueAndSlope{p.value, p.rate};
  };
  auto rate_and_curvature = [&](double t) {
    const Point p = at(t);
    return ValueAndSlope{p.rate, p.curvature};
  };

  // The root in [a, b], where f is monotone and f' has the sign of `slope`; or `never`.
  auto root_in = [&](double a, double fa, double b, double fb, double slope) {
    if (!(slope < 0)) return never;
    // Closing from at or past the plate: at t = 0, a sphere found there by rounding; later,
    // the rounding-level maximum of a sphere riding on the plate.
    if (fa <= 0) return a;
    if (fb > 0) return never;
    // First guess where the chord crosses zero.
    return detail::monotone_root(gap_and_rate, a, b, true, a + (b - a) * fa / (fa - fb));
  };

  double a = from;
  Point pa = at(a);
  while (a < until) {
    const double b = std::min(next_bend(a), until);
    const Point pb = at(b);
    // f' is monotone on [a, b]: a sign change splits it into a rising and a falling piece.
    if (pa.rate != 0 && pb.rate != 0 && (pa.rate < 0) != (pb.rate < 0)) {
      const double m = detail::monotone_root(rate_and_curvature, a, b, pa.rate > 0,
                                             a + (b - a) * pa.rate / (pa.rate - pb.rate));
      const double fm = at(m).value;
      const double first = root_in(a, pa.value, m, fm, pa.rate);
      if (first < never) return first;
      const double second = root_in(m, fm, b, pb.value, pb.rate);
      if (second < never) return second;
    } else {
      const double root = root_in(a, pa.value, b, pb.value, pa.rate != 0 ? pa.rate : pb.rate);
      if (root < never) return root;
    }
    a = b;
    pa = pb;
  }
  return never;
}

inline double earliest_contact(const GapFunction& f, double horizon) {
  return earliest_contact(f, horizon, std::sin(f.phase), std::cos(f.phase));
}

}  // namespace granlayer::plate_contact

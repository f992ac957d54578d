#pragma once
/// \file
/// What an event-driven neighbour scheme must provide to the engine.
///
/// | expression                               | meaning                                             |
/// |------------------------------------------|-----------------------------------------------------|
/// | `N::name`                                | short name for outputs ("cells", "list")            |
/// | `n.setup(geometry, count)`               | prepare for `count` spheres; may throw              |
/// |                                          | ParameterError for a box too small for the scheme   |
/// | `n.insert(i, r)`                         | sphere i starts at r (inside the box)               |
/// | `n.for_each_candidate(i, f)`             | `f(j, shift)` for every j that i may hit before its |
/// |                                          | exit; r_j + shift is the image of j next to i       |
/// | `n.exit_time(i, r, v, code, horizon)`    | time from now until i at r, moving at v, leaves the |
/// |                                          | region its candidates hold for; sets `code`; may be |
/// |                                          | `never` if that time is at or beyond `horizon`      |
/// | `n.exit(i, code, r, position_of)`        | carry out that exit; returns the shift to add to    |
/// |                                          | i's position (a period, or zero)                    |
/// | `n.check(i, r, tolerance)`               | throw RuntimeError if i at r is outside its region  |
///
/// Semantics: while sphere i stays inside its region, every sphere it can touch is among its
/// candidates. Candidate relations may be asymmetric only if each collision is found from at
/// least one side at every re-prediction; both schemes here are symmetric.

#include <concepts>

#include "granlayer/core/types.hpp"
#include "granlayer/geometry/slab.hpp"

namespace granlayer {

namespace detail {
struct CandidateSink {
  void operator()(std::int32_t, const Vec3<double>&) const {}
};
struct PositionSource {
  Vec3<double> operator()(Index) const { return Vec3<double>::Zero(); }
};
}  // namespace detail

template <class N>
concept EventNeighborScheme =
    std::default_initializable<N> &&
    requires(N n, const N cn, Index i, const Vec3<double>& r, int code, double tolerance) {
      { N::name } -> std::convertible_to<const char*>;
      n.setup(Slab<double>{}, i);
      n.insert(i, r);
      cn.for_each_candidate(i, detail::CandidateSink{});
      { cn.exit_time(i, r, r, code) } -> std::convertible_to<double>;
      { cn.exit_time(i, r, r, code, tolerance) } -> std::convertible_to<double>;  // a horizon
      { n.exit(i, code, r, detail::PositionSource{}) } -> std::convertible_to<Vec3<double>>;
      cn.check(i, r, tolerance);
    };

}  // namespace granlayer

#pragma once
/// \file
/// What a neighbour structure must provide.
///
/// | expression                         | meaning                                               |
/// |------------------------------------|-------------------------------------------------------|
/// | `N::scalar_type`                   | float or double                                       |
/// | `n.rebuild(positions)`             | take in the current positions (`Matrix3X<S>`)         |
/// | `n.for_each_candidate_pair(f)`     | `f(i, j)` once per unordered pair that may be in range|
/// | `n.for_each_candidate(i, f)`       | `f(j)` for each j ≠ i that may be in range of i       |
///
/// Semantics: every pair closer than the structure's range must be offered; pairs further away
/// may be (callers test the distance). No pair is offered twice, and no particle is offered as
/// its own neighbour.

#include <concepts>

#include "granlayer/core/types.hpp"

namespace granlayer {

namespace detail {
struct PairSink {
  void operator()(Index, Index) const {}
};
struct IndexSink {
  void operator()(Index) const {}
};
}  // namespace detail

template <class N>
concept NeighborStructure =
    requires(N n, const N cn, const Matrix3X<typename N::scalar_type>& positions, Index i) {
      typename N::scalar_type;
      n.rebuild(positions);
      cn.for_each_candidate_pair(detail::PairSink{});
      cn.for_each_candidate(i, detail::IndexSink{});
    };

}  // namespace granlayer

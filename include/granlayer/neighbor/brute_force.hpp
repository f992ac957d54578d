#pragma once
/// \file
/// Every pair is a candidate: the O(N²) reference that the cell grid is tested and benchmarked
/// against.

#include "granlayer/core/types.hpp"

namespace granlayer {

/// Lists all N(N−1)/2 pairs. Correct for any box; only sensible for small N.
template <class S = double>
class BruteForcePairs {
 public:
  using scalar_type = S;

  /// Remembers the particle count; positions are not needed.
  void rebuild(const Matrix3X<S>& positions) { size_ = positions.cols(); }

  /// Calls `f(i, j)` for every i < j.
  template <class F>
  void for_each_candidate_pair(F&& f) const {
    for (Index i = 0; i < size_; ++i) {
      for (Index j = i + 1; j < size_; ++j) f(i, j);
    }
  }

  /// Calls `f(j)` for every j ≠ `i`.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    for (Index j = 0; j < size_; ++j) {
      if (j != i) f(j);
    }
  }

 private:
  Index size_ = 0;
};

}  // namespace granlayer

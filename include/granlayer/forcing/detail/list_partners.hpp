#pragma once
/// \file
/// Each sphere's partners in a half pair list (a Verlet list stores every pair once, with no
/// way to ask for one sphere's): what local kicks draw from in the time-stepped engine.

#include <cstdint>
#include <span>
#include <vector>

#include "granlayer/core/types.hpp"

namespace granlayer::detail {

/// The partners of every sphere, in compressed rows: those of sphere i are
/// partners_[offsets_[i], offsets_[i + 1]), in the order the list gives its pairs. Derived
/// from the list alone, so it is scratch: rebuilt, not saved.
class ListPartners {
 public:
  /// Makes the table that of the pairs (firsts[k], seconds[k]) of `n` spheres, unless it is
  /// already that of the list build numbered `build` (O(n + pairs) when it is not).
  void update(Index n, std::span<const std::int32_t> firsts,
              std::span<const std::int32_t> seconds, Index build) {
    if (build == build_ && Index(offsets_.size()) == n + 1) return;
    offsets_.assign(std::size_t(n + 1), 0);
    for (std::size_t k = 0; k < firsts.size(); ++k) {
      ++offsets_[std::size_t(firsts[k]) + 1];
      ++offsets_[std::size_t(seconds[k]) + 1];
    }
    for (std::size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
    partners_.resize(2 * firsts.size());
    fill_.assign(offsets_.begin(), offsets_.end() - 1);
    for (std::size_t k = 0; k < firsts.size(); ++k) {
      partners_[std::size_t(fill_[std::size_t(firsts[k])]++)] = seconds[k];
      partners_[std::size_t(fill_[std::size_t(seconds[k])]++)] = firsts[k];
    }
    build_ = build;
  }

  /// Calls f(j) for each partner j of sphere i.
  template <class F>
  void for_each(Index i, F&& f) const {
    for (std::int32_t k = offsets_[std::size_t(i)]; k < offsets_[std::size_t(i) + 1]; ++k) {
      f(Index{partners_[std::size_t(k)]});
    }
  }

 private:
  std::vector<std::int32_t> offsets_;
  std::vector<std::int32_t> partners_;
  std::vector<std::int32_t> fill_;  // scratch of update: the next free slot of each row
  Index build_ = -1;
};

/// No table: the forcing draws no neighbours.
struct NoPartners {};

}  // namespace granlayer::detail

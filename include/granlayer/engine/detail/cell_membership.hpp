#pragma once
/// \file
/// Which sphere is in which cell, changeable in O(1): the intrusive doubly linked cell lists
/// shared by the event-driven neighbour schemes.

#include <array>
#include <cstdint>
#include <vector>

#include "granlayer/core/types.hpp"

namespace granlayer::detail {

/// Cells numbered x fastest, then y, then z, over a grid of `counts` cells.
class CellMembership {
 public:
  /// `counts` cells along x, y, z and `n` spheres, all outside any cell.
  void reset(const std::array<int, 3>& counts, Index n) {
    counts_ = counts;
    head_.assign(std::size_t(counts[0]) * std::size_t(counts[1]) * std::size_t(counts[2]), -1);
    cell_.assign(std::size_t(n), -1);
    next_.assign(std::size_t(n), -1);
    previous_.assign(std::size_t(n), -1);
  }

  [[nodiscard]] const std::array<int, 3>& counts() const { return counts_; }
  [[nodiscard]] Index cell_count() const { return Index(head_.size()); }

  [[nodiscard]] std::array<int, 3> coordinates(Index c) const {
    return {int(c % counts_[0]), int((c / counts_[0]) % counts_[1]),
            int(c / (Index(counts_[0]) * counts_[1]))};
  }
  [[nodiscard]] Index flat(const std::array<int, 3>& at) const {
    return at[0] + Index(counts_[0]) * (at[1] + Index(counts_[1]) * at[2]);
  }

  /// The cell sphere `i` is in.
  [[nodiscard]] std::int32_t cell_of(Index i) const { return cell_[std::size_t(i)]; }
  /// First sphere of cell `c`, or −1; continue with `next`.
  [[nodiscard]] std::int32_t first(Index c) const { return head_[std::size_t(c)]; }
  [[nodiscard]] std::int32_t next(std::int32_t j) const { return next_[std::size_t(j)]; }

  /// Puts sphere `i` (in no cell) into cell `c`.
  void link(Index i, Index c) {
    const std::int32_t old_first = head_[std::size_t(c)];
    next_[std::size_t(i)] = old_first;
    previous_[std::size_t(i)] = -1;
    if (old_first >= 0) previous_[std::size_t(old_first)] = std::int32_t(i);
    head_[std::size_t(c)] = std::int32_t(i);
    cell_[std::size_t(i)] = std::int32_t(c);
  }

  /// Moves sphere `i` from its cell (if any) to cell `c`.
  void move(Index i, Index c) {
    if (cell_[std::size_t(i)] >= 0) unlink(i);
    link(i, c);
  }

 private:
  void unlink(Index i) {
    const std::int32_t after = next_[std::size_t(i)];
    const std::int32_t before = previous_[std::size_t(i)];
    if (before >= 0) {
      next_[std::size_t(before)] = after;
    } else {
      head_[std::size_t(cell_[std::size_t(i)])] = after;
    }
    if (after >= 0) previous_[std::size_t(after)] = before;
    cell_[std::size_t(i)] = -1;
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(counts_, head_, cell_, next_, previous_);
  }

 private:
  std::array<int, 3> counts_{1, 1, 1};
  std::vector<std::int32_t> head_, cell_, next_, previous_;
};

}  // namespace granlayer::detail

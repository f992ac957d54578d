#pragma once
/// \file
/// Event-driven neighbours by cell lists with cell-crossing events: the scheme of the reference
/// paper's own code.
///
/// The box is cut into cells a hair larger than the diameter (so a position a rounding error
/// outside its cell still has every sphere it can touch in the adjacent cells). A sphere's
/// candidates are the spheres of its own and the adjacent cells; leaving its cell is an event.
/// Each stencil entry carries the periodic shift that brings the neighbour cell's positions next
/// to this cell, so no minimum-image arithmetic is needed in the hot loop: positions stay inside
/// their cells, and a sphere leaving through a periodic face is moved by one period.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/cell_membership.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/geometry/concepts.hpp"

namespace granlayer {

/// Settings of the cell-crossing neighbour scheme (cells are sized by the diameter).
struct CellCrossingOptions {
  /// One layer of cells across a slab's height, whatever the height: needed when flights
  /// along z are not straight (gravity) or plates move, where a z crossing would not be a
  /// straight-line exit time.
  bool span_height = false;
};

/// Cell lists with cell-crossing events, for the event-driven engine.
class CellCrossing {
 public:
  using options_type = CellCrossingOptions;
  static constexpr const char* name = "cells";

  /// Cells for `geometry` and `n` spheres. Throws ParameterError naming the side when a
  /// periodic side is shorter than three diameters.
  template <Geometry G>
  void setup(const G& geometry, Index n, CellCrossingOptions options = {}) {
    lengths_ = geometry.lengths();
    const double size = double(geometry.diameter) * (1.0 + 1e-9);
    static constexpr std::array<const char*, 3> names{"lx", "ly", "lz"};
    for (int a = 0; a < 3; ++a) {
      int count = std::max(1, static_cast<int>(std::min(std::floor(lengths_[a] / size), 1e6)));
      if (a == 2 && !G::periodic[2] && options.span_height) count = 1;
      if (G::periodic[std::size_t(a)] && count < 3) {
        throw ParameterError(names[std::size_t(a)],
                             std::string("granlayer: parameter '") + names[std::size_t(a)] +
                                 "' = " + detail::format_value(lengths_[a]) +
                                 " is too small for the event-driven engine; allowed: >= 3 "
                                 "diameters (three cells)");
      }
      counts_[std::size_t(a)] = count;
      cell_length_[a] = lengths_[a] / count;
    }
    const Index cells = Index(counts_[0]) * counts_[1] * counts_[2];
    if (cells > (Index(1) << 26)) {
      throw ParameterError("lx", "granlayer: the box needs more than 2^26 cells of one diameter");
    }
    members_.reset(counts_, n);
    build_stencils(G::periodic);
  }

  /// Puts sphere `i` at position `r` (inside the box) into its cell.
  void insert(Index i, const Vec3<double>& r) { members_.link(i, cell_index_of(r)); }

  /// Calls `f(j, shift)` for every sphere j ≠ i in the cells around i's; r_j + shift is the
  /// image of j next to i.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    const std::int32_t c = members_.cell_of(i);
    for (std::int32_t k = stencil_start_[std::size_t(c)]; k < stencil_start_[std::size_t(c) + 1];
         ++k) {
      const StencilEntry& entry = stencil_[std::size_t(k)];
      for (std::int32_t j = members_.first(entry.cell); j >= 0; j = members_.next(j)) {
        if (j != i) f(j, entry.shift);
      }
    }
  }

  /// Time from now until sphere `i` (at `r`, moving at `v`) leaves its cell; `code` says
  /// through which face. The exact time whatever the horizon: a face costs one division.
  [[nodiscard]] double exit_time(Index i, const Vec3<double>& r, const Vec3<double>& v,
                                 int& code, double /*horizon*/ = free_flight::never) const {
    const std::array<int, 3> at = members_.coordinates(members_.cell_of(i));
    double best = free_flight::never;
    for (int a = 0; a < 3; ++a) {
      if (counts_[std::size_t(a)] == 1) continue;  // one cell spans the axis
      int direction = 0;
      const double lo = at[std::size_t(a)] * cell_length_[a];
      const double t = free_flight::exit_time(r[a], v[a], lo, lo + cell_length_[a], direction);
      if (t < best) {
        best = t;
        code = 2 * a + (direction > 0 ? 1 : 0);
      }
    }
    return best;
  }

  /// Moves sphere `i` (now at `r`) into the cell beyond face `code`. Returns the shift to add
  /// to its position (a period when it left through a periodic face, else zero).
  template <class PositionOf>
  Vec3<double> exit(Index i, int code, const Vec3<double>&, PositionOf&&) {
    const int axis = code / 2;
    const int direction = code % 2 == 1 ? 1 : -1;
    std::array<int, 3> at = members_.coordinates(members_.cell_of(i));
    const int n = counts_[std::size_t(axis)];
    Vec3<double> shift = Vec3<double>::Zero();
    at[std::size_t(axis)] += direction;
    if (at[std::size_t(axis)] < 0) {
      at[std::size_t(axis)] = n - 1;
      shift[axis] = lengths_[axis];
    } else if (at[std::size_t(axis)] >= n) {
      at[std::size_t(axis)] = 0;
      shift[axis] = -lengths_[axis];
    }
    members_.move(i, members_.flat(at));
    return shift;
  }

  /// Throws RuntimeError if sphere `i` at `r` is not inside its cell (to `tolerance`).
  void check(Index i, const Vec3<double>& r, double tolerance) const {
    const std::array<int, 3> at = members_.coordinates(members_.cell_of(i));
    for (int a = 0; a < 3; ++a) {
      const double lo = at[std::size_t(a)] * cell_length_[a];
      if (r[a] < lo - tolerance || r[a] > lo + cell_length_[a] + tolerance) {
        throw RuntimeError("granlayer: sphere " + std::to_string(i) + " is outside its cell");
      }
    }
  }

 private:
  struct StencilEntry {
    std::int32_t cell;
    Vec3<double> shift;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(cell, shift);
    }
  };

  [[nodiscard]] Index cell_index_of(const Vec3<double>& r) const {
    std::array<int, 3> at{};
    for (int a = 0; a < 3; ++a) {
      at[std::size_t(a)] =
          std::clamp(static_cast<int>(r[a] / cell_length_[a]), 0, counts_[std::size_t(a)] - 1);
    }
    return members_.flat(at);
  }

  void build_stencils(const std::array<bool, 3>& periodic) {
    const Index cells = members_.cell_count();
    stencil_start_.assign(std::size_t(cells) + 1, 0);
    stencil_.clear();
    for (Index c = 0; c < cells; ++c) {
      const std::array<int, 3> at = members_.coordinates(c);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const std::array<int, 3> offset{dx, dy, dz};
            std::array<int, 3> to{};
            Vec3<double> shift = Vec3<double>::Zero();
            bool inside = true;
            for (int a = 0; a < 3 && inside; ++a) {
              const int n = counts_[std::size_t(a)];
              to[std::size_t(a)] = at[std::size_t(a)] + offset[std::size_t(a)];
              if (to[std::size_t(a)] >= 0 && to[std::size_t(a)] < n) continue;
              if (!periodic[std::size_t(a)]) {
                inside = false;
              } else {
                shift[a] = to[std::size_t(a)] < 0 ? -lengths_[a] : lengths_[a];
                to[std::size_t(a)] = (to[std::size_t(a)] + n) % n;
              }
            }
            if (inside) stencil_.push_back({std::int32_t(members_.flat(to)), shift});
          }
        }
      }
      stencil_start_[std::size_t(c) + 1] = std::int32_t(stencil_.size());
    }
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(lengths_, counts_, cell_length_, members_, stencil_start_, stencil_);
  }

 private:
  Vec3<double> lengths_ = Vec3<double>::Zero();
  std::array<int, 3> counts_{};
  Vec3<double> cell_length_ = Vec3<double>::Ones();
  detail::CellMembership members_;
  std::vector<std::int32_t> stencil_start_;
  std::vector<StencilEntry> stencil_;
};

}  // namespace granlayer

#pragma once
/// \file
/// A uniform grid of cells over the box, rebuilt in O(N), that lists the particles near any
/// particle.
///
/// Cells are at least `min_cell_size` long along every axis, so two particles closer than that
/// along each axis always sit in the same or in adjacent cells. Along a periodic axis the grid
/// needs two cells or more: the side must be at least twice the neighbour range, so that only
/// the nearest periodic image of a particle can be in range. With two or three cells along an
/// axis some cells are adjacent twice over; the stencils list each neighbour cell once.
///
/// Two layouts:
///  - `CellLayout::columns`: one cell along z. Neighbours are then found by their x–y distance
///    alone, which the projected order parameter Ψ8 needs.
///  - `CellLayout::cubes`: the box is split along z too where it is long enough. In a slab with
///    gap H < 2·min_cell_size (the paper's 1.75σ with cells of σ or more) this is the same single
///    layer of cells: no sphere fits above another. For thicker slabs (up to 3σ and beyond) the
///    grid gets floor(H / min_cell_size) layers, so the work per particle stays bounded as the gap
///    grows; the columns layout stays correct for any gap, at a cost that grows with H.

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/periodic_axis.hpp"

namespace granlayer {

/// How a CellGrid divides the z axis (see the file comment).
enum class CellLayout { columns, cubes };

/// Cell lists over a geometry of scalar type `S`.
template <class S = double>
class CellGrid {
 public:
  using scalar_type = S;

  /// Largest number of cells a grid may have; a smaller `min_cell_size` is refused rather than
  /// allowed to exhaust memory.
  static constexpr Index max_cells = Index(1) << 26;

  /// A grid over `geometry` with cells at least `min_cell_size` long (length units).
  /// Throws ParameterError if the geometry is invalid or a periodic side is shorter than two
  /// cells.
  template <Geometry G>
    requires std::same_as<typename G::scalar_type, S>
  CellGrid(const G& geometry, S min_cell_size, CellLayout layout = CellLayout::cubes)
      : lengths_(geometry.lengths()), periodic_(G::periodic) {
    geometry.validate();
    require_positive("min_cell_size", min_cell_size);
    static constexpr std::array<const char*, 3> axis_names{"lx", "ly", "lz"};
    Index total = 1;
    for (int axis = 0; axis < 3; ++axis) {
      const bool split = axis < 2 || layout == CellLayout::cubes;
      const S length = lengths_[axis];
      int count = 1;
      if (split) {
        const S cells = std::floor(length / min_cell_size);
        count = cells > S(max_cells) ? int(max_cells) : std::max(1, static_cast<int>(cells));
      }
      if (split && periodic_[axis] && count < 2) {
        const std::string name = axis_names[axis];
        throw ParameterError(name, "granlayer: parameter '" + name + "' = " +
                                       detail::format_value(length) +
                                        " is too small for the cell grid; allowed: >= 2 × " +
                                       detail::format_value(min_cell_size) + " = " +
                                       detail::format_value(2 * min_cell_size) +
                                       " (twice the neighbour range, so that the nearest "
                                       "periodic image is the only one in range)");
      }
      counts_[axis] = count;
      cell_length_[axis] = length / S(count);
      inverse_cell_length_[axis] = S(count) / length;
      total *= count;
      if (total > max_cells) {
        throw ParameterError("min_cell_size", "granlayer: parameter 'min_cell_size' = " +
                                                  detail::format_value(min_cell_size) +
                                                  " gives more than 2^26 cells for this box");
      }
    }
    cell_start_.assign(static_cast<std::size_t>(total) + 1, 0);
    build_stencils();
  }

  /// Sorts the particles into cells (counting sort, O(N + cells)). Must be called again after
  /// the particles move before neighbours are asked for.
  void rebuild(const Matrix3X<S>& positions) {
    const Index n = positions.cols();
    cell_of_particle_.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      cell_of_particle_[static_cast<std::size_t>(i)] = cell_of(positions.col(i));
    }
    sort_into_cells();
  }

  /// The same as rebuild, from the cells the caller found: `cells[i]` is cell_of(position of
  /// particle i), each in [0, cell_count()). Lets threads find the cells of their own particles
  /// in parallel; the counting sort that follows is integer work alone.
  void rebuild_from_cells(std::span<const Index> cells) {
    cell_of_particle_.assign(cells.begin(), cells.end());
    sort_into_cells();
  }

  /// Every particle, grouped by cell in increasing cell index (in increasing particle index
  /// within a cell): the order in which particles renumbered by cell are numbered, so that
  /// particle cell_order()[k] becomes particle k.
  [[nodiscard]] std::span<const Index> cell_order() const { return sorted_; }

  /// Where the particles of `cell` begin in cell_order() (cell_count() gives the end of the
  /// last).
  [[nodiscard]] Index first_in(Index cell) const {
    return cell_start_[static_cast<std::size_t>(cell)];
  }

  /// Calls `f(a, b)`, a < b, once for every unordered pair of distinct particles in the same or
  /// adjacent cells whose lower-indexed cell is in [first_cell, end_cell), with the particles
  /// named by their rank in cell_order(), not by their index. Cells are visited in order, so
  /// `a` is always a particle of the range's cells, and the ranges of disjoint cell ranges
  /// together list every pair once: threads that own runs of cells list their own pairs.
  template <class F>
  void for_each_candidate_pair_by_rank(Index first_cell, Index end_cell, F&& f) const {
    for (Index c = first_cell; c < end_cell; ++c) {
      const Index here_begin = cell_start_[static_cast<std::size_t>(c)];
      const Index here_end = cell_start_[static_cast<std::size_t>(c) + 1];
      for (Index a = here_begin; a < here_end; ++a) {
        for (Index b = a + 1; b < here_end; ++b) f(a, b);
      }
      for (Index k = forward_start_[static_cast<std::size_t>(c)];
           k < forward_start_[static_cast<std::size_t>(c) + 1]; ++k) {
        const auto there = static_cast<std::size_t>(forward_[static_cast<std::size_t>(k)]);
        const Index there_begin = cell_start_[there];
        const Index there_end = cell_start_[there + 1];
        for (Index a = here_begin; a < here_end; ++a) {
          for (Index b = there_begin; b < there_end; ++b) f(a, b);
        }
      }
    }
  }

 private:
  // The counting sort of rebuild, from cell_of_particle_.
  void sort_into_cells() {
    const auto n = static_cast<Index>(cell_of_particle_.size());
    std::fill(cell_start_.begin(), cell_start_.end(), Index(0));
    for (const Index c : cell_of_particle_) ++cell_start_[static_cast<std::size_t>(c) + 1];
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    sorted_.resize(static_cast<std::size_t>(n));
    fill_cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (Index i = 0; i < n; ++i) {
      const auto c = static_cast<std::size_t>(cell_of_particle_[static_cast<std::size_t>(i)]);
      sorted_[static_cast<std::size_t>(fill_cursor_[c]++)] = i;
    }
  }

 public:

  /// Index of the cell that contains point `p` (folded into the box along periodic axes; along a
  /// bounded axis a point just outside the walls counts in the nearest cell).
  [[nodiscard]] Index cell_of(const Vec3<S>& p) const {
    Index index = 0;
    for (int axis = 2; axis >= 0; --axis) {
      S x = p[axis];
      if (periodic_[axis]) x = detail::fold_into_box(x, lengths_[axis]);
      int k = static_cast<int>(x * inverse_cell_length_[axis]);
      k = std::clamp(k, 0, counts_[axis] - 1);
      index = index * counts_[axis] + k;
    }
    return index;
  }

  /// Number of cells along x, y and z.
  [[nodiscard]] const std::array<int, 3>& counts() const { return counts_; }
  /// Total number of cells.
  [[nodiscard]] Index cell_count() const { return Index(cell_start_.size()) - 1; }
  /// Edge lengths of one cell.
  [[nodiscard]] const Vec3<S>& cell_lengths() const { return cell_length_; }

  /// The particles in `cell` after the last rebuild.
  [[nodiscard]] std::span<const Index> particles_in(Index cell) const {
    const auto begin = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(cell)]);
    const auto end = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(cell) + 1]);
    return {sorted_.data() + begin, end - begin};
  }

  /// The cells adjacent to `cell` (sharing a face, edge or corner), `cell` itself included, each
  /// listed once.
  [[nodiscard]] std::span<const Index> cells_around(Index cell) const {
    const auto begin = static_cast<std::size_t>(around_start_[static_cast<std::size_t>(cell)]);
    const auto end = static_cast<std::size_t>(around_start_[static_cast<std::size_t>(cell) + 1]);
    return {around_.data() + begin, end - begin};
  }

  /// Calls `f(i, j)` once for every unordered pair of distinct particles in the same or in
  /// adjacent cells. The caller filters by distance.
  template <class F>
  void for_each_candidate_pair(F&& f) const {
    const Index cells = cell_count();
    for (Index c = 0; c < cells; ++c) {
      const auto here = particles_in(c);
      for (std::size_t a = 0; a < here.size(); ++a) {
        for (std::size_t b = a + 1; b < here.size(); ++b) f(here[a], here[b]);
      }
      for (Index k = forward_start_[static_cast<std::size_t>(c)];
           k < forward_start_[static_cast<std::size_t>(c) + 1]; ++k) {
        const auto there = particles_in(forward_[static_cast<std::size_t>(k)]);
        for (const Index i : here) {
          for (const Index j : there) f(i, j);
        }
      }
    }
  }

  /// Number of calls `for_each_candidate_pair` makes after the last rebuild (O(cells)): a
  /// bound for buffers filled without a capacity check.
  [[nodiscard]] Index candidate_pair_count() const { return candidate_pair_count(0, cell_count()); }

  /// The same for `for_each_candidate_pair_by_rank(first_cell, end_cell, f)`.
  [[nodiscard]] Index candidate_pair_count(Index first_cell, Index end_cell) const {
    Index total = 0;
    for (Index c = first_cell; c < end_cell; ++c) {
      const Index here = Index(particles_in(c).size());
      Index there = 0;
      for (Index k = forward_start_[static_cast<std::size_t>(c)];
           k < forward_start_[static_cast<std::size_t>(c) + 1]; ++k) {
        there += Index(particles_in(forward_[static_cast<std::size_t>(k)]).size());
      }
      total += here * (here - 1) / 2 + here * there;
    }
    return total;
  }

  /// Calls `f(j)` for every particle j ≠ `i` in the cell of `i` or an adjacent one.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    for (const Index cell : cells_around(cell_of_particle_[static_cast<std::size_t>(i)])) {
      for (const Index j : particles_in(cell)) {
        if (j != i) f(j);
      }
    }
  }

 private:
  // For each cell, the cells around it (itself included) and the "forward" half of its
  // neighbours, which visits each pair of adjacent cells exactly once.
  void build_stencils() {
    const Index cells = cell_count();
    around_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
    forward_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
    around_.clear();
    forward_.clear();
    for (Index c = 0; c < cells; ++c) {
      const std::array<int, 3> at{int(c % counts_[0]), int((c / counts_[0]) % counts_[1]),
                                  int(c / (Index(counts_[0]) * counts_[1]))};
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const std::array<int, 3> offset{dx, dy, dz};
            std::array<int, 3> to{};
            bool inside = true;
            for (int axis = 0; axis < 3; ++axis) {
              to[axis] = at[axis] + offset[axis];
              if (periodic_[axis]) {
                to[axis] = (to[axis] + counts_[axis]) % counts_[axis];
              } else if (to[axis] < 0 || to[axis] >= counts_[axis]) {
                inside = false;
              }
            }
            if (!inside) continue;
            // With fewer than three cells along a periodic axis, −1 and +1 reach the same cell.
            const Index neighbour = to[0] + Index(counts_[0]) * (to[1] + Index(counts_[1]) * to[2]);
            if (std::find(around_.begin() + around_start_[static_cast<std::size_t>(c)],
                          around_.end(), neighbour) != around_.end()) {
              continue;
            }
            around_.push_back(neighbour);
            if (neighbour > c) forward_.push_back(neighbour);
          }
        }
      }
      around_start_[static_cast<std::size_t>(c) + 1] = Index(around_.size());
      forward_start_[static_cast<std::size_t>(c) + 1] = Index(forward_.size());
    }
  }

  Vec3<S> lengths_;
  std::array<bool, 3> periodic_;
  std::array<int, 3> counts_{};
  Vec3<S> cell_length_;
  Vec3<S> inverse_cell_length_;

  std::vector<Index> cell_start_;       // particles of cell c: sorted_[cell_start_[c], cell_start_[c+1])
  std::vector<Index> fill_cursor_;      // scratch for the counting sort
  std::vector<Index> sorted_;           // particle indices grouped by cell
  std::vector<Index> cell_of_particle_;
  std::vector<Index> around_start_, around_;    // neighbour cells, self included
  std::vector<Index> forward_start_, forward_;  // neighbour cells with a larger index
};

}  // namespace granlayer

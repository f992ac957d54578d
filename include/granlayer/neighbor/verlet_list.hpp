#pragma once
/// \file
/// A Verlet list for time-stepped soft spheres: every pair closer than cutoff + skin, listed
/// once, built on a cell grid, and kept until some sphere has moved half the skin.
///
/// Between rebuilds no pair can come within the cutoff without being listed: two spheres each
/// moved at most skin/2. The periodic image of each pair is fixed at build time (a shift code
/// per pair), so the force loop subtracts positions and adds a stored shift instead of folding
/// the separation; positions must therefore not be wrapped between rebuilds.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/periodic_axis.hpp"
#include "granlayer/neighbor/cell_grid.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace granlayer {

/// Half Verlet list over a geometry of scalar type `S`.
template <class S = double>
class VerletList {
 public:
  using scalar_type = S;

  /// Lists pairs closer than `cutoff` + `skin` (length units, cutoff > 0, skin >= 0).
  template <Geometry G>
    requires std::same_as<typename G::scalar_type, S>
  VerletList(const G& geometry, S cutoff, S skin)
      : grid_(geometry, checked_range(cutoff, skin)),
        range2_((cutoff + skin) * (cutoff + skin)),
        trigger2_(skin * skin / 4),
        lengths_(geometry.lengths()),
        periodic_(G::periodic) {
    for (int code = 0; code < 27; ++code) {
      const std::array<int, 3> image{code / 9 - 1, (code / 3) % 3 - 1, code % 3 - 1};
      for (int axis = 0; axis < 3; ++axis) shifts_[code][axis] = S(image[axis]) * lengths_[axis];
    }
  }

  /// Lists the pairs of `positions` and remembers them as the reference for `needs_rebuild`.
  void rebuild(const Matrix3X<S>& positions) {
    grid_.rebuild(positions);
    reference_ = positions;
    fill_pairs(positions.data(), grid_.candidate_pair_count(),
               [&](auto&& pair) { grid_.for_each_candidate_pair(pair); });
  }

  /// Lists the pairs whose lower-numbered sphere lies in cells [first_cell, end_cell) of
  /// `grid`, for spheres numbered in grid's cell order: `positions` are those grid was last
  /// rebuilt on, renumbered so that sphere grid.cell_order()[k] is now sphere k. In pair
  /// (i, j), i is in the range and j > i. Lists of disjoint cell ranges together hold every
  /// pair once, each built by the thread that owns the range. `grid`'s cells must be at least
  /// this list's range long (RuntimeError otherwise). Only spheres [keep_begin, keep_end) get
  /// their reference positions (see refilter_from).
  void rebuild_by_rank(const Matrix3X<S>& positions, const CellGrid<S>& grid, Index first_cell,
                       Index end_cell, Index keep_begin, Index keep_end) {
    const S range = std::sqrt(range2_);
    for (int axis = 0; axis < 3; ++axis) {
      // One cell along an axis has no neighbour to miss.
      if (grid.counts()[axis] > 1 && grid.cell_lengths()[axis] < range) {
        throw RuntimeError("granlayer: VerletList::rebuild_by_rank was given cells shorter than "
                           "its range");
      }
    }
    keep_reference(positions, keep_begin, keep_end);
    fill_pairs(positions.data(), grid.candidate_pair_count(first_cell, end_cell), [&](auto&& pair) {
      grid.for_each_candidate_pair_by_rank(first_cell, end_cell, pair);
    });
  }

 private:
  // The pairs within range among those `visit(f)` calls f(i, j) for (at most `bound_pairs`
  // of them), unshifted ones first.
  template <class Visit>
  void fill_pairs(const S* x, Index bound_pairs, Visit&& visit) {
    // Sized for every candidate, then filled without a branch on the distance (about one
    // candidate in three is kept, at random: a branch would be mispredicted often) and cut to
    // what was kept. The vectors keep their capacity, so in steady state nothing is allocated.
    const auto bound = static_cast<std::size_t>(bound_pairs);
    firsts_.resize(bound);
    seconds_.resize(bound);
    shifted_.clear();
    std::int32_t* first = firsts_.data();
    std::int32_t* second = seconds_.data();
    // Local copies: the rare push_back below is a call, after which members would be reloaded.
    const S range2 = range2_;
    const std::array<S, 3> length{lengths_[0], lengths_[1], lengths_[2]};
    const std::array<bool, 3> periodic = periodic_;
    std::size_t kept = 0;
    // Pairs come out cell by cell, so neighbouring entries touch neighbouring spheres. Pairs
    // seen through no periodic image go first, so the force loop can skip the shift for them;
    // the others (only across the box's faces: a well-predicted branch) are set aside.
    visit([&](Index i, Index j) {
      S d[3];
      int code = 0;
      for (int axis = 0; axis < 3; ++axis) {
        d[axis] = x[3 * i + axis] - x[3 * j + axis];
        int image = 0;
        if (periodic[axis]) {
          image = detail::nearest_image_shift(d[axis], length[axis]);
          d[axis] += S(image) * length[axis];
        }
        code = code * 3 + (image + 1);
      }
      const bool in_range = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < range2;
      if (code == unshifted_code) {
        first[kept] = static_cast<std::int32_t>(i);
        second[kept] = static_cast<std::int32_t>(j);
        kept += std::size_t(in_range);
      } else if (in_range) {
        shifted_.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                            static_cast<std::uint8_t>(code)});
      }
    });
    unshifted_count_ = Index(kept);
    const std::size_t total = kept + shifted_.size();
    firsts_.resize(total);
    seconds_.resize(total);
    shift_codes_.resize(total);
    std::fill(shift_codes_.begin(), shift_codes_.begin() + std::ptrdiff_t(kept),
              static_cast<std::uint8_t>(unshifted_code));
    for (const ShiftedPair& pair : shifted_) {
      firsts_[kept] = pair.i;
      seconds_[kept] = pair.j;
      shift_codes_[kept] = pair.code;
      ++kept;
    }
    ++builds_;
  }

 public:
  /// Lists the pairs of `outer` (a list with at least this list's range) that are within this
  /// list's range now: much cheaper than a rebuild from cells. Valid as long as `outer` is: a
  /// pair missing from `outer` cannot come within the cutoff before `outer` needs a rebuild.
  /// `threads` > 1 (with OpenMP) splits the work: each thread compacts an equal run of `outer`.
  void rebuild_from(const VerletList& outer, const Matrix3X<S>& positions, int threads = 1) {
    reference_ = positions;
#if defined(_OPENMP)
    if (threads > 1) {
      rebuild_from_in_parallel(outer, positions, threads);
      ++builds_;
      return;
    }
#else
    (void)threads;
#endif
    compact_all(outer, positions);
  }

  /// rebuild_from on one thread, with reference positions for spheres [keep_begin, keep_end)
  /// only: the others' stay as they were. A thread that checks the displacements of its own
  /// spheres needs no more, and copying the others' would pull their cache lines away from the
  /// threads that move them.
  void refilter_from(const VerletList& outer, const Matrix3X<S>& positions, Index keep_begin,
                     Index keep_end) {
    keep_reference(positions, keep_begin, keep_end);
    compact_all(outer, positions);
  }

  /// True when some sphere has moved more than half the skin since the last rebuild (the
  /// displacement counts in full, periodic wrapping aside: positions are not folded between
  /// rebuilds).
  [[nodiscard]] bool needs_rebuild(const Matrix3X<S>& positions) const {
    if (positions.cols() != reference_.cols()) return true;
    const Index n = positions.cols();
    const S* now = positions.data();
    const S* then = reference_.data();
    bool moved = false;
    for (Index k = 0; k < n; ++k) {
      const S dx = now[3 * k] - then[3 * k];
      const S dy = now[3 * k + 1] - then[3 * k + 1];
      const S dz = now[3 * k + 2] - then[3 * k + 2];
      moved |= dx * dx + dy * dy + dz * dz > trigger2_;
    }
    return moved;
  }

  /// The positions of the last rebuild, and the squared displacement (skin/2)² beyond which a
  /// sphere calls for a rebuild: for loops that check displacements as they move spheres.
  [[nodiscard]] const Matrix3X<S>& reference_positions() const { return reference_; }
  [[nodiscard]] S rebuild_trigger2() const { return trigger2_; }

  /// Pairs [0, unshifted_count()) are seen through no periodic image (zero shift).
  [[nodiscard]] Index unshifted_count() const { return unshifted_count_; }

  /// Number of listed pairs.
  [[nodiscard]] Index pair_count() const { return Index(firsts_.size()); }
  /// Pair k is (firsts()[k], seconds()[k]), seen through the image `shift(shift_codes()[k])`.
  [[nodiscard]] std::span<const std::int32_t> firsts() const { return firsts_; }
  [[nodiscard]] std::span<const std::int32_t> seconds() const { return seconds_; }
  [[nodiscard]] std::span<const std::uint8_t> shift_codes() const { return shift_codes_; }
  /// The vector to add to r_i − r_j to get the listed image of the pair.
  [[nodiscard]] const Vec3<S>& shift(std::uint8_t code) const { return shifts_[code]; }

  /// Calls `f(i, j, d)` for every listed pair, d = r_i − r_j for the listed image.
  template <class F>
  void for_each_pair(const Matrix3X<S>& positions, F&& f) const {
    for (std::size_t k = 0; k < firsts_.size(); ++k) {
      const Index i = firsts_[k];
      const Index j = seconds_[k];
      f(i, j, Vec3<S>(positions.col(i) - positions.col(j) + shifts_[shift_codes_[k]]));
    }
  }

  /// Number of rebuilds so far.
  [[nodiscard]] Index builds() const { return builds_; }

 private:
  // The pairs of `outer` within range now, unshifted ones first, on this thread.
  void compact_all(const VerletList& outer, const Matrix3X<S>& positions) {
    const std::size_t total = outer.firsts_.size();
    const auto plain = static_cast<std::size_t>(outer.unshifted_count_);
    firsts_.resize(total);
    seconds_.resize(total);
    shift_codes_.resize(total);
    std::size_t kept =
        compact</*shifted=*/false>(outer, positions.data(), 0, plain, firsts_.data(),
                                   seconds_.data(), shift_codes_.data());
    unshifted_count_ = Index(kept);
    kept += compact</*shifted=*/true>(outer, positions.data(), plain, total,
                                      firsts_.data() + kept, seconds_.data() + kept,
                                      shift_codes_.data() + kept);
    firsts_.resize(kept);
    seconds_.resize(kept);
    shift_codes_.resize(kept);
    ++builds_;
  }

  void keep_reference(const Matrix3X<S>& positions, Index begin, Index end) {
    if (reference_.cols() != positions.cols()) reference_.setZero(3, positions.cols());
    reference_.middleCols(begin, end - begin) = positions.middleCols(begin, end - begin);
  }

  // The pairs of outer's entries [begin, end) within range now, written to `first`, `second`
  // and `code`; returns how many. Branch-free compaction: each pair is written, and kept by
  // advancing the cursor. Raw pointers, and values read before anything is written: through the
  // vectors, every store (a byte store may alias anything) made the compiler reload what it had
  // read. Unshifted pairs (`Shifted` false) need no shift, and their code is known.
  template <bool Shifted>
  std::size_t compact(const VerletList& outer, const S* x, std::size_t begin, std::size_t end,
                      std::int32_t* first, std::int32_t* second, std::uint8_t* code) const {
    const std::int32_t* from_first = outer.firsts_.data();
    const std::int32_t* from_second = outer.seconds_.data();
    const std::uint8_t* from_code = outer.shift_codes_.data();
    const S range2 = range2_;
    std::size_t kept = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const std::int32_t i = from_first[k];
      const std::int32_t j = from_second[k];
      S dx = x[3 * i] - x[3 * j];
      S dy = x[3 * i + 1] - x[3 * j + 1];
      S dz = x[3 * i + 2] - x[3 * j + 2];
      std::uint8_t c = static_cast<std::uint8_t>(unshifted_code);
      if constexpr (Shifted) {
        c = from_code[k];
        const Vec3<S>& shift = shifts_[c];
        dx += shift[0];
        dy += shift[1];
        dz += shift[2];
      }
      first[kept] = i;
      second[kept] = j;
      code[kept] = c;
      kept += std::size_t(dx * dx + dy * dy + dz * dz < range2);
    }
    return kept;
  }

#if defined(_OPENMP)
  // Each thread compacts an equal run of `outer` into scratch, unshifted pairs before shifted
  // ones; the runs are then joined in order, all unshifted runs first, so the list is the one
  // a single thread builds.
  void rebuild_from_in_parallel(const VerletList& outer, const Matrix3X<S>& positions,
                                int threads) {
    const std::size_t total = outer.firsts_.size();
    const auto plain = static_cast<std::size_t>(outer.unshifted_count_);
    scratch_firsts_.resize(total);
    scratch_seconds_.resize(total);
    scratch_codes_.resize(total);
    // Per thread: where its run starts, how many unshifted and how many shifted pairs it kept.
    std::vector<std::array<std::size_t, 3>> runs(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      const auto t = std::size_t(omp_get_thread_num());
      const std::size_t begin = total * t / std::size_t(threads);
      const std::size_t end = total * (t + 1) / std::size_t(threads);
      const std::size_t split = std::clamp(plain, begin, end);
      const std::size_t unshifted =
          compact<false>(outer, positions.data(), begin, split, scratch_firsts_.data() + begin,
                         scratch_seconds_.data() + begin, scratch_codes_.data() + begin);
      const std::size_t at = begin + unshifted;
      const std::size_t shifted =
          compact<true>(outer, positions.data(), split, end, scratch_firsts_.data() + at,
                        scratch_seconds_.data() + at, scratch_codes_.data() + at);
      runs[t] = {begin, unshifted, shifted};
    }
    std::size_t kept = 0;
    for (const auto& run : runs) kept += run[1] + run[2];
    firsts_.resize(kept);
    seconds_.resize(kept);
    shift_codes_.resize(kept);
    std::size_t cursor = 0;
    const auto copy = [&](std::size_t from, std::size_t count) {
      std::copy_n(scratch_firsts_.data() + from, count, firsts_.data() + cursor);
      std::copy_n(scratch_seconds_.data() + from, count, seconds_.data() + cursor);
      std::copy_n(scratch_codes_.data() + from, count, shift_codes_.data() + cursor);
      cursor += count;
    };
    for (const auto& run : runs) copy(run[0], run[1]);
    unshifted_count_ = Index(cursor);
    for (const auto& run : runs) copy(run[0] + run[1], run[2]);
  }
#endif

  struct ShiftedPair {
    std::int32_t i;
    std::int32_t j;
    std::uint8_t code;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(i, j, code);
    }
  };
  static constexpr int unshifted_code = 13;  // image (0, 0, 0)

  static S checked_range(S cutoff, S skin) {
    require_positive("cutoff", cutoff);
    require_in_range("skin", skin, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    return cutoff + skin;
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp): the pairs and the positions they
  /// were built at. The rest follows from the constructor's arguments; the cell grid is
  /// rebuilt before each use.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(reference_, firsts_, seconds_, shift_codes_, shifted_, unshifted_count_, builds_);
  }

 private:
  CellGrid<S> grid_;
  S range2_;
  S trigger2_;
  Vec3<S> lengths_;
  std::array<bool, 3> periodic_;
  std::array<Vec3<S>, 27> shifts_{};
  Matrix3X<S> reference_;
  std::vector<std::int32_t> firsts_;
  std::vector<std::int32_t> seconds_;
  std::vector<std::uint8_t> shift_codes_;
  std::vector<ShiftedPair> shifted_;
  std::vector<std::int32_t> scratch_firsts_;  // parallel rebuild_from: the threads' runs
  std::vector<std::int32_t> scratch_seconds_;
  std::vector<std::uint8_t> scratch_codes_;
  Index unshifted_count_ = 0;
  Index builds_ = 0;
};

}  // namespace granlayer

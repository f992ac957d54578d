#pragma once
/// \file
/// Event-driven neighbours by per-sphere neighbour lists in a shell, rebuilt when a sphere
/// leaves its shell: one scheduled event per sphere and fewer candidates than cell lists.
///
/// Each sphere i has a list centre c_i (its position when its list was built) and may move up to
/// the skin δ away from it before a *shell exit* event rebuilds its list. Two spheres can then
/// only touch while |c_i − c_j| < σ + 2δ, so that is the list criterion, kept symmetric
/// (j in i's list exactly when i is in j's). In the slab the distances are measured in the x–y
/// plane only: the plates already bound z, so bouncing between them triggers no rebuild. List
/// centres sit in a grid of cells at least σ + 2δ wide, which finds the new neighbours of a
/// rebuilt sphere. Each entry carries the periodic shift of the neighbour's image (−1, 0 or +1
/// period per axis), fixed when the entry is made; a sphere's position is folded back into the box only at its own rebuild,
/// when every entry that refers to it is remade.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/cell_membership.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/geometry/close_packing.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/periodic_axis.hpp"

namespace granlayer {

/// Settings of the shell neighbour lists.
struct ShellListOptions {
  /// Skin δ in units of the diameter, (0, 1]: how far a sphere may move from its list centre
  /// before its list is rebuilt. Larger: fewer rebuilds, longer lists.
  double skin = 0.3;
  /// The smallest sphere's diameter, in length units, (0, the geometry's diameter]; 0 (the
  /// default) takes the geometry's. In a mixture the geometry's diameter is the largest, which
  /// sets the list range, and the smallest bounds how many spheres a shell can hold.
  double smallest_diameter = 0;
};

/// Shell neighbour lists with shell-exit events, for the event-driven engine.
class ShellLists {
 public:
  using options_type = ShellListOptions;
  static constexpr const char* name = "list";
  /// The most spheres the lists can hold: an entry keeps a sphere's index in 27 bits.
  static constexpr Index most_spheres = Index(1) << 27;

  /// Lists for `geometry` and `n` spheres. Throws ParameterError for a skin outside (0, 1], more
  /// than most_spheres spheres or a periodic side shorter than three list ranges.
  template <Geometry G>
  void setup(const G& geometry, Index n, ShellListOptions options = {}) {
    require_in_range("skin", options.skin, 1e-6, 1.0, "(0, 1] diameters");
    require_in_range("smallest_diameter", options.smallest_diameter, 0.0,
                     double(geometry.diameter), "[0, the geometry's diameter] (0: the same)");
    require_in_range<Index>("n", n, 0, most_spheres, "[0, 2^27] spheres with neighbour lists");
    planar_ = !G::periodic[2];
    periodic_ = G::periodic;
    lengths_ = geometry.lengths();
    diameter_ = double(geometry.diameter);
    skin_ = options.skin * diameter_;
    range_ = diameter_ + 2 * skin_;
    static constexpr std::array<const char*, 3> names{"lx", "ly", "lz"};
    for (int a = 0; a < 3; ++a) {
      const bool split = !(planar_ && a == 2);
      int count = split ? static_cast<int>(std::min(std::floor(lengths_[a] / range_), 1e6)) : 1;
      if (split && count < 3) {
        throw ParameterError(names[std::size_t(a)],
                             std::string("granlayer: parameter '") + names[std::size_t(a)] +
                                 "' = " + detail::format_value(lengths_[a]) +
                                 " is too small for the neighbour lists; allowed: >= 3 × (1 + 2 "
                                 "skin) diameters = " + detail::format_value(3 * range_));
      }
      counts_[std::size_t(a)] = std::max(1, count);
      cell_length_[a] = lengths_[a] / counts_[std::size_t(a)];
    }
    members_.reset(counts_, n);
    // The most list partners a sphere can have: spheres whose centres lie within range_ of a
    // point, at the geometry's close packing (areal density in the slab, volume density in
    // bulk), plus a margin for the edge of so small a region.
    const double smallest = options.smallest_diameter > 0 ? options.smallest_diameter : diameter_;
    const double sigma_units = planar_ ? smallest * smallest : smallest * smallest * smallest;
    // Beyond ten small diameters the slab's table ends; the bulk's packing with a layer added
    // for the plates bounds it there.
    const double gap = double(lengths_[2]) / smallest;
    const double most_dense = !planar_     ? bulk_close_packing_density
                              : gap <= 10 ? slab_close_packing(gap).density * gap
                                          : bulk_close_packing_density * (gap + 1);
    const double area_or_volume = planar_ ? std::numbers::pi * range_ * range_
                                          : 4.0 / 3.0 * std::numbers::pi * range_ * range_ * range_;
    capacity_ = static_cast<int>(std::ceil(area_or_volume * most_dense / sigma_units)) + 8;
    stride_ = std::size_t(head_words) + std::size_t(capacity_);
    words_.assign(std::size_t(n) * stride_, 0);
    for (int code = 0; code < 27; ++code) {
      const std::array<int, 3> periods{code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1};
      for (int a = 0; a < 3; ++a) shifts_[std::size_t(code)][a] = periods[std::size_t(a)] * lengths_[a];
    }
    size_ = n;
  }

  /// Puts sphere `i` at `r` into the structure without building lists (`finish_insertion` builds
  /// them all once every sphere is in).
  void insert(Index i, const Vec3<double>& r) {
    set_centre(i, r);
    members_.link(i, cell_index_of(r));
  }

  /// Builds every list from the centres given by `insert`.
  void finish_insertion() {
    for (Index i = 0; i < size_; ++i) {
      for_each_centre_near(i, [&](std::int32_t j, std::uint8_t shift) {
        if (j > i) add_pair(i, j, shift);
      });
    }
  }

  /// Calls `f(j, shift)` for every sphere in i's list; r_j + shift is the image of j near i.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    const Word* block = block_of(i);
    const auto count = static_cast<int>(block[length_word]);
    const Word* list = block + head_words;
    for (int k = 0; k < count; ++k) f(partner_of(list[k]), shifts_[shift_of(list[k])]);
  }

  /// Asks for sphere `i`'s list and centre ahead of a prediction (a cache hint only).
  void prefetch(Index i) const {
    // Two lines from the block's start: the head and at least 16 entries, past the mean list
    // length at ρ = 0.75 (about 10 at the default skin).
    const Word* block = block_of(i);
    detail::prefetch(block);
    detail::prefetch(block + 16);
  }

  /// Time from now until sphere `i` (at `r`, moving at `v`) is the skin away from its centre.
  /// A time at or beyond `horizon` may be returned as `never` without computing the root.
  [[nodiscard]] double exit_time(Index i, const Vec3<double>& r, const Vec3<double>& v,
                                 int& code, double horizon = free_flight::never) const {
    code = 0;
    Vec3<double> d = r - centre_of(i);
    Vec3<double> w = v;
    if (planar_) {
      d.z() = 0;
      w.z() = 0;
    }
    const double a = w.squaredNorm();
    if (a == 0) return free_flight::never;
    const double b = d.dot(w);
    const double c = d.squaredNorm() - skin_ * skin_;
    if (c >= 0) return 0;  // already at the shell (rounding)
    // Still inside the shell at the horizon (|d + w h|² < δ²): the exit comes later, and the
    // square root and division of its time are not needed. An infinite horizon never passes.
    if (c + horizon * (2 * b + a * horizon) < 0) return free_flight::never;
    // c < 0: one positive root; written to avoid cancellation for either sign of b.
    const double root = std::sqrt(b * b - a * c);
    return b > 0 ? -c / (b + root) : (root - b) / a;
  }

  /// Rebuilds sphere `i`'s list around its position `r`, using `position_of(j)` for the others'
  /// current positions. Returns the shift that folds `r` back into the box (the caller adds it).
  template <class PositionOf>
  Vec3<double> exit(Index i, int, const Vec3<double>& r, PositionOf&&) {
    // Drop i from its old partners' lists.
    Word* block = block_of(i);
    const Word* list = block + head_words;
    for (int k = 0; k < int(block[length_word]); ++k) remove_entry(partner_of(list[k]), std::int32_t(i));
    block[length_word] = 0;
    Vec3<double> folded = r;
    for (int a = 0; a < 3; ++a) {
      if (periodic_[std::size_t(a)]) folded[a] = detail::fold_into_box(r[a], lengths_[a]);
    }
    set_centre(i, folded);
    members_.move(i, cell_index_of(folded));
    for_each_centre_near(i, [&](std::int32_t j, std::uint8_t shift) { add_pair(i, j, shift); });
    return folded - r;
  }

  /// Throws RuntimeError if sphere `i` at `r` is further than the skin from its centre.
  void check(Index i, const Vec3<double>& r, double tolerance) const {
    Vec3<double> d = r - centre_of(i);
    if (planar_) d.z() = 0;
    if (d.norm() > skin_ + tolerance) {
      throw RuntimeError("granlayer: sphere " + std::to_string(i) + " left its neighbour shell");
    }
  }

  /// Mean list length (a cost indicator for benchmarks and docs).
  [[nodiscard]] double mean_list_length() const {
    double sum = 0;
    for (Index i = 0; i < size_; ++i) sum += double(block_of(i)[length_word]);
    return size_ == 0 ? 0 : sum / double(size_);
  }

 private:
  // Each sphere owns one block of 32-bit words: a head (its centre and list length), then its
  // list, so that a prediction finds all it needs of its own in one or two cache lines. An
  // entry is one word: the partner in the low 27 bits, in the high 5 the code of its periodic
  // shift, one of the 27 combinations of −1, 0, +1 periods per axis (an index into shifts_).
  // Entries of 32 bits, not 64: at large N the lists are the largest array an event reads, and
  // the denser they are, the more of them the caches hold (docs/notes/performance-log.md,
  // "Event-driven engine at scale").
  using Word = std::uint32_t;
  static constexpr int head_words = 8;   // centre x, y, z (two words each), length, unused
  static constexpr int length_word = 6;
  static constexpr int partner_bits = 27;
  static constexpr Word partner_mask = (Word(1) << partner_bits) - 1;
  static Word entry(std::int32_t partner, std::uint8_t shift) {
    return Word(partner) | Word(shift) << partner_bits;
  }
  static std::int32_t partner_of(Word word) { return std::int32_t(word & partner_mask); }
  static std::uint8_t shift_of(Word word) { return std::uint8_t(word >> partner_bits); }

  [[nodiscard]] Word* block_of(Index i) { return words_.data() + std::size_t(i) * stride_; }
  [[nodiscard]] const Word* block_of(Index i) const {
    return words_.data() + std::size_t(i) * stride_;
  }
  [[nodiscard]] Vec3<double> centre_of(Index i) const {
    std::array<double, 3> c;
    std::memcpy(c.data(), block_of(i), sizeof c);
    return {c[0], c[1], c[2]};
  }
  void set_centre(Index i, const Vec3<double>& c) {
    const std::array<double, 3> values{c[0], c[1], c[2]};
    std::memcpy(block_of(i), values.data(), sizeof values);
  }

  // Code of the shift (sx, sy, sz) ∈ {−1, 0, 1}³ periods, and its opposite.
  static std::uint8_t shift_code(const std::array<int, 3>& periods) {
    return std::uint8_t((periods[0] + 1) + 3 * (periods[1] + 1) + 9 * (periods[2] + 1));
  }
  static std::uint8_t opposite(std::uint8_t code) { return std::uint8_t(26 - code); }

  // Calls f(j, shift) for every j ≠ i whose centre is within range_ of i's (in projection in
  // the slab), with the shift of j's nearest image.
  template <class F>
  void for_each_centre_near(Index i, F&& f) {
    const Vec3<double> ci = centre_of(i);
    const std::array<int, 3> at = members_.coordinates(members_.cell_of(i));
    std::array<int, 3> low{}, high{};
    const double range2 = range_ * range_;
    // (Sized here, not in setup: a restored checkpoint brings its capacity but no scratch.)
    if (near_.size() < std::size_t(capacity_) + 2) near_.assign(std::size_t(capacity_) + 2, 0);
    Word* near = near_.data();
    int found = 0;
    for (int a = 0; a < 3; ++a) {
      // With fewer than three cells along an axis every cell is adjacent: visit each once.
      low[std::size_t(a)] = counts_[std::size_t(a)] >= 3 ? -1 : 0;
      high[std::size_t(a)] = counts_[std::size_t(a)] >= 3 ? 1 : counts_[std::size_t(a)] - 1;
    }
    for (int dz = low[2]; dz <= high[2]; ++dz) {
      for (int dy = low[1]; dy <= high[1]; ++dy) {
        for (int dx = low[0]; dx <= high[0]; ++dx) {
          const std::array<int, 3> offset{dx, dy, dz};
          // Centres lie inside their cells, so a neighbour cell reached across a periodic face
          // holds images one period away: the shift follows from the offset alone.
          std::array<int, 3> to{};
          std::array<int, 3> periods{0, 0, 0};
          for (int a = 0; a < 3; ++a) {
            const int n = counts_[std::size_t(a)];
            if (n < 3) {
              to[std::size_t(a)] = offset[std::size_t(a)];
              continue;
            }
            const int raw = at[std::size_t(a)] + offset[std::size_t(a)];
            periods[std::size_t(a)] = raw < 0 ? -1 : raw >= n ? 1 : 0;
            to[std::size_t(a)] = raw - periods[std::size_t(a)] * n;
          }
          const std::uint8_t code = shift_code(periods);
          const Vec3<double> image_of_i = ci - shifts_[code];
          // About a third of the spheres tested are near, in no pattern a branch predictor can
          // learn: every one is written to the scratch list, and only the near ones advance it.
          for (std::int32_t j = members_.first(members_.flat(to)); j >= 0; j = members_.next(j)) {
            Vec3<double> d = image_of_i - centre_of(j);
            if (planar_) d.z() = 0;
            near[std::size_t(found)] = entry(j, code);
            found += int(d.squaredNorm() < range2) & int(j != std::int32_t(i));
            found = std::min(found, capacity_ + 1);
          }
        }
      }
    }
    if (found > capacity_) overflow();
    for (int k = 0; k < found; ++k) {
      const Word word = near[std::size_t(k)];
      f(partner_of(word), shift_of(word));
    }
  }

  void add_pair(Index i, std::int32_t j, std::uint8_t shift) {
    append(i, entry(j, shift));
    append(j, entry(std::int32_t(i), opposite(shift)));
  }
  void append(Index i, Word word) {
    Word* block = block_of(i);
    Word& count = block[length_word];
    if (count == Word(capacity_)) overflow();
    block[head_words + count++] = word;
  }
  [[noreturn]] void overflow() const {
    throw RuntimeError("granlayer: a neighbour list overflowed (" + std::to_string(capacity_) +
                       " entries): spheres overlap or the skin is too large");
  }
  void remove_entry(std::int32_t owner, std::int32_t partner) {
    Word* block = block_of(owner);
    Word* list = block + head_words;
    Word& count = block[length_word];
    for (Word k = 0; k < count; ++k) {
      if (partner_of(list[k]) == partner) {
        list[k] = list[--count];
        return;
      }
    }
  }

  [[nodiscard]] Index cell_index_of(const Vec3<double>& r) const {
    std::array<int, 3> at{};
    for (int a = 0; a < 3; ++a) {
      double x = r[a];
      if (periodic_[std::size_t(a)]) x = detail::fold_into_box(x, lengths_[a]);
      at[std::size_t(a)] =
          std::clamp(static_cast<int>(x / cell_length_[a]), 0, counts_[std::size_t(a)] - 1);
    }
    return members_.flat(at);
  }
 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(planar_, periodic_, lengths_, diameter_, skin_, range_, counts_, cell_length_, capacity_,
            size_, stride_, words_, shifts_, members_);
  }

 private:
  bool planar_ = true;
  std::array<bool, 3> periodic_{};
  Vec3<double> lengths_ = Vec3<double>::Zero();
  double diameter_ = 1, skin_ = 0.3, range_ = 1.6;
  std::array<int, 3> counts_{};
  Vec3<double> cell_length_ = Vec3<double>::Ones();
  int capacity_ = 0;
  Index size_ = 0;
  std::size_t stride_ = head_words;
  std::vector<Word> words_;  // one block of stride_ words per sphere
  std::array<Vec3<double>, 27> shifts_{};
  detail::CellMembership members_;
  // Scratch of for_each_centre_near: one slot more than a list holds, the overflow's.
  std::vector<Word> near_;
};

}  // namespace granlayer

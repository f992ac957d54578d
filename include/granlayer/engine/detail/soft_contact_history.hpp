#pragma once
/// \file
/// The contact history of the soft-sphere engine (engine/time_stepped.hpp), for a law that
/// remembers its contacts (RemembersContacts, collision/concepts.hpp): the tangential
/// displacement ξ of every pair contact, kept beside the entries of the list the force loop
/// scans, and of every sphere at each plate.
///
/// A contact's ξ lives as long as the contact: each record carries the number of the force
/// pass that last touched it, and a record not touched by the pass before is a contact that
/// opened, so it starts again from zero. No pass over the untouched entries is needed, and a
/// pass that finds a contact costs one comparison more. When the list is renewed (a rebuild
/// from cells or a refilter of the near list, whose entries then mean other pairs), the
/// contacts of the last pass are set aside by their spheres and handed to the same pairs in
/// the new list, as LAMMPS's `fix neigh/history` does at a reneighbouring.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// In place of a contact history when the law has none: nothing stored, nothing archived.
struct NoContactHistory {};

/// ξ of the pairs of one list (3 scalars each) and of the spheres at the plates (2 each, per
/// plate), for spheres numbered as the list numbers them.
template <class S>
class ContactHistory {
 public:
  /// Starts the next force pass: what it does not touch counts as opened at the one after.
  void begin_pass() { ++pass_; }

  /// ξ of entry k of the list, zero if the pair was not in contact at the last pass; marks
  /// it in contact at this one.
  [[nodiscard]] S* pair(std::size_t k) { return touch(pair_xi_.data() + 3 * k, pair_pass_[k], 3); }

  /// ξ of sphere i at plate `plate` (0 bottom, 1 lid), likewise.
  [[nodiscard]] S* plate(Index i, int plate) {
    const std::size_t at = 2 * std::size_t(i) + std::size_t(plate);
    return touch(plate_xi_.data() + 2 * at, plate_pass_[at], 2);
  }

  /// Room for `spheres` spheres at the plates, none of them in contact.
  void size_plates(Index spheres) {
    plate_xi_.assign(4 * std::size_t(spheres), S(0));
    plate_pass_.assign(2 * std::size_t(spheres), never);
  }

  /// Sets aside the contacts of the last pass in `list`, before the list changes.
  void stash(const VerletList<S>& list) {
    stashed_.clear();
    const std::int32_t* firsts = list.firsts().data();
    const std::int32_t* seconds = list.seconds().data();
    for (std::size_t k = 0; k < pair_pass_.size(); ++k) {
      if (pair_pass_[k] != pass_) continue;
      const bool ordered = firsts[k] < seconds[k];
      const S sign = ordered ? S(1) : S(-1);
      const S* xi = pair_xi_.data() + 3 * k;
      stashed_.push_back({ordered ? firsts[k] : seconds[k], ordered ? seconds[k] : firsts[k],
                          {sign * xi[0], sign * xi[1], sign * xi[2]}});
    }
  }

  /// Gives the stashed contacts to their pairs in the renewed `list` of `spheres` spheres;
  /// every other entry starts out of contact.
  void carry_to(const VerletList<S>& list, Index spheres) {
    const auto pairs = std::size_t(list.pair_count());
    pair_xi_.assign(3 * pairs, S(0));
    pair_pass_.assign(pairs, never);
    if (stashed_.empty()) return;
    // The stashed contacts grouped by their lower sphere (a counting sort): a pair of the new
    // list then looks among the few contacts of one sphere.
    first_.assign(std::size_t(spheres) + 1, 0);
    for (const Stashed& contact : stashed_) ++first_[std::size_t(contact.low) + 1];
    for (std::size_t i = 0; i < std::size_t(spheres); ++i) first_[i + 1] += first_[i];
    grouped_.resize(stashed_.size());
    fill_.assign(first_.begin(), first_.end() - 1);
    for (const Stashed& contact : stashed_) grouped_[fill_[std::size_t(contact.low)]++] = contact;
    const std::int32_t* firsts = list.firsts().data();
    const std::int32_t* seconds = list.seconds().data();
    for (std::size_t k = 0; k < pairs; ++k) {
      const bool ordered = firsts[k] < seconds[k];
      const std::int32_t low = ordered ? firsts[k] : seconds[k];
      const std::int32_t high = ordered ? seconds[k] : firsts[k];
      for (std::size_t m = first_[std::size_t(low)]; m < first_[std::size_t(low) + 1]; ++m) {
        if (grouped_[m].high != high) continue;
        const S sign = ordered ? S(1) : S(-1);
        for (int c = 0; c < 3; ++c) pair_xi_[3 * k + std::size_t(c)] = sign * grouped_[m].xi[c];
        pair_pass_[k] = pass_;
        break;
      }
    }
  }

  /// Pair contacts of the last pass, for tests and reports.
  [[nodiscard]] Index pair_contacts() const {
    return Index(std::count(pair_pass_.begin(), pair_pass_.end(), pass_));
  }
  /// ξ of entry k (zero if not in contact at the last pass), for tests and reports.
  [[nodiscard]] Vec3<S> pair_displacement(std::size_t k) const {
    if (pair_pass_[k] != pass_) return Vec3<S>::Zero();
    return {pair_xi_[3 * k], pair_xi_[3 * k + 1], pair_xi_[3 * k + 2]};
  }
  /// ξ of sphere i at plate `plate` (zero if not in contact at the last pass).
  [[nodiscard]] Vec3<S> plate_displacement(Index i, int plate) const {
    const std::size_t at = 2 * std::size_t(i) + std::size_t(plate);
    if (plate_pass_[at] != pass_) return Vec3<S>::Zero();
    return {plate_xi_[2 * at], plate_xi_[2 * at + 1], S(0)};
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp); the scratch of carry_to is not.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(pass_, pair_xi_, pair_pass_, plate_xi_, plate_pass_);
  }

  /// Whether the records fit `pairs` list entries and `spheres` spheres (a restored state).
  [[nodiscard]] bool fits(Index pairs, Index spheres) const {
    return pair_pass_.size() == std::size_t(pairs) && pair_xi_.size() == 3 * std::size_t(pairs) &&
           plate_pass_.size() == 2 * std::size_t(spheres) &&
           plate_xi_.size() == 4 * std::size_t(spheres);
  }

 private:
  // A pass number no pass follows: pass_ starts at 0 and only grows.
  static constexpr std::int64_t never = std::numeric_limits<std::int64_t>::min();

  S* touch(S* xi, std::int64_t& last, int size) {
    if (last != pass_ - 1) {
      for (int c = 0; c < size; ++c) xi[c] = S(0);
    }
    last = pass_;
    return xi;
  }

  struct Stashed {
    std::int32_t low;
    std::int32_t high;
    S xi[3];  // oriented as v_low − v_high
  };

  std::int64_t pass_ = 0;
  std::vector<S> pair_xi_;
  std::vector<std::int64_t> pair_pass_;
  std::vector<S> plate_xi_;
  std::vector<std::int64_t> plate_pass_;
  // Scratch of stash and carry_to.
  std::vector<Stashed> stashed_;
  std::vector<Stashed> grouped_;
  std::vector<std::size_t> first_;
  std::vector<std::size_t> fill_;
};

}  // namespace granlayer::detail

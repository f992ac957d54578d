#pragma once
/// \file
/// ContactBatch: the earliest contact among a sphere's neighbour candidates, found without a
/// data-dependent branch per candidate.
///
/// Half of the candidates of a prediction recede and most of the rest miss, in no pattern a
/// branch predictor can learn; testing them one by one spends more time on mispredicted
/// branches than on arithmetic. So the candidates' relative positions and velocities are
/// gathered into columns first, and one pass over them, two lanes at a time in vector
/// registers, computes every contact time and keeps the earliest with selects instead of
/// branches. The rule is that of free_flight::pair_collision_time, candidate by candidate:
/// receding or grazing pairs never collide, a pair touching or overlapping while approaching
/// collides now, and the root is taken as c / (−b + √D).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/packet2.hpp"

namespace granlayer {

/// Up to `capacity` candidates' relative states, then their earliest contact.
class ContactBatch {
 public:
  static constexpr int capacity = 32;

 private:
  // The kernel works on packets of two doubles (one SSE2 or NEON register; a plain double
  // where neither exists): a shell list at ρ = 0.75 holds about 7 candidates, and wider groups
  // would spend more on padding the last one than they save (docs/notes/performance-log.md,
  // "Taking the data-dependent branches out"). Selects stay in vector registers: on arrays this
  // short, GCC compiles Eigen's public `select` to a branch per lane, which mispredicts here.
  using Packet = detail::Packet2;

 public:
  /// Candidates computed together, the width of the kernel's vector registers.
  static constexpr int lanes = Packet::lanes;

  /// Adds candidate `who` at separation `r` = r_i − r_j with relative velocity `v` = v_i − v_j.
  /// The batch must not be full.
  void add(std::int32_t who, const Vec3<double>& r, const Vec3<double>& v) {
    const auto k = static_cast<std::size_t>(size_++);
    rx_[k] = r.x();
    ry_[k] = r.y();
    rz_[k] = r.z();
    vx_[k] = v.x();
    vy_[k] = v.y();
    vz_[k] = v.z();
    who_[k] = who;
  }
  /// The same, for spheres touching at their own distance `contact` (a mixture: the mean of
  /// the two diameters); the batch is then emptied by take_earliest_each.
  void add(std::int32_t who, const Vec3<double>& r, const Vec3<double>& v, double contact) {
    contact2_[static_cast<std::size_t>(size_)] = contact * contact;
    add(who, r, v);
  }

  [[nodiscard]] bool full() const { return size_ == capacity; }
  [[nodiscard]] int size() const { return size_; }

  /// Lowers `best` to the earliest contact time (spheres touching at distance `contact`)
  /// among the candidates, setting `who` to that candidate, if any is earlier than `best`;
  /// leaves both alone otherwise. Of equal times the first candidate added wins. Empties the
  /// batch.
  [[gnu::always_inline]] inline void take_earliest(double contact, double& best,
                                                   std::int32_t& who) {
    earliest<false>(contact, best, who);
  }
  /// As take_earliest, each candidate touching at the distance it was added with.
  [[gnu::always_inline]] inline void take_earliest_each(double& best, std::int32_t& who) {
    earliest<true>(0.0, best, who);
  }

 private:
  template <bool per_candidate>
  [[gnu::always_inline]] inline void earliest(double contact, double& best, std::int32_t& who) {
    using detail::load, detail::less, detail::max, detail::select, detail::set1, detail::sqrt;
    const auto dot = [](Packet ax, Packet ay, Packet az, Packet bx, Packet by, Packet bz) {
      return (ax * bx + ay * by) + az * bz;
    };
    if (size_ == 0) return;
    // The lanes after the last candidate, at rest: they complete the last packet whether or
    // not it needs them, which costs less than the branch that would decide.
    for (int lane = 0; lane < lanes - 1; ++lane) {
      const auto pad = static_cast<std::size_t>(size_ + lane);
      rx_[pad] = ry_[pad] = rz_[pad] = 1;
      vx_[pad] = vy_[pad] = vz_[pad] = 0;
    }
    const Packet common_contact2 = set1(contact * contact);
    const Packet zero = set1(0.0);
    const Packet never = set1(std::numeric_limits<double>::infinity());
    const Packet step = set1(double(lanes));
    Packet earliest = never;
    // Each lane keeps the index of its own earliest candidate (the first of equal times, by
    // the strict comparison), so that no search for it follows: one would mispredict its exit.
    Packet at = zero;
    Packet index = detail::counting_from(0.0);
    for (int k = 0; k < size_; k += lanes) {
      const auto u = static_cast<std::size_t>(k);
      const Packet rx = load(&rx_[u]), ry = load(&ry_[u]), rz = load(&rz_[u]);
      const Packet vx = load(&vx_[u]), vy = load(&vy_[u]), vz = load(&vz_[u]);
      const Packet b = dot(rx, ry, rz, vx, vy, vz);
      const Packet contact2 = per_candidate ? load(&contact2_[u]) : common_contact2;
      const Packet c = dot(rx, ry, rz, rx, ry, rz) - contact2;
      const Packet a = dot(vx, vy, vz, vx, vy, vz);
      const Packet discriminant = b * b - a * c;
      // Approaching (b < 0) with a real root (D > 0; touching pairs have c ≤ 0, so D ≥ b² > 0).
      // Lanes that miss compute a harmless value that the select throws away.
      const Packet root = sqrt(max(discriminant, zero));
      const Packet t = max(c / (root - b), zero);
      const Packet hits = less(b, zero) & less(zero, discriminant);
      const Packet time = select(hits, t, never);
      const Packet earlier = less(time, earliest);
      at = select(earlier, index, at);
      earliest = select(earlier, time, earliest);
      index = index + step;
    }
    // Across the lanes: the earliest time, and of equal times the lowest index. Which lane and
    // whether it beats `best` are as random as the candidates, so both are taken by arithmetic
    // rather than by branches.
    alignas(16) std::array<double, lanes> times{}, indices{};
    detail::store(times.data(), earliest);
    detail::store(indices.data(), at);
    double first = times[0];
    double first_at = indices[0];
    for (int lane = 1; lane < lanes; ++lane) {
      const auto l = static_cast<std::size_t>(lane);
      const double wins =
          double((times[l] < first) | ((times[l] == first) & (indices[l] < first_at)));
      first_at += wins * (indices[l] - first_at);
      first = std::min(first, times[l]);
    }
    const std::int32_t candidate = who_[static_cast<std::size_t>(static_cast<int>(first_at))];
    const std::int32_t take = -std::int32_t(first < best);  // all ones or zero (a ?: branches)
    who = (candidate & take) | (who & ~take);
    best = std::min(first, best);
    size_ = 0;
  }

  // Room for the pad lanes of a full batch.
  using Column = std::array<double, capacity + lanes>;
  int size_ = 0;
  Column rx_{}, ry_{}, rz_{}, vx_{}, vy_{}, vz_{};
  std::array<std::int32_t, capacity> who_{};
  Column contact2_{};  // per candidate (a mixture's); the pad lanes' never hit, being at rest
};

}  // namespace granlayer

#pragma once
/// \file
/// ContactBatch: the earliest contact among a sphere's neighbour candidates, found without a
/// data-dependent branch per candidate.
///
/// Half of the candidates of a prediction recede and most of the rest miss, in no pattern a
/// branch predictor can learn; testing them one by one spends more time on mispredicted
/// branches than on arithmetic. So the candidates' relative positions and velocities are
/// gathered into columns first, and one pass computes every contact time with selects instead
/// of branches, a loop the compiler turns into vector code. The rule is that of
/// free_flight::pair_collision_time, candidate by candidate: receding or grazing pairs never
/// collide, a pair touching or overlapping while approaching collides now, and the root is
/// taken as c / (−b + √D).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// Up to `capacity` candidates' relative states, then their earliest contact.
class ContactBatch {
 public:
  static constexpr int capacity = 32;
  // The kernel runs over whole groups of this many lanes (a multiple of every vector width in
  // use); the unused lanes of the last group hold pairs at rest, which never collide.
  static constexpr int lanes = 8;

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

  [[nodiscard]] bool full() const { return size_ == capacity; }
  [[nodiscard]] int size() const { return size_; }

  /// Lowers `best` to the earliest contact time (spheres touching at distance `contact`)
  /// among the candidates, setting `who` to that candidate, if any is earlier than `best`;
  /// leaves both alone otherwise. Empties the batch.
  void take_earliest(double contact, double& best, std::int32_t& who) {
    if (size_ == 0) return;
    const int groups = (size_ + lanes - 1) / lanes;
    const int padded = groups * lanes;
    for (int k = size_; k < padded; ++k) {
      const auto at = static_cast<std::size_t>(k);
      rx_[at] = ry_[at] = rz_[at] = 1;
      vx_[at] = vy_[at] = vz_[at] = 0;
    }
    const double contact2 = contact * contact;
    constexpr double never = std::numeric_limits<double>::infinity();
    using Group = Eigen::Array<double, lanes, 1>;
    Group earliest = Group::Constant(never);
    for (int k = 0; k < padded; k += lanes) {
      const auto column = [k](const Column& c) { return Group::Map(c.data() + k); };
      const Group rx = column(rx_), ry = column(ry_), rz = column(rz_);
      const Group vx = column(vx_), vy = column(vy_), vz = column(vz_);
      const Group b = rx * vx + ry * vy + rz * vz;
      const Group c = rx * rx + ry * ry + rz * rz - contact2;
      const Group a = vx * vx + vy * vy + vz * vz;
      const Group discriminant = b * b - a * c;
      // Approaching (b < 0) with a real root (D > 0; touching pairs have c ≤ 0, so D ≥ b² > 0).
      // Eigen's sqrt is a vector instruction that needs no errno, unlike std::sqrt; lanes that
      // miss compute a harmless value that the select throws away.
      const Group root = discriminant.max(0.0).sqrt();
      const Group t = (c / (root - b)).max(0.0);
      const Group time = (b < 0.0 && discriminant > 0.0).select(t, never);
      Group::Map(time_.data() + k) = time;
      earliest = earliest.min(time);
    }
    // The minimum by vector reduction, then its first lane: a search by comparing each lane
    // with the best so far would mispredict a branch on most batches.
    const double first = earliest.minCoeff();
    if (first < best) {
      int k = 0;
      while (time_[static_cast<std::size_t>(k)] != first) ++k;
      best = first;
      who = who_[static_cast<std::size_t>(k)];
    }
    size_ = 0;
  }

 private:
  using Column = std::array<double, capacity>;
  int size_ = 0;
  Column rx_{}, ry_{}, rz_{}, vx_{}, vy_{}, vz_{}, time_{};
  std::array<std::int32_t, capacity> who_{};
};

}  // namespace granlayer

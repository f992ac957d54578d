// ContactBatch against the one-at-a-time rule (free_flight::pair_collision_time) and against
// kinematics itself: random candidate sets of every size up to the capacity, at contact-range
// separations, plus the edge cases the rule fixes (touching, overlapping, grazing, at rest).
//
// Both compute the root as c / (−b + √D) from the same inputs, so they agree to the last bits
// up to the order of the sums and the compiler's choice of fused multiply–adds: a few ulps of
// the time, plus those of c = |r|² − σ² carried into it (δt ≈ δc / 2|b|, which dominates when
// the pair is nearly touching and c is a small difference).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/contact_batch.hpp"
#include "granlayer/engine/free_flight.hpp"

using namespace granlayer;

namespace {

constexpr double never = std::numeric_limits<double>::infinity();

struct Candidate {
  Vec3<double> r, v;
};

Candidate random_candidate(Random& random) {
  const Vec3<double> d(random.normal(), random.normal(), random.normal());
  return {d.normalized() * random.uniform(1.0, 1.5),
          Vec3<double>(random.normal(), random.normal(), random.normal())};
}

// The earliest contact by one-at-a-time prediction: (time, index), or (never, −1).
std::pair<double, int> one_by_one(const std::vector<Candidate>& cs, double contact) {
  double best = never;
  int who = -1;
  for (int k = 0; k < int(cs.size()); ++k) {
    const double t = free_flight::pair_collision_time(cs[std::size_t(k)].r, cs[std::size_t(k)].v, contact);
    if (t < best) {
      best = t;
      who = k;
    }
  }
  return {best, who};
}

std::pair<double, int> batched(const std::vector<Candidate>& cs, double contact,
                               double horizon = never) {
  ContactBatch batch;
  double best = horizon;
  std::int32_t who = -1;
  for (int k = 0; k < int(cs.size()); ++k) {
    batch.add(k, cs[std::size_t(k)].r, cs[std::size_t(k)].v);
    if (batch.full()) batch.take_earliest(contact, best, who);
  }
  batch.take_earliest(contact, best, who);
  return {best, who};
}

}  // namespace

TEST_CASE("the batched earliest contact equals the one-at-a-time rule", "[contact_batch]") {
  Random random(17);
  int found = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // Sizes past the capacity exercise a batch emptied part way through.
    const int size = 1 + int(random.below(2 * ContactBatch::capacity + 3));
    std::vector<Candidate> cs;
    for (int k = 0; k < size; ++k) cs.push_back(random_candidate(random));
    const auto [t_ref, who_ref] = one_by_one(cs, 1.0);
    const auto [t, who] = batched(cs, 1.0);
    INFO("trial " << trial << ", size " << size);
    REQUIRE(who == who_ref);
    if (who_ref < 0) {
      REQUIRE(t == never);
      continue;
    }
    ++found;
    // Kinematics: at t the pair is at contact and approaching.
    const Candidate& c = cs[std::size_t(who)];
    const double rounding_of_c = c.r.squaredNorm() / std::abs(c.r.dot(c.v));
    REQUIRE(std::abs(t - t_ref) <=
            8 * std::numeric_limits<double>::epsilon() * (t_ref + rounding_of_c));
    const Vec3<double> at = c.r + c.v * t;
    REQUIRE(std::abs(at.norm() - 1.0) < 1e-12);
    REQUIRE(at.dot(c.v) < 0);
  }
  REQUIRE(found > 3000);  // most random sets hold an approaching candidate
}

TEST_CASE("no candidate collides before the batched earliest contact", "[contact_batch]") {
  // Independent of the root formula: sample each candidate's separation on a fine time grid up
  // to the reported time; none may come closer than contact (less a rounding margin).
  Random random(23);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Candidate> cs;
    for (int k = 0; k < 12; ++k) cs.push_back(random_candidate(random));
    const double t = batched(cs, 1.0).first;
    const double end = std::isfinite(t) ? t : 5.0;
    for (const Candidate& c : cs) {
      for (int s = 0; s <= 2000; ++s) {
        const double when = end * s / 2000.0;
        REQUIRE((c.r + c.v * when).norm() >= 1.0 - 1e-9);
      }
    }
  }
}

TEST_CASE("the batch keeps a better time already known and applies the edge rules",
          "[contact_batch]") {
  const Vec3<double> x(1, 0, 0);
  SECTION("an earlier time given in is kept") {
    const std::vector<Candidate> cs{{1.5 * x, -x}};  // contact at t = 0.5
    REQUIRE(batched(cs, 1.0, 0.25) == std::pair<double, int>{0.25, -1});
    REQUIRE(batched(cs, 1.0, 0.75) == std::pair<double, int>{0.5, 0});
  }
  SECTION("touching or overlapping while approaching collides now") {
    REQUIRE(batched({{x, -x}}, 1.0).first == 0.0);
    REQUIRE(batched({{0.9 * x, -x}}, 1.0).first == 0.0);
  }
  SECTION("touching or overlapping while receding, at rest, or grazing never collides") {
    REQUIRE(batched({{x, x}}, 1.0).second == -1);
    REQUIRE(batched({{0.9 * x, x}}, 1.0).second == -1);
    REQUIRE(batched({{1.2 * x, Vec3<double>::Zero()}}, 1.0).second == -1);
    // Impact parameter exactly the contact distance: D = 0, a graze, no collision.
    REQUIRE(batched({{Vec3<double>(2, 1, 0), -x}}, 1.0).second == -1);
    REQUIRE(batched({{Vec3<double>(2, 0.999, 0), -x}}, 1.0).second == 0);
  }
  SECTION("ties go to the first candidate added") {
    REQUIRE(batched({{1.5 * x, -x}, {-1.5 * x, x}}, 1.0) == std::pair<double, int>{0.5, 0});
  }
}

TEST_CASE("of equal earliest times the first candidate wins, wherever it sits", "[contact_batch]") {
  // Every size and every position of the earliest candidate, with copies of it (the same
  // time, to the bit) at random later positions and later contacts before it: the lanes each
  // keep their own earliest, so a tie across lanes and packets must still go to the first.
  const Vec3<double> x(1, 0, 0);
  const Candidate earliest{1.5 * x, -x};         // contact at t = 0.5
  const Candidate later{2.0 * x, -x};            // contact at t = 1
  const Candidate receding{1.5 * x, x};          // never
  Random random(31);
  for (int size = 1; size <= 2 * ContactBatch::capacity + 3; ++size) {
    for (int first = 0; first < size; ++first) {
      std::vector<Candidate> cs;
      for (int k = 0; k < size; ++k) {
        if (k < first) {
          cs.push_back(random.below(2) == 0 ? later : receding);
        } else if (k == first) {
          cs.push_back(earliest);
        } else {
          const auto pick = random.below(3);
          cs.push_back(pick == 0 ? earliest : pick == 1 ? later : receding);
        }
      }
      INFO("size " << size << ", first earliest at " << first);
      REQUIRE(batched(cs, 1.0) == std::pair<double, int>{0.5, first});
    }
  }
}

// Shell neighbour lists against brute force: after the first build and after many rebuilds,
// each sphere's list holds exactly the spheres whose centres lie within σ + 2δ of its own in
// projection (nearest periodic image), each once, with the shift that puts the image there.
// And a list that cannot hold its partners fails loudly.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/geometry/slab.hpp"

using namespace granlayer;

namespace {

// The centres within `range` of sphere i's centre in projection, by checking every sphere.
std::set<std::int32_t> near_by_brute_force(const Slab<>& slab,
                                           const std::vector<Vec3<double>>& centres, std::size_t i,
                                           double range) {
  std::set<std::int32_t> near;
  for (std::size_t j = 0; j < centres.size(); ++j) {
    if (j == i) continue;
    Vec3<double> d = slab.minimum_image((centres[i] - centres[j]).eval());
    d.z() = 0;
    if (d.norm() < range) near.insert(std::int32_t(j));
  }
  return near;
}

// Checks every list against brute force, and every entry's shift against the nearest image.
void require_lists_exact(const ShellLists& lists, const Slab<>& slab,
                         const std::vector<Vec3<double>>& centres, double range) {
  for (std::size_t i = 0; i < centres.size(); ++i) {
    std::multiset<std::int32_t> listed;
    lists.for_each_candidate(Index(i), [&](std::int32_t j, const Vec3<double>& shift) {
      listed.insert(j);
      // r_j + shift is the image of j near i: its in-plane distance is the minimum image's.
      Vec3<double> d = centres[i] - (centres[std::size_t(j)] + shift);
      d.z() = 0;
      Vec3<double> nearest = slab.minimum_image((centres[i] - centres[std::size_t(j)]).eval());
      nearest.z() = 0;
      REQUIRE(d.norm() == Approx(nearest.norm()).margin(1e-12));
    });
    const std::set<std::int32_t> expected = near_by_brute_force(slab, centres, i, range);
    INFO("sphere " << i);
    REQUIRE(listed.size() == expected.size());  // no partner twice
    REQUIRE(std::set<std::int32_t>(listed.begin(), listed.end()) == expected);
  }
}

}  // namespace

TEST_CASE("shell lists hold exactly the spheres within range, built and rebuilt",
          "[shell_lists]") {
  // Random centres at about the paper's areal density (overlaps do not matter to the lists).
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75};
  const double skin = 0.2, range = 1 + 2 * skin;
  const Index n = 190;
  Random random(5);
  std::vector<Vec3<double>> centres;
  for (Index i = 0; i < n; ++i) {
    centres.emplace_back(random.uniform(0.0, 12.0), random.uniform(0.0, 12.0),
                         random.uniform(0.5, 1.25));
  }
  ShellLists lists;
  lists.setup(slab, n, ShellListOptions{.skin = skin});
  for (Index i = 0; i < n; ++i) lists.insert(i, centres[std::size_t(i)]);
  lists.finish_insertion();
  require_lists_exact(lists, slab, centres, range);

  // Rebuilds: a sphere moves to its shell (a skin away), often across a periodic side; its
  // centre is then its new position, folded into the box.
  for (int step = 0; step < 2000; ++step) {
    const auto i = std::size_t(random.below(std::uint64_t(n)));
    const double angle = random.uniform(0.0, 2 * std::numbers::pi);
    const Vec3<double> moved =
        centres[i] + Vec3<double>(skin * std::cos(angle), skin * std::sin(angle), 0);
    const Vec3<double> fold = lists.exit(Index(i), 0, moved, [](Index) { return Vec3<double>(); });
    centres[i] = moved + fold;
    REQUIRE(centres[i].x() >= 0);
    REQUIRE(centres[i].x() < 12);
    REQUIRE(centres[i].y() >= 0);
    REQUIRE(centres[i].y() < 12);
    if (step % 250 == 0) require_lists_exact(lists, slab, centres, range);
  }
  require_lists_exact(lists, slab, centres, range);
}

TEST_CASE("a shell list with more partners than it can hold fails loudly", "[shell_lists]") {
  // More centres within range of one another than any packing allows: as from overlapping
  // spheres, which must stop the run rather than drop partners.
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75};
  const Index n = 64;
  ShellLists lists;
  lists.setup(slab, n, ShellListOptions{.skin = 0.2});
  Random random(9);
  for (Index i = 0; i < n; ++i) {
    lists.insert(i, Vec3<double>(6 + 0.1 * random.uniform(), 6 + 0.1 * random.uniform(), 0.9));
  }
  REQUIRE_THROWS_WITH(lists.finish_insertion(), Catch::Contains("neighbour list overflowed"));
}

TEST_CASE("shell lists refuse more spheres than an entry can name", "[shell_lists]") {
  // An entry keeps its partner's index in 27 bits: one sphere more would wrap to sphere 0.
  // The check comes before any allocation, so the refusal costs nothing.
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75};
  ShellLists lists;
  try {
    lists.setup(slab, ShellLists::most_spheres + 1);
    FAIL("setup accepted " << ShellLists::most_spheres + 1 << " spheres");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "n");
    CHECK_THAT(error.what(), Catch::Contains("[0, 2^27]"));
  }
  CHECK_NOTHROW(lists.setup(slab, 64));
}

// How the time-stepped engine sizes its threads' bands (engine/detail/spatial_shares.hpp): the
// weights that follow measured speeds, and bands cut in proportion to weights.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/engine/detail/spatial_shares.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("speed weights stay put for equal speeds and follow unequal ones", "[thread_shares]") {
  SECTION("equal speeds: weights unchanged") {
    std::vector<double> weights{1.0, 1.0};
    const std::array<double, 2> seconds{0.3, 0.3};
    const std::array<Index, 2> spheres{1000, 1000};
    detail::update_speed_weights(weights, seconds, spheres);
    CHECK(weights[0] == 1.0);
    CHECK(weights[1] == 1.0);
  }
  SECTION("one update moves halfway to the measured speeds") {
    // Thread 1 took twice as long for as many spheres: speeds 1 and 1/2, mean 3/4.
    std::vector<double> weights{1.0, 1.0};
    const std::array<double, 2> seconds{1.0, 2.0};
    const std::array<Index, 2> spheres{500, 500};
    detail::update_speed_weights(weights, seconds, spheres);
    CHECK_THAT(weights[0], WithinRel(0.5 + 0.5 * (1.0 / 0.75), 1e-14));
    CHECK_THAT(weights[1], WithinRel(0.5 + 0.5 * (0.5 / 0.75), 1e-14));
  }
  SECTION("repeated updates settle where every thread takes as long") {
    // Threads whose cores run at 80 and 55 spheres per unit time, given spheres in proportion
    // to their weights: the fixed point is weights in the ratio of the speeds.
    const std::array<double, 2> speed{80.0, 55.0};
    std::vector<double> weights{1.0, 1.0};
    const Index n = 2000;
    for (int round = 0; round < 30; ++round) {
      const auto first = Index(std::llround(double(n) * weights[0] / (weights[0] + weights[1])));
      const std::array<Index, 2> spheres{first, n - first};
      const std::array<double, 2> seconds{double(spheres[0]) / speed[0],
                                          double(spheres[1]) / speed[1]};
      detail::update_speed_weights(weights, seconds, spheres);
    }
    CHECK_THAT(weights[0] / weights[1], WithinRel(80.0 / 55.0, 1e-3));
    CHECK_THAT(weights[0] + weights[1], WithinRel(2.0, 1e-12));
  }
  SECTION("no time or no spheres to show: nothing changes") {
    std::vector<double> weights{1.2, 0.8};
    detail::update_speed_weights(weights, std::array<double, 2>{0.0, 1.0},
                                 std::array<Index, 2>{10, 10});
    detail::update_speed_weights(weights, std::array<double, 2>{1.0, 1.0},
                                 std::array<Index, 2>{10, 0});
    CHECK(weights[0] == 1.2);
    CHECK(weights[1] == 0.8);
  }
  SECTION("a stalled thread keeps a share") {
    std::vector<double> weights{1.0, 1.0, 1.0};
    for (int round = 0; round < 20; ++round) {
      detail::update_speed_weights(weights, std::array<double, 3>{1.0, 1.0, 1e6},
                                   std::array<Index, 3>{100, 100, 100});
    }
    // Each weight is kept within [1/4, 4] before the common scaling: without that bound the
    // stalled thread's would halve at every update, to 1e-6 of the others' after 20.
    CHECK(weights[2] / weights[0] >= 1.0 / 16);
    CHECK_THAT(weights[0] + weights[1] + weights[2], WithinRel(3.0, 1e-12));
  }
}

TEST_CASE("bands are cut in proportion to the weights, in whole cells", "[thread_shares]") {
  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75};
  const Index n = 2000;
  Random random(5);
  Matrix3X<double> positions(3, n);
  for (Index i = 0; i < n; ++i) {
    positions.col(i) << random.uniform(0.0, 40.0), random.uniform(0.0, 40.0),
        random.uniform(0.5, 1.25);
  }
  for (const std::array<double, 2> weights : {std::array<double, 2>{1.0, 1.0},
                                              std::array<double, 2>{3.0, 1.0},
                                              std::array<double, 2>{0.4, 1.6}}) {
    INFO("weights " << weights[0] << ", " << weights[1]);
    detail::SpatialShares<double> shares(slab, 1.0, 0.3, 0.05, 2, n);
    for (Index i = 0; i < n; ++i) shares.cells[std::size_t(i)] = shares.grid.cell_of(positions.col(i));
    shares.grid.rebuild_from_cells(shares.cells);
    shares.choose_shares(weights);
    // A band ends at a whole cell: at most one cell's spheres from the exact share.
    Index fullest = 0;
    for (Index c = 0; c < shares.grid.cell_count(); ++c) {
      const Index end = c + 1 < shares.grid.cell_count() ? shares.grid.first_in(c + 1) : n;
      fullest = std::max(fullest, end - shares.grid.first_in(c));
    }
    const double exact = double(n) * weights[0] / (weights[0] + weights[1]);
    CHECK_THAT(double(shares.end_of(0) - shares.begin_of(0)), WithinAbs(exact, double(fullest)));
    CHECK(shares.begin_of(0) == 0);
    CHECK(shares.end_of(0) == shares.begin_of(1));
    CHECK(shares.end_of(1) == n);
  }
}

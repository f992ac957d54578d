// The cell grid against the O(N²) brute force: the same pairs within range, each once, on
// random configurations, on size ladders around cell boundaries, and on points placed exactly
// on cell faces.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/brute_force.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/pairs_within.hpp"

using namespace granlayer;

namespace {

using PairSet = std::set<std::pair<Index, Index>>;

// Uniform points, overlaps allowed: the grid must not care about physics.
template <class G>
Matrix3X<typename G::scalar_type> uniform_points(const G& g, Index n, Random& random) {
  using S = typename G::scalar_type;
  Matrix3X<S> p(3, n);
  const Vec3<S> l = g.lengths();
  for (Index i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p(a, i) = S(random.uniform(0.0, double(l[a])));
  }
  return p;
}

// Pairs within `cutoff`, as a sorted set, and a count of how often each was offered.
template <class N, class G>
PairSet pairs_from(const N& neighbors, const G& g, const Matrix3X<typename G::scalar_type>& p,
                   typename G::scalar_type cutoff, bool projected, Index& offered_twice) {
  PairSet pairs;
  offered_twice = 0;
  auto record = [&](Index i, Index j) {
    const auto key = std::minmax(i, j);
    if (!pairs.insert(key).second) ++offered_twice;
  };
  if (projected) {
    for_each_projected_pair_within(neighbors, g, p, cutoff,
                                   [&](Index i, Index j, auto, auto, auto) { record(i, j); });
  } else {
    for_each_pair_within(neighbors, g, p, cutoff, [&](Index i, Index j, auto, auto) { record(i, j); });
  }
  return pairs;
}

template <class G>
void check_against_brute_force(const G& g, const Matrix3X<typename G::scalar_type>& p,
                               typename G::scalar_type cutoff, CellLayout layout) {
  using S = typename G::scalar_type;
  CellGrid<S> grid(g, cutoff, layout);
  grid.rebuild(p);
  BruteForcePairs<S> brute;
  brute.rebuild(p);
  const bool projected = layout == CellLayout::columns;
  Index twice_grid = 0;
  Index twice_brute = 0;
  const PairSet from_grid = pairs_from(grid, g, p, cutoff, projected, twice_grid);
  const PairSet from_brute = pairs_from(brute, g, p, cutoff, projected, twice_brute);
  CHECK(twice_grid == 0);
  CHECK(twice_brute == 0);
  CHECK(from_grid == from_brute);

  // Per-particle queries offer every in-range neighbour, never the particle itself.
  for (Index i = 0; i < p.cols(); i += std::max<Index>(1, p.cols() / 17)) {
    std::vector<Index> offered;
    bool offered_self = false;
    grid.for_each_candidate(i, [&](Index j) {
      offered.push_back(j);
      if (j == i) offered_self = true;
    });
    CHECK_FALSE(offered_self);
    std::sort(offered.begin(), offered.end());
    CHECK(std::adjacent_find(offered.begin(), offered.end()) == offered.end());
    for (const auto& [a, b] : from_brute) {
      if (a == i) CHECK(std::binary_search(offered.begin(), offered.end(), b));
      if (b == i) CHECK(std::binary_search(offered.begin(), offered.end(), a));
    }
  }
}

}  // namespace

TEST_CASE("cell grid finds the brute-force pairs in the slab", "[cell_grid]") {
  Random random(11);
  for (const double height : {1.75, 1.5, 2.5, 3.0}) {
    const Slab<> slab{.lx = 12.3, .ly = 9.7, .height = height};
    const auto p = uniform_points(slab, 600, random);
    for (const double cutoff : {1.0, 1.35, 2.1}) {
      CAPTURE(height, cutoff);
      check_against_brute_force(slab, p, cutoff, CellLayout::cubes);
      check_against_brute_force(slab, p, cutoff, CellLayout::columns);
    }
  }
}

TEST_CASE("cell grid finds the brute-force pairs in the periodic box", "[cell_grid]") {
  Random random(12);
  const PeriodicBox<> box{.lx = 7.1, .ly = 8.0, .lz = 6.4};
  const auto p = uniform_points(box, 700, random);
  for (const double cutoff : {1.0, 1.6, 2.0, 3.1}) {
    CAPTURE(cutoff);
    check_against_brute_force(box, p, cutoff, CellLayout::cubes);
  }
}

TEST_CASE("cell grid works in float precision", "[cell_grid][float]") {
  Random random(13);
  const Slab<float> slab{.lx = 10.0f, .ly = 10.0f, .height = 1.75f};
  const auto p = uniform_points(slab, 400, random);
  check_against_brute_force(slab, p, 1.35f, CellLayout::columns);
}

TEST_CASE("cell grid on a size ladder around cell boundaries", "[cell_grid][ladder]") {
  // Sides just below, at and just above whole multiples of the cutoff change the cell count;
  // each must still offer every pair. Two cells per side is the smallest grid allowed.
  Random random(14);
  const double cutoff = 1.0;
  for (int cells = 2; cells <= 6; ++cells) {
    for (const double delta : {-1e-9, 0.0, 1e-9, 0.37}) {
      const double side = cells * cutoff + delta;
      if (side < 2 * cutoff) continue;
      CAPTURE(side);
      const PeriodicBox<> box{.lx = side, .ly = side + 0.5, .lz = side};
      const auto p = uniform_points(box, 150, random);
      check_against_brute_force(box, p, cutoff, CellLayout::cubes);
      const Slab<> slab{.lx = side, .ly = side, .height = 1.75};
      check_against_brute_force(slab, uniform_points(slab, 150, random), cutoff,
                                CellLayout::columns);
    }
  }
}

TEST_CASE("points on cell faces, box faces and outside the box are handled", "[cell_grid]") {
  const PeriodicBox<> box{.lx = 6.0, .ly = 6.0, .lz = 6.0};
  // A grid of points exactly on the faces of the 1σ cells, plus unwrapped images (x < 0, x >= L)
  // that must be folded into the box, and a point a rounding error below L.
  std::vector<Vec3<double>> points;
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j <= 6; j += 3) points.emplace_back(double(i), double(j), 0.5 * i);
  }
  points.emplace_back(-0.5, 2.0, 2.0);
  points.emplace_back(6.0 - 1e-16, 2.0, 2.0);
  points.emplace_back(12.25, -6.0, 18.0);
  points.emplace_back(-1e-300, 0.0, 0.0);
  Matrix3X<double> p(3, Index(points.size()));
  for (Index i = 0; i < p.cols(); ++i) p.col(i) = points[std::size_t(i)];
  check_against_brute_force(box, p, 1.0, CellLayout::cubes);
  check_against_brute_force(box, p, 1.5, CellLayout::cubes);

  // In the slab, centres a rounding error outside the plates still get a cell.
  const Slab<> slab{.lx = 6.0, .ly = 6.0, .height = 3.0};
  Matrix3X<double> q = p;
  q.row(2).setConstant(-1e-12);
  q(2, 0) = 3.0 + 1e-12;
  check_against_brute_force(slab, q, 1.0, CellLayout::cubes);
}

TEST_CASE("cell counts follow the layouts", "[cell_grid]") {
  const Slab<> thin{.lx = 10.0, .ly = 7.0, .height = 1.75};
  const CellGrid<double> thin_grid(thin, 1.0, CellLayout::cubes);
  CHECK(thin_grid.counts() == std::array<int, 3>{10, 7, 1});  // H < 2σ: one cell in z

  const Slab<> thick{.lx = 10.0, .ly = 7.0, .height = 3.0};
  CHECK(CellGrid<double>(thick, 1.0, CellLayout::cubes).counts()[2] == 3);
  CHECK(CellGrid<double>(thick, 1.0, CellLayout::columns).counts()[2] == 1);

  // Every cell length is at least the requested size.
  const CellGrid<double> grid(thick, 1.35, CellLayout::cubes);
  for (int a = 0; a < 3; ++a) CHECK(grid.cell_lengths()[a] >= 1.35);
}

TEST_CASE("a box too small for the cell grid is refused, naming the side", "[cell_grid][errors]") {
  const Slab<> narrow{.lx = 2.6, .ly = 10.0, .height = 1.75};
  try {
    CellGrid<double> grid(narrow, 1.35, CellLayout::columns);
    FAIL("expected ParameterError");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "lx");
    CHECK_THAT(error.what(), Catch::Matchers::Contains("2.7"));
  }
  const PeriodicBox<> flat{.lx = 10.0, .ly = 10.0, .lz = 1.5};
  CHECK_THROWS_AS(CellGrid<double>(flat, 1.0), ParameterError);
  CHECK_THROWS_AS(CellGrid<double>(Slab<>{.lx = 10, .ly = 10}, 0.0), ParameterError);
  CHECK_THROWS_AS(CellGrid<double>(Slab<>{.lx = 1e6, .ly = 1e6}, 1e-3), ParameterError);
  CHECK_THROWS_AS(CellGrid<double>(Slab<>{.lx = 10, .ly = 10, .height = 0.5}, 1.0),
                  ParameterError);
}

TEST_CASE("rebuild after motion and after a change of particle count", "[cell_grid]") {
  Random random(15);
  const Slab<> slab{.lx = 9.0, .ly = 9.0, .height = 1.75};
  CellGrid<double> grid(slab, 1.0);
  auto p = uniform_points(slab, 300, random);
  grid.rebuild(p);
  p.row(0).array() += 4.5;  // move everyone half a box in x
  p.conservativeResize(3, 200);
  check_against_brute_force(slab, p, 1.0, CellLayout::cubes);
  grid.rebuild(p);
  Index total = 0;
  for (Index c = 0; c < grid.cell_count(); ++c) total += Index(grid.particles_in(c).size());
  CHECK(total == 200);
}

TEST_CASE("pairs by rank over runs of cells are the candidate pairs, renumbered", "[cell_grid]") {
  Random random(17);
  const Slab<> slab{.lx = 9.0, .ly = 7.0, .height = 1.75};
  const Matrix3X<double> p = uniform_points(slab, 130, random);
  CellGrid<> grid(slab, 1.2);
  grid.rebuild(p);
  PairSet candidates;
  grid.for_each_candidate_pair([&](Index i, Index j) {
    const auto key = std::minmax(i, j);
    candidates.insert({key.first, key.second});
  });
  const auto order = grid.cell_order();
  const Index cells = grid.cell_count();
  PairSet by_rank;
  Index calls = 0;
  Index counted = 0;
  const std::pair<Index, Index> runs[3] = {{0, 5}, {5, cells / 2}, {cells / 2, cells}};
  for (const auto& [first, end] : runs) {
    counted += grid.candidate_pair_count(first, end);
    grid.for_each_candidate_pair_by_rank(first, end, [&](Index a, Index b) {
      ++calls;
      CHECK(a < b);
      CHECK(a >= grid.first_in(first));  // the lower rank is in the run's own cells
      CHECK((end == cells || a < grid.first_in(end)));
      const auto key = std::minmax(order[std::size_t(a)], order[std::size_t(b)]);
      CHECK(by_rank.insert({key.first, key.second}).second);
    });
  }
  CHECK(by_rank == candidates);
  CHECK(calls == grid.candidate_pair_count());
  CHECK(counted == calls);
}

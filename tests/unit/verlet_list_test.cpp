// The soft engine's Verlet list against an O(N²) search, around the cell-size and periodic
// boundaries, its near list filtered from it, and the lists threads build of their own cells.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

using namespace granlayer;

namespace {

using PairSet = std::set<std::pair<Index, Index>>;

PairSet brute_force(const Slab<>& slab, const Matrix3X<double>& r, double range) {
  PairSet pairs;
  for (Index i = 0; i < r.cols(); ++i) {
    for (Index j = i + 1; j < r.cols(); ++j) {
      if (slab.minimum_image((r.col(i) - r.col(j)).eval()).norm() < range) pairs.insert({i, j});
    }
  }
  return pairs;
}

// The listed pairs, each with its separation checked against the nearest image.
PairSet listed(const VerletList<>& list, const Slab<>& slab, const Matrix3X<double>& r) {
  PairSet pairs;
  list.for_each_pair(r, [&](Index i, Index j, const Vec3<double>& d) {
    const Vec3<double> nearest = slab.minimum_image((r.col(i) - r.col(j)).eval());
    CHECK((d - nearest).norm() < 1e-12);
    const auto key = std::minmax(i, j);
    CHECK(pairs.insert({key.first, key.second}).second);  // never listed twice
  });
  return pairs;
}

Matrix3X<double> scatter(const Slab<>& slab, Index n, Random& random) {
  Matrix3X<double> r(3, n);
  for (Index i = 0; i < n; ++i) {
    r.col(i) << random.uniform(0, slab.lx), random.uniform(0, slab.ly),
        random.uniform(slab.z_min(), slab.z_max());
  }
  return r;
}

}  // namespace

TEST_CASE("The Verlet list holds exactly the pairs within cutoff + skin") {
  Random random(5);
  // Sides from just above two cells of the range (the least the grid allows) to many cells.
  for (const double skin : {0.0, 0.2, 0.5}) {
    for (const double side : {2.01 * (1 + skin), 3.3 * (1 + skin), 7.0, 12.0}) {
      const Slab<> slab{.lx = side, .ly = side * 1.1, .height = 1.75};
      const Index n = Index(side * side * 1.1);
      const Matrix3X<double> r = scatter(slab, n, random);
      VerletList<> list(slab, 1.0, skin);
      list.rebuild(r);
      CHECK(listed(list, slab, r) == brute_force(slab, r, 1.0 + skin));
      CHECK(list.pair_count() == Index(brute_force(slab, r, 1.0 + skin).size()));
    }
  }
}

TEST_CASE("The near list filtered from the Verlet list equals a direct search") {
  Random random(8);
  const Slab<> slab{.lx = 9.0, .ly = 9.0, .height = 1.75};
  Matrix3X<double> r = scatter(slab, 120, random);
  VerletList<> outer(slab, 1.0, 0.5);
  VerletList<> near(slab, 1.0, 0.1);
  outer.rebuild(r);
  // Move every sphere a little (less than half the outer skin), across the periodic edges too.
  for (Index i = 0; i < r.cols(); ++i) {
    r.col(i) += Vec3<double>(random.uniform(-0.2, 0.2), random.uniform(-0.2, 0.2), 0.0) * 0.6;
  }
  CHECK_FALSE(outer.needs_rebuild(r));
  near.rebuild_from(outer, r);
  CHECK(listed(near, slab, r) == brute_force(slab, r, 1.1));
  // The unshifted pairs come first and need no periodic image.
  for (Index k = 0; k < near.unshifted_count(); ++k) {
    const Vec3<double> d = r.col(near.firsts()[std::size_t(k)]) - r.col(near.seconds()[std::size_t(k)]);
    CHECK(d.head<2>().cwiseAbs().maxCoeff() < slab.lx / 2);
  }
}

TEST_CASE("The list asks for a rebuild once a sphere has moved half the skin") {
  const Slab<> slab{.lx = 6.0, .ly = 6.0, .height = 1.75};
  Matrix3X<double> r(3, 2);
  r << 1.0, 3.0, 1.0, 1.0, 0.875, 0.875;
  VerletList<> list(slab, 1.0, 0.4);
  list.rebuild(r);
  r(0, 0) += 0.199;
  CHECK_FALSE(list.needs_rebuild(r));
  r(0, 0) += 0.002;
  CHECK(list.needs_rebuild(r));
}

TEST_CASE("The near list filtered by several threads is the one-thread list") {
  Random random(12);
  const Slab<> slab{.lx = 11.0, .ly = 9.0, .height = 1.75};
  const Matrix3X<double> r = scatter(slab, 150, random);
  VerletList<> outer(slab, 1.0, 0.6);
  outer.rebuild(r);
  VerletList<> one(slab, 1.0, 0.1);
  one.rebuild_from(outer, r, 1);
  for (const int threads : {2, 3}) {
    VerletList<> many(slab, 1.0, 0.1);
    many.rebuild_from(outer, r, threads);
    REQUIRE(many.pair_count() == one.pair_count());
    CHECK(many.unshifted_count() == one.unshifted_count());
    CHECK(std::equal(many.firsts().begin(), many.firsts().end(), one.firsts().begin()));
    CHECK(std::equal(many.seconds().begin(), many.seconds().end(), one.seconds().begin()));
    CHECK(std::equal(many.shift_codes().begin(), many.shift_codes().end(),
                     one.shift_codes().begin()));
  }
}

TEST_CASE("Lists of disjoint cell runs, spheres renumbered by cell, hold every pair once") {
  Random random(31);
  const Slab<> slab{.lx = 10.0, .ly = 8.5, .height = 1.75};
  const Matrix3X<double> r = scatter(slab, 160, random);
  const double skin = 0.3;
  CellGrid<> grid(slab, 1.0 + skin);
  grid.rebuild(r);
  const auto order = grid.cell_order();
  Matrix3X<double> renumbered(3, r.cols());
  for (Index k = 0; k < r.cols(); ++k) renumbered.col(k) = r.col(order[std::size_t(k)]);
  // Three runs of cells, as three threads would own them.
  const Index cells = grid.cell_count();
  const std::vector<Index> runs{0, cells / 3, 2 * cells / 3, cells};
  PairSet joined;
  Index total = 0;
  for (std::size_t t = 0; t + 1 < runs.size(); ++t) {
    const Index own_begin = runs[t] < cells ? grid.first_in(runs[t]) : r.cols();
    const Index own_end = runs[t + 1] < cells ? grid.first_in(runs[t + 1]) : r.cols();
    VerletList<> list(slab, 1.0, skin);
    list.rebuild_by_rank(renumbered, grid, runs[t], runs[t + 1], own_begin, own_end);
    total += list.pair_count();
    for (std::size_t k = 0; k < list.firsts().size(); ++k) {
      const Index i = list.firsts()[k];
      const Index j = list.seconds()[k];
      // The lower-numbered sphere is the run's own.
      CHECK(i < j);
      CHECK(i >= own_begin);
      CHECK(i < own_end);
    }
    for (const auto& [i, j] : listed(list, slab, renumbered)) {
      const auto key = std::minmax(order[std::size_t(i)], order[std::size_t(j)]);
      CHECK(joined.insert({key.first, key.second}).second);  // in one run's list only
    }
    // Only the run's own spheres got reference positions.
    for (Index k = 0; k < r.cols(); ++k) {
      const bool own = k >= own_begin && k < own_end;
      CHECK((list.reference_positions().col(k) == renumbered.col(k)) == own);
    }
  }
  CHECK(joined == brute_force(slab, r, 1.0 + skin));
  CHECK(total == Index(joined.size()));
}

TEST_CASE("A list refuses cells shorter than its range") {
  const Slab<> slab{.lx = 10.0, .ly = 10.0, .height = 1.75};
  Random random(3);
  const Matrix3X<double> r = scatter(slab, 40, random);
  CellGrid<> grid(slab, 1.0);
  grid.rebuild(r);
  VerletList<> list(slab, 1.0, 0.3);
  CHECK_THROWS_AS(list.rebuild_by_rank(r, grid, 0, grid.cell_count(), 0, r.cols()),
                  RuntimeError);
}

TEST_CASE("The near list refiltered for a range equals the full refilter there") {
  Random random(8);
  const Slab<> slab{.lx = 9.0, .ly = 9.0, .height = 1.75};
  const Matrix3X<double> r = scatter(slab, 120, random);
  VerletList<> outer(slab, 1.0, 0.5);
  outer.rebuild(r);
  VerletList<> full(slab, 1.0, 0.1);
  full.rebuild_from(outer, r);
  VerletList<> part(slab, 1.0, 0.1);
  part.refilter_from(outer, r, 40, 80);
  CHECK(std::equal(part.firsts().begin(), part.firsts().end(), full.firsts().begin(),
                   full.firsts().end()));
  CHECK(std::equal(part.seconds().begin(), part.seconds().end(), full.seconds().begin(),
                   full.seconds().end()));
  CHECK((part.reference_positions().middleCols(40, 40) == r.middleCols(40, 40)));
  CHECK(part.reference_positions().leftCols(40).isZero());
}

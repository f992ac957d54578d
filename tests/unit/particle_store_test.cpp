#include <catch2/catch.hpp>

#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/store/particle_store.hpp"

using namespace granlayer;

TEMPLATE_TEST_CASE("particle store holds its fields column by column", "[store]", float, double) {
  using S = TestType;
  RoughSphereStore<S> store(4);
  REQUIRE(store.size() == 4);
  CHECK(store.positions().cols() == 4);
  CHECK(store.torques().cols() == 4);
  CHECK(store.velocities().isZero(S(0)));

  // col(i) is a writable view, not a copy.
  store.positions().col(2) = Vec3<S>(S(1), S(2), S(3));
  store.angular_velocities().col(2).z() = S(5);
  CHECK(store.positions()(1, 2) == S(2));
  CHECK(store.template get<field::AngularVelocity>()(2, 2) == S(5));
}

TEMPLATE_TEST_CASE("resize keeps the first particles and zeroes new ones", "[store]", float,
                   double) {
  using S = TestType;
  HardSphereStore<S> store(3);
  store.positions().setConstant(S(7));
  store.velocities().setConstant(S(-1));
  store.resize(5);
  CHECK(store.positions().leftCols(3).isApproxToConstant(S(7)));
  CHECK(store.positions().rightCols(2).isZero(S(0)));
  CHECK(store.velocities().rightCols(2).isZero(S(0)));
  store.resize(2);
  CHECK(store.size() == 2);
  CHECK(store.velocities().cols() == 2);
  CHECK(store.velocities().isApproxToConstant(S(-1)));
  CHECK_THROWS_AS(store.resize(-1), ParameterError);
}

TEST_CASE("swap_particles exchanges every field of two particles", "[store]") {
  RoughSphereStore<double> store(3);
  for (Index i = 0; i < 3; ++i) {
    store.positions().col(i).setConstant(double(i));
    store.velocities().col(i).setConstant(10.0 + double(i));
    store.angular_velocities().col(i).setConstant(20.0 + double(i));
    store.forces().col(i).setConstant(30.0 + double(i));
    store.torques().col(i).setConstant(40.0 + double(i));
  }
  store.swap_particles(0, 2);
  CHECK(store.positions().col(0).isApproxToConstant(2.0));
  CHECK(store.velocities().col(2).isApproxToConstant(10.0));
  CHECK(store.angular_velocities().col(0).isApproxToConstant(22.0));
  CHECK(store.forces().col(1).isApproxToConstant(31.0));
  CHECK(store.torques().col(2).isApproxToConstant(40.0));
}

TEST_CASE("bytes per particle count exactly the listed fields", "[store]") {
  STATIC_REQUIRE(HardSphereStore<double>::bytes_per_particle == 6 * sizeof(double));
  STATIC_REQUIRE(HardSphereStore<float>::bytes_per_particle == 6 * sizeof(float));
  STATIC_REQUIRE(RoughSphereStore<double>::bytes_per_particle == 15 * sizeof(double));
  STATIC_REQUIRE(ParticleStore<double, field::Position>::bytes_per_particle == 3 * sizeof(double));
}

TEST_CASE("gather_from renumbers every field, range by range", "[store]") {
  RoughSphereStore<double> from(4);
  for (Index i = 0; i < 4; ++i) {
    from.positions().col(i).setConstant(double(i));
    from.velocities().col(i).setConstant(10.0 + double(i));
    from.angular_velocities().col(i).setConstant(20.0 + double(i));
    from.forces().col(i).setConstant(30.0 + double(i));
    from.torques().col(i).setConstant(40.0 + double(i));
  }
  const std::vector<Index> source{2, 0, 3, 1};
  RoughSphereStore<double> to(4);
  // Two disjoint ranges, as two threads fill them.
  to.gather_from(from, source, 0, 1);
  to.gather_from(from, source, 1, 4);
  for (Index k = 0; k < 4; ++k) {
    const double i = double(source[std::size_t(k)]);
    CHECK(to.positions().col(k).isApproxToConstant(i));
    CHECK(to.velocities().col(k).isApproxToConstant(10.0 + i));
    CHECK(to.angular_velocities().col(k).isApproxToConstant(20.0 + i));
    CHECK(to.forces().col(k).isApproxToConstant(30.0 + i));
    CHECK(to.torques().col(k).isApproxToConstant(40.0 + i));
  }
}

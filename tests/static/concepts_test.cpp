// Positive and negative checks of every role's concept: the library's models satisfy them, and
// types missing one requirement do not. All checks are compile-time; the TEST_CASEs only give
// them names in the test report.
#include <catch2/catch.hpp>

#include <type_traits>

#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/dissipation/concepts.hpp"
#include "granlayer/engine/cell_crossing.hpp"
#include "granlayer/engine/event_queue.hpp"
#include "granlayer/engine/neighbor_scheme.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/dissipation/inelastic.hpp"
#include "granlayer/forcing/concepts.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/neighbor/brute_force.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/concepts.hpp"
#include "granlayer/store/concepts.hpp"
#include "granlayer/store/particle_store.hpp"

using namespace granlayer;

namespace {

// A geometry without minimum_image.
struct NoImageBox {
  using scalar_type = double;
  static constexpr std::array<bool, 3> periodic{true, true, true};
  double diameter = 1;
  void validate() const {}
  Vec3<double> lengths() const { return Vec3<double>::Ones(); }
  double volume() const { return 1; }
  Vec3<double> wrap(const Vec3<double>& p) const { return p; }
  bool contains_center(const Vec3<double>&) const { return true; }
};

// A store whose positions are not a Matrix3X.
struct WrongPositions {
  using scalar_type = double;
  Index size() const { return 0; }
  void resize(Index) {}
  std::vector<double>& positions();
  const std::vector<double>& positions() const;
};

// A neighbour structure that forgot the per-particle query.
struct PairsOnly {
  using scalar_type = double;
  void rebuild(const Matrix3X<double>&) {}
  template <class F>
  void for_each_candidate_pair(F&&) const {}
};

// A linear spring without damping, enough to exercise the contact-force concept.
struct MockPairKernel {
  template <bool Rotates, bool Dissipation>
  void apply(const double* d, double, const double*, const double*,
             ContactResult<double>& out) const {
    for (int c = 0; c < 3; ++c) out.force[c] = d[c];
  }
};
struct MockPlateKernel {
  template <bool Rotates, bool Dissipation>
  void apply(double up, double overlap, const double*, const double*, double,
             ContactResult<double>& out) const {
    out.force[2] = up * overlap;
  }
};
struct MockSpring {
  using scalar_type = double;
  static constexpr bool has_shear = false;
  double contact_time() const { return 1; }
  StepLimit<double> step_limit(bool) const { return {1, "none"}; }
  MockPairKernel pair_kernel(double) const { return {}; }
  MockPlateKernel plate_kernel(double) const { return {}; }
  double pair_energy(double overlap) const { return overlap * overlap / 2; }
  double plate_energy(double overlap) const { return overlap * overlap / 2; }
  void validate() const {}
};
struct SpringWithoutTime : MockSpring {
  double contact_time() = delete;
};
// A kernel that cannot be asked for dissipation: not a contact law.
struct SpringWithoutKernel : MockSpring {
  int pair_kernel(double) const { return 0; }
};

// A hard rule that keeps a count per sphere.
struct CountingRule {
  using scalar_type = double;
  struct sphere_state {
    int collisions = 0;
  };
  PairChange<double> pair(const PairImpact<double, sphere_state>& impact) const {
    ++impact.first_state.collisions;
    return {-impact.velocity, impact.velocity, 0};
  }
  PlateChange<double> plate(const PlateImpact<double, sphere_state>& impact) const {
    return {-2 * impact.velocity, 0};
  }
  void validate() const {}
};
// A rule with no plate: not an ImpulsiveCollision.
struct PairOnlyRule {
  using scalar_type = double;
  PairChange<double> pair(const PairImpact<double>&) const { return {}; }
  void validate() const {}
};

// What an engine hands its policies.
struct MockContext {
  using scalar_type = double;
  Random generator;
  Index size() const { return 2; }
  Vec3<double> velocity(Index) const { return Vec3<double>::Zero(); }
  void kick(Index, const Vec3<double>&) {}
  Random& random() { return generator; }
};
struct ContextWithoutKick {
  using scalar_type = double;
  Random generator;
  Index size() const { return 2; }
  Vec3<double> velocity(Index) const { return Vec3<double>::Zero(); }
  Random& random() { return generator; }
};

struct WallOnlyForcing {
  template <class C>
  void after_wall_collision(C&, Index, int) {}
};

struct SinkWithoutFlag {
  template <class C>
  void after_energy_input(C&) {}
};

}  // namespace

TEST_CASE("geometry concepts", "[static][concepts]") {
  STATIC_REQUIRE(Geometry<Slab<double>>);
  STATIC_REQUIRE(Geometry<Slab<float>>);
  STATIC_REQUIRE(Geometry<PeriodicBox<double>>);
  STATIC_REQUIRE(PlateGeometry<Slab<double>>);
  STATIC_REQUIRE_FALSE(PlateGeometry<PeriodicBox<double>>);
  STATIC_REQUIRE_FALSE(Geometry<NoImageBox>);
  STATIC_REQUIRE_FALSE(Geometry<int>);
}

TEST_CASE("particle store concepts", "[static][concepts]") {
  STATIC_REQUIRE(MovingParticles<HardSphereStore<double>>);
  STATIC_REQUIRE(MovingParticles<HardSphereStore<float>>);
  STATIC_REQUIRE_FALSE(SpinningParticles<HardSphereStore<double>>);
  STATIC_REQUIRE(SpinningParticles<RoughSphereStore<double>>);
  STATIC_REQUIRE(ParticleStorage<ParticleStore<double, field::Position>>);
  STATIC_REQUIRE_FALSE(MovingParticles<ParticleStore<double, field::Position>>);
  STATIC_REQUIRE_FALSE(ParticleStorage<WrongPositions>);
}

TEST_CASE("neighbour structure concepts", "[static][concepts]") {
  STATIC_REQUIRE(NeighborStructure<CellGrid<double>>);
  STATIC_REQUIRE(NeighborStructure<CellGrid<float>>);
  STATIC_REQUIRE(NeighborStructure<BruteForcePairs<double>>);
  STATIC_REQUIRE_FALSE(NeighborStructure<PairsOnly>);
}

TEST_CASE("collision model concepts", "[static][concepts]") {
  STATIC_REQUIRE(ImpulsiveCollision<HardSphereCollision<double>>);
  STATIC_REQUIRE(ImpulsiveCollision<HardSphereCollision<float>>);
  STATIC_REQUIRE_FALSE(ContactForceModel<HardSphereCollision<double>>);
  STATIC_REQUIRE(ContactForceModel<MockSpring>);
  STATIC_REQUIRE_FALSE(ImpulsiveCollision<MockSpring>);
  STATIC_REQUIRE(CollisionModel<MockSpring>);
  STATIC_REQUIRE(CollisionModel<HardSphereCollision<double>>);
  STATIC_REQUIRE_FALSE(ContactForceModel<SpringWithoutTime>);
  STATIC_REQUIRE_FALSE(ContactForceModel<SpringWithoutKernel>);
  STATIC_REQUIRE(ContactForceModel<SpringDashpot<double>>);
  STATIC_REQUIRE(ContactForceModel<SmoothSpringDashpot<float>>);
  STATIC_REQUIRE(ImpulsiveCollision<CountingRule>);
  STATIC_REQUIRE(std::is_same_v<sphere_state_t<CountingRule>, CountingRule::sphere_state>);
  STATIC_REQUIRE(std::is_same_v<sphere_state_t<HardSphereCollision<>>, NoSphereState>);
  STATIC_REQUIRE_FALSE(ImpulsiveCollision<PairOnlyRule>);
  STATIC_REQUIRE_FALSE(CollisionModel<int>);
}

namespace {
// A law prepared for a step (σ, dt) whose pair kernel forgets the contact's ξ: neither kind.
struct StepKernelWithoutHistory {
  template <bool Rotates, bool Dissipation>
  void apply(const double*, double, const double*, const double*, ContactResult<double>&) const {}
};
struct HistoryPlateKernel {
  template <bool Rotates, bool Dissipation>
  void apply(double, double, const double*, const double*, double, double*,
             ContactResult<double>&) const {}
};
struct ForgetfulStepLaw : MockSpring {
  StepKernelWithoutHistory pair_kernel(double, double) const { return {}; }
  HistoryPlateKernel plate_kernel(double, double) const { return {}; }
  void pair_kernel(double) const = delete;
  void plate_kernel(double) const = delete;
};
}  // namespace

TEST_CASE("contact laws with history", "[static][concepts]") {
  STATIC_REQUIRE(ContactForceModel<FrictionalSpringDashpot<double>>);
  STATIC_REQUIRE(ContactForceModel<FrictionalSpringDashpot<float>>);
  STATIC_REQUIRE(RemembersContacts<FrictionalSpringDashpot<double>>);
  STATIC_REQUIRE_FALSE(RemembersContacts<SpringDashpot<double>>);
  STATIC_REQUIRE_FALSE(RemembersContacts<SmoothSpringDashpot<double>>);
  STATIC_REQUIRE_FALSE(RemembersContacts<MockSpring>);
  STATIC_REQUIRE_FALSE(ContactForceModel<ForgetfulStepLaw>);
  STATIC_REQUIRE(detail::needs_spin<FrictionalSpringDashpot<double>>);
  STATIC_REQUIRE_FALSE(detail::needs_spin<SpringDashpot<double>>);
}

TEST_CASE("forcing and dissipation concepts", "[static][concepts]") {
  STATIC_REQUIRE(KickContext<MockContext>);
  STATIC_REQUIRE_FALSE(KickContext<ContextWithoutKick>);
  STATIC_REQUIRE(EventForcing<NoForcing, MockContext>);
  STATIC_REQUIRE(StepForcing<NoForcing, MockContext>);
  STATIC_REQUIRE_FALSE(EventForcing<WallOnlyForcing, MockContext>);
  STATIC_REQUIRE_FALSE(EventForcing<NoForcing, ContextWithoutKick>);
  STATIC_REQUIRE(DissipationPolicy<InelasticCollisions, MockContext>);
  STATIC_REQUIRE_FALSE(DissipationPolicy<SinkWithoutFlag, MockContext>);
}

namespace {
// An event-driven neighbour scheme without exits: not a scheme.
struct NoExitScheme {
  static constexpr const char* name = "broken";
  void setup(const Slab<double>&, Index) {}
  void insert(Index, const Vec3<double>&) {}
  template <class F>
  void for_each_candidate(Index, F&&) const {}
  void check(Index, const Vec3<double>&, double) const {}
};
}  // namespace

TEST_CASE("event-driven neighbour scheme and queue concepts", "[static][concepts]") {
  STATIC_REQUIRE(EventNeighborScheme<CellCrossing>);
  STATIC_REQUIRE(EventNeighborScheme<ShellLists>);
  STATIC_REQUIRE_FALSE(EventNeighborScheme<NoExitScheme>);
  STATIC_REQUIRE(ParticleEventQueue<IndexedHeap<4>>);
  STATIC_REQUIRE(ParticleEventQueue<CalendarQueue>);
  STATIC_REQUIRE_FALSE(ParticleEventQueue<CellGrid<double>>);
}

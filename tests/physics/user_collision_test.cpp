// Collision models written outside the library and composed into both engines through their
// `collision` policy: a hard-sphere restitution that falls with the impact speed, a rule that
// keeps state per sphere, and a Hertzian soft contact. References: the rules' own definitions
// applied to one impact by hand, bookkeeping identities, and the closed-form Hertzian binary
// collision (Landau & Lifshitz, Theory of Elasticity, §9: duration 2.94 δ_max / u).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/collision/concepts.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// e(u) = 1 / (1 + u/u₀) at normal impact speed u: softer impacts are more elastic, as for
// viscoelastic spheres. The speed is the real one, whatever units the engine stores.
struct SlowingRestitution {
  using scalar_type = double;
  double u0 = 1;  // speed at which e = 1/2, > 0
  double plate_u0 = 1;

  [[nodiscard]] static double restitution(double speed, double scale) { return 1 / (1 + speed / scale); }

  template <class State>
  PairChange<double> pair(const PairImpact<double, State>& impact) const {
    const double vn = impact.normal.dot(impact.velocity);
    const double e = impact.elastic ? 1.0 : restitution(-vn * impact.velocity_scale, u0);
    const Vec3<double> dv = (-(1 + e) / 2 * vn) * impact.normal;
    return {dv, -dv, 0.25 * (1 - e * e) * vn * vn};
  }
  template <class State>
  PlateChange<double> plate(const PlateImpact<double, State>& impact) const {
    const double vn = impact.normal.dot(impact.velocity);
    const double e = impact.elastic ? 1.0 : restitution(-vn * impact.velocity_scale, plate_u0);
    return {(-(1 + e) * vn) * impact.normal, 0.5 * (1 - e * e) * vn * vn};
  }
  void validate() const {
    require_positive("u0", u0);
    require_positive("plate_u0", plate_u0);
  }
};

// Elastic smooth spheres that remember, per sphere, their last partner (−1: a plate) and how
// many impacts they took part in.
struct Remembering {
  using scalar_type = double;
  struct sphere_state {
    Index partner = -2;  // −2: none yet
    std::int64_t impacts = 0;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(partner, impacts);
    }
  };
  PairChange<double> pair(const PairImpact<double, sphere_state>& impact) const {
    impact.first_state.partner = impact.second;
    impact.second_state.partner = impact.first;
    ++impact.first_state.impacts;
    ++impact.second_state.impacts;
    const Vec3<double> dv = (-impact.normal.dot(impact.velocity)) * impact.normal;
    return {dv, -dv, 0};
  }
  PlateChange<double> plate(const PlateImpact<double, sphere_state>& impact) const {
    impact.state.partner = -1;
    ++impact.state.impacts;
    return {(-2 * impact.normal.dot(impact.velocity)) * impact.normal, 0};
  }
  void validate() const {}
};

struct Slowing : HardSpherePolicies {
  using collision = SlowingRestitution;
  using neighbors = CellCrossing;
};
struct Remembered : HardSpherePolicies {
  using collision = Remembering;
};

}  // namespace

TEST_CASE("a user's speed-dependent restitution acts in sphere and plate collisions",
          "[collision][event_driven][physics]") {
  const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10};
  for (const double closing : {0.1, 1.0, 4.0}) {
    Matrix3X<double> r(3, 2);
    Matrix3X<double> v(3, 2);
    r << 3.5, 6.5, 5, 5, 5, 5;
    v << closing / 2, -closing / 2, 0.3, 0.3, 0, 0;
    EventDrivenEngine<PeriodicBox<>, Slowing> engine({.geometry = box,
                                                      .positions = r,
                                                      .velocities = v,
                                                      .collision = SlowingRestitution{.u0 = 0.5}});
    engine.run_collisions(1);
    const Matrix3X<double> after = engine.velocities();
    const double e = 1 / (1 + closing / 0.5);
    CHECK_THAT(after(0, 1) - after(0, 0), WithinRel(e * closing, 1e-14));
    CHECK_THAT(after(1, 0), WithinAbs(0.3, 1e-15));
    CHECK_THAT(engine.kinetic_energy(),
               WithinRel(0.5 * (2 * 0.09 + 0.5 * closing * closing * e * e), 1e-14));
  }
  // One sphere falling on the bottom plate at u: it leaves at e_w(u) u.
  const Slab<> slab{.lx = 6, .ly = 6, .height = 1.75};
  for (const double u : {0.2, 3.0}) {
    Matrix3X<double> r(3, 1);
    Matrix3X<double> v(3, 1);
    r << 3, 3, 0.8;
    v << 0.1, 0, -u;
    EventDrivenEngine<Slab<>, Slowing> engine({.geometry = slab,
                                               .positions = r,
                                               .velocities = v,
                                               .collision = SlowingRestitution{.plate_u0 = 2}});
    engine.run_until(0.45 / u);  // the plate is 0.3 below the centre: met at 0.3/u, once
    REQUIRE(engine.counts().wall_collisions == 1);
    CHECK_THAT(engine.velocities()(2, 0), WithinRel(u / (1 + u / 2), 1e-14));
    CHECK_THAT(engine.velocities()(0, 0), WithinAbs(0.1, 1e-15));
  }
}

TEST_CASE("a user's rule keeps state per sphere, in the caller's numbering",
          "[collision][event_driven]") {
  // Given in the order opposite to the engine's storage order (its Z order puts sphere 1
  // first): the states come back in the caller's order.
  const PeriodicBox<> box{.lx = 10, .ly = 10, .lz = 10};
  Matrix3X<double> r(3, 2);
  Matrix3X<double> v(3, 2);
  r << 6.5, 3.5, 5, 5, 5, 5;
  v << -1, 1, 0, 0, 0, 0;
  EventDrivenEngine<PeriodicBox<>, Remembered> pair(
      {.geometry = box, .positions = r, .velocities = v});
  pair.run_collisions(1);
  const std::vector<Remembering::sphere_state> states = pair.sphere_states();
  CHECK(states[0].partner == 1);
  CHECK(states[1].partner == 0);
  CHECK(states[0].impacts == 1);

  // A gas in the slab: every collision counts twice, every plate collision once.
  const Slab<> slab{.lx = 12, .ly = 12, .height = 1.75};
  Random random(5);
  const Index n = number_for_density(slab, 0.6);
  const Matrix3X<double> start = lattice_placement(slab, n, random);
  Matrix3X<double> u(3, n);
  thermal_velocities(u, 1.0, random);
  EventDrivenEngine<Slab<>, Remembered> gas(
      {.geometry = slab, .positions = start, .velocities = u});
  gas.run_collisions(20 * n);
  const auto total = [](const std::vector<Remembering::sphere_state>& all) {
    std::int64_t sum = 0;
    for (const auto& s : all) sum += s.impacts;
    return sum;
  };
  CHECK(total(gas.sphere_states()) == 2 * gas.counts().collisions + gas.counts().wall_collisions);
  // The elastic rule conserves the energy, as the library's elastic one does.
  CHECK_THAT(gas.kinetic_energy(), WithinRel(0.5 * u.squaredNorm(), 1e-11));

  // The states are part of a checkpoint: a restored run goes on bit for bit.
  StateWriter writer;
  gas.save(writer);
  StateReader reader(writer.bytes());
  auto resumed = EventDrivenEngine<Slab<>, Remembered>::restore(reader);
  gas.run_collisions(5 * n);
  resumed.run_collisions(5 * n);
  CHECK((resumed.velocities() == gas.velocities()));
  const auto a = gas.sphere_states();
  const auto b = resumed.sphere_states();
  bool same = true;
  for (std::size_t k = 0; k < a.size(); ++k) {
    same = same && a[k].partner == b[k].partner && a[k].impacts == b[k].impacts;
  }
  CHECK(same);
}

namespace {

// A Hertzian elastic contact: F/m = K δ^{3/2} along the normal, nothing tangential (a law the
// library does not provide). `speed` is the impact speed the time step is sized for.
struct Hertz {
  using scalar_type = double;
  static constexpr bool has_shear = false;
  double stiffness = 0;  // K (1/(time² length^{1/2})), > 0
  double speed = 0;      // reference impact speed, > 0

  // δ_max of a head-on impact at `u`: energy ½u² = c K (2/5) δ^{5/2} (c = 2 for a pair, whose
  // reduced mass is m/2; 1 at a plate).
  [[nodiscard]] double deepest(double u, double c) const {
    return std::pow(5 * u * u / (4 * c * stiffness), 0.4);
  }
  // Duration 2 (δ_max/u) ∫₀¹ dx/√(1 − x^{5/2}) = 2 (δ_max/u) (2/5) B(2/5, 1/2).
  [[nodiscard]] static double duration_factor() {
    return 2 * 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  }
  [[nodiscard]] double contact_time() const {
    return duration_factor() * deepest(speed, 2) / speed;
  }
  // Verlet is stable below 2/ω, ω² = c (3/2) K δ^{1/2} at the deepest overlap.
  [[nodiscard]] StepLimit<double> step_limit(bool) const {
    const double omega2 = 2 * 1.5 * stiffness * std::sqrt(deepest(speed, 2));
    return {2 / std::sqrt(omega2), "2/omega at the deepest overlap"};
  }
  struct PairKernel {
    double stiffness, diameter;
    template <bool Rotates, bool Dissipation>
    void apply(const double* d, double r2, const double*, const double*,
               ContactResult<double>& out) const {
      const double r = std::sqrt(r2);
      const double overlap = diameter - r;
      const double scale = stiffness * overlap * std::sqrt(overlap) / r;
      for (int c = 0; c < 3; ++c) {
        out.force[c] = scale * d[c];
        out.spin_up[c] = 0;
      }
      out.dissipated_normal = out.dissipated_tangential = 0;
    }
  };
  struct PlateKernel {
    double stiffness;
    template <bool Rotates, bool Dissipation>
    void apply(double up, double overlap, const double*, const double*, double,
               ContactResult<double>& out) const {
      out.force[0] = out.force[1] = 0;
      out.force[2] = up * stiffness * overlap * std::sqrt(overlap);
      out.spin_up[0] = out.spin_up[1] = out.spin_up[2] = 0;
      out.dissipated_normal = out.dissipated_tangential = 0;
    }
  };
  [[nodiscard]] PairKernel pair_kernel(double sigma) const { return {stiffness, sigma}; }
  [[nodiscard]] PlateKernel plate_kernel(double) const { return {stiffness}; }
  [[nodiscard]] double pair_energy(double overlap) const {
    return 0.4 * stiffness * overlap * overlap * std::sqrt(overlap);
  }
  [[nodiscard]] double plate_energy(double overlap) const { return pair_energy(overlap); }
  void validate() const {
    require_positive("stiffness", stiffness);
    require_positive("speed", speed);
  }
};

struct HertzPair : SoftSpherePolicies<> {
  using store = SoftSphereStore<>;
  using collision = Hertz;
  using plates = StillPlates<>;
  using body_force = NoGravity;
};

}  // namespace

TEST_CASE("a user's Hertzian contact gives the closed-form binary collision",
          "[collision][soft][physics]") {
  static_assert(ContactForceModel<Hertz>);
  constexpr double sigma = 1.19063e-3;
  const Hertz law{.stiffness = 1.6e13, .speed = 0.2};
  // Velocity Verlet's error over one contact is O((ω dt)²) = O((π/k)²) relative: at k = 200,
  // 2.5e-4. The duration is found between steps by linear interpolation of the gap, whose
  // error is of the same order.
  constexpr double k = 200;
  const double bound = (std::numbers::pi / k) * (std::numbers::pi / k);
  SoftSphereStore<> store(2);
  const double z = 0.875 * sigma;
  store.positions().col(0) << 3.5 * sigma, 4 * sigma, z;
  store.positions().col(1) << 4.5 * sigma, 4 * sigma, z;
  store.velocities().col(0) << 0.1, 0, 0;
  store.velocities().col(1) << -0.1, 0, 0;
  const Slab<> slab{.lx = 8 * sigma, .ly = 8 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  TimeSteppedEngine<HertzPair> engine({.geometry = slab,
                                       .particles = store,
                                       .collision = law,
                                       .options = {.steps_per_contact = k}});
  const double energy = engine.kinetic_energy();
  double gap_before = 0;
  double deepest = 0;
  double worst_energy = 0;
  for (int step = 1; step < 10000; ++step) {
    engine.step();
    const auto& r = engine.particles().positions();
    const double gap = (r.col(1) - r.col(0)).norm() - sigma;
    deepest = std::max(deepest, -gap);
    // Kinetic plus stored energy, at full steps (between calls of step()).
    const double total = engine.kinetic_energy() + engine.pair_elastic_energy();
    worst_energy = std::max(worst_energy, std::abs(total / energy - 1));
    if (gap > 0) {
      const double duration = (step - 1 + -gap_before / (gap - gap_before)) * engine.dt();
      const auto& v = engine.particles().velocities();
      CHECK_THAT((v(0, 1) - v(0, 0)) / 0.2, WithinAbs(1.0, bound));
      CHECK_THAT(duration, WithinRel(law.contact_time(), bound));
      CHECK_THAT(deepest, WithinRel(law.deepest(0.2, 2), bound));
      CHECK(worst_energy < bound);
      return;
    }
    gap_before = gap;
  }
  FAIL("the pair never separated");
}

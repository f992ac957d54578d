// The time-stepped soft-sphere engine against the closed-form binary contact, conservation
// laws and exact static and rolling limits. References: the analytic solution of the linear
// spring-dashpot (collision/restitution.hpp, redone in tests/unit/soft_contact_test.cpp);
// conservation of angular momentum about the contact point for a sphere brought to rolling.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "support/soft_scenes.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter (m)

// Rough spheres on a still plate under gravity.
struct Resting : SoftSpherePolicies<> {
  using plates = StillPlates<>;
};
// The paper's vibrated layer with the plates' work recorded.
struct Probed : SoftSpherePolicies<> {
  using probe = PlateWorkTotals<>;
};

Slab<> small_slab(double side = 8.0) {
  return {.lx = side * sigma, .ly = side * sigma, .height = 1.75 * sigma, .diameter = sigma};
}

struct Measured {
  double restitution;
  double contact_time;
};

// Two spheres start touching and approach head-on at relative speed 0.2 m/s; the contact ends
// when the gap opens, located between steps by linear interpolation.
template <class Contact>
Measured pair_collision(const Contact& law, double steps_per_contact) {
  RoughSphereStore<> store(2);
  const double z = 0.875 * sigma;
  store.positions().col(0) << 3.5 * sigma, 4 * sigma, z;
  store.positions().col(1) << 4.5 * sigma, 4 * sigma, z;
  store.velocities().col(0) << 0.1, 0, 0;
  store.velocities().col(1) << -0.1, 0, 0;
  TimeSteppedEngine<Free> engine({.geometry = small_slab(),
                                  .particles = store,
                                  .collision = law,
                                  .options = {.steps_per_contact = steps_per_contact}});
  double gap_before = 0;
  for (int step = 1; step < 100000; ++step) {
    engine.step();
    const auto& r = engine.particles().positions();
    const double gap = (r.col(1) - r.col(0)).norm() - sigma;
    if (gap > 0) {
      const double crossing = (step - 1 + -gap_before / (gap - gap_before)) * engine.dt();
      const auto& v = engine.particles().velocities();
      return {(v(0, 1) - v(0, 0)) / 0.2, crossing};
    }
    gap_before = gap;
  }
  FAIL("the pair never separated");
  return {};
}

// A sphere starts touching the still bottom plate and moves into it at 0.1 m/s.
template <class Contact>
Measured plate_collision(const Contact& law, double steps_per_contact) {
  SoftSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma;
  store.velocities().col(0) << 0, 0, -0.1;
  const SmoothSpringDashpot<> smooth{.sphere = law.sphere, .plate = law.plate};
  // The plate's contact time is the longer one; resolve it as the pair's would be.
  TimeSteppedEngine<SmoothFree> engine({.geometry = small_slab(),
                                        .particles = store,
                                        .collision = smooth,
                                        .options = {.steps_per_contact = steps_per_contact}});
  double gap_before = 0;
  for (int step = 1; step < 100000; ++step) {
    engine.step();
    const double gap = engine.particles().positions()(2, 0) - 0.5 * sigma;
    if (gap > 0) {
      const double crossing = (step - 1 + -gap_before / (gap - gap_before)) * engine.dt();
      return {engine.particles().velocities()(2, 0) / 0.1, crossing};
    }
    gap_before = gap;
  }
  FAIL("the sphere never left the plate");
  return {};
}

}  // namespace

TEST_CASE("A head-on pair collision reproduces the analytic restitution and contact time") {
  const auto law = SpringDashpot<>::paper();
  const double e = restitution(law.sphere, ContactPartner::sphere);  // 0.8688
  const double tc = contact_time(law.sphere, ContactPartner::sphere);
  std::vector<double> errors;
  std::vector<double> time_errors;
  for (const double k : {50.0, 100.0, 200.0, 400.0}) {
    const Measured m = pair_collision(law, k);
    errors.push_back(m.restitution - e);
    time_errors.push_back(m.contact_time / tc - 1);
  }
  // The resolution, t_c/50: e ≈ 0.869 and t_c within 0.2 %.
  CHECK_THAT(e + errors[0], WithinAbs(0.869, 0.0025));
  CHECK(std::abs(time_errors[0]) < 2e-3);
  // The dashpot sees velocities half a step old, so e and t_c converge at first order: each
  // halving of dt halves the error (the next term is O(dt²), a few per cent of the first here).
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
    CHECK_THAT(std::log2(errors[k] / errors[k + 1]), WithinAbs(1.0, 0.06));
    CHECK_THAT(std::log2(time_errors[k] / time_errors[k + 1]), WithinAbs(1.0, 0.12));
  }
  // Richardson extrapolation removes the first-order term and lands on the closed form.
  CHECK_THAT(e + 2 * errors[3] - errors[2], WithinAbs(e, 2e-5));
}

TEST_CASE("An elastic pair collision conserves energy to third order in dt") {
  auto law = SpringDashpot<>::paper();
  law.sphere.damping = 0;
  law.shear = 0;
  std::vector<double> energy_errors;
  std::vector<double> time_errors;
  const double tc = contact_time(law.sphere, ContactPartner::sphere);
  for (const double k : {25.0, 50.0, 100.0}) {
    const Measured m = pair_collision(law, k);
    energy_errors.push_back(std::abs(m.restitution - 1.0));
    time_errors.push_back(std::abs(m.contact_time / tc - 1));
  }
  CHECK(energy_errors[1] < 1e-4);
  for (std::size_t k = 0; k + 1 < energy_errors.size(); ++k) {
    // Verlet's O(dt²) energy error lives only while the spring acts and vanishes with the
    // force; what stays is the one step that straddles the kink where the contact ends, a
    // local error of O(dt³).
    CHECK_THAT(std::log2(energy_errors[k] / energy_errors[k + 1]), WithinAbs(3.0, 0.2));
    // Without a dashpot the contact time is second order, as Verlet's phase error.
    CHECK_THAT(std::log2(time_errors[k] / time_errors[k + 1]), WithinAbs(2.0, 0.1));
  }
}

TEST_CASE("A sphere bouncing on a plate reproduces the plate restitution") {
  const auto law = SpringDashpot<>::paper();
  const double e = restitution(law.plate, ContactPartner::plate);  // 0.905
  const Measured m = plate_collision(law, 50.0);
  // dt is set by the shorter pair contact; the plate contact gets t_c,w/dt ≈ 71 steps and the
  // same first-order error, γ dt/2-ish: below 2e-3 here.
  CHECK_THAT(m.restitution, WithinAbs(e, 2e-3));
  CHECK_THAT(m.contact_time, WithinRel(contact_time(law.plate, ContactPartner::plate), 1e-3));
}

TEST_CASE("A sphere at rest on the plate sinks in by g/Y_w") {
  RoughSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma;
  const auto law = SpringDashpot<>::paper();
  TimeSteppedEngine<Resting> engine(
      {.geometry = small_slab(), .particles = store, .collision = law});
  engine.run_for(0.3);  // the contact's damping rate γ/2 = 100/s: 30 e-foldings
  const double overlap = 0.5 * sigma - engine.particles().positions()(2, 0);
  CHECK_THAT(overlap, WithinRel(9.80 / law.plate.young, 1e-9));
  CHECK(std::abs(engine.particles().velocities()(2, 0)) < 1e-12);
}

TEST_CASE("Shear on the plate brings a sliding sphere to rolling at 5/7 of its speed") {
  RoughSphereStore<> store(1);
  const auto law = SpringDashpot<>::paper();
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma - 9.80 / law.plate.young;
  const double v0 = 0.05;
  store.velocities().col(0) << v0, 0, 0;
  TimeSteppedEngine<Resting> engine(
      {.geometry = small_slab(), .particles = store, .collision = law});
  engine.run_for(0.1);  // slip decays at 3.5 γ_s = 700/s
  const double v = engine.particles().velocities()(0, 0);
  const double spin = engine.particles().angular_velocities()(1, 0);
  // Rolling: the contact point is at rest, v = (σ/2) ω_y.
  CHECK_THAT(v - 0.5 * sigma * spin, WithinAbs(0.0, 1e-12));
  // The friction force acts at the contact point, so m v R + I ω is conserved there
  // (I = m σ²/10 = 2/5 m R²): v_final = 5/7 v0, exactly in the integrator too.
  CHECK_THAT(v, WithinRel(5.0 / 7.0 * v0, 1e-9));
}

namespace {

// 150 spheres on a lattice of the 16σ slab, barely moving.
RoughSphereStore<> small_layer() {
  Random random(21);
  RoughSphereStore<> store(150);
  store.positions() = lattice_placement(small_slab(16.0), 150, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  return store;
}

// That layer vibrated with energy accounts: 60 Hz, Γ = 3.
auto vibrated_layer(double steps_per_contact, int threads = 1,
                    ThreadShares shares = ThreadShares::equal) {
  const Slab<> slab = small_slab(16.0);
  const RoughSphereStore<> store = small_layer();
  return TimeSteppedEngine<Probed>(
      {.geometry = slab,
       .particles = store,
       .collision = SpringDashpot<>::paper(),
       .options = {.steps_per_contact = steps_per_contact,
                   .threads = threads,
                   .thread_shares = shares},
       .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80)});
}

}  // namespace

TEST_CASE("Plate work balances kinetic, potential and elastic energy and dissipation") {
  std::vector<double> residuals;
  std::vector<double> drive_residuals;
  for (const double k : {50.0, 100.0}) {
    auto engine = vibrated_layer(k);
    engine.run_for(0.2);  // twelve periods: past the start's settling
    engine.start_measurement();
    const double e0 = engine.kinetic_energy() + engine.potential_energy();
    const double u0 = engine.pair_elastic_energy();
    const double w0 = engine.plate_elastic_energy();
    const Index before = engine.steps();
    engine.run_for(0.1);  // six periods
    const auto& accounts = engine.energy_accounts();
    CHECK(engine.steps() - before == engine.steps_for(0.1));
    CHECK_THAT(accounts.elapsed, WithinRel(double(engine.steps_for(0.1)) * engine.dt(), 1e-12));
    CHECK_THAT(accounts.elapsed, WithinRel(engine.probe().elapsed(), 1e-12));
    const double dissipated_pairs =
        accounts.dissipated_pair_normal + accounts.dissipated_pair_tangential;
    const double dissipated_plates =
        accounts.dissipated_plate_normal + accounts.dissipated_plate_tangential;
    const double plate_work = accounts.plate_work[0] + accounts.plate_work[1];
    const double change = engine.kinetic_energy() + engine.potential_energy() - e0 +
                          engine.pair_elastic_energy() - u0;
    REQUIRE(plate_work > 0);
    REQUIRE(dissipated_pairs > 0);
    // (F·v + τ·ω) dt of the plates = Δ(kinetic + gravitational + pair elastic) + pair losses.
    residuals.push_back(std::abs(plate_work - change - dissipated_pairs) / dissipated_pairs);
    // The plates' motion supplies that plus what their own contacts store and dissipate.
    const double drive_balance = accounts.drive_work -
                                 (change + engine.plate_elastic_energy() - w0) -
                                 dissipated_pairs - dissipated_plates;
    drive_residuals.push_back(std::abs(drive_balance) / (dissipated_pairs + dissipated_plates));
  }
  // The dashpots' losses are sampled at half-step velocities, so both budgets close to O(dt):
  // under 1 % at t_c/50, and halving dt halves the residual (the trajectories differ between
  // the two runs, hence the band).
  CHECK(residuals[0] < 0.01);
  CHECK(drive_residuals[0] < 0.01);
  CHECK_THAT(residuals[1] / residuals[0], WithinAbs(0.5, 0.15));
  CHECK_THAT(drive_residuals[1] / drive_residuals[0], WithinAbs(0.5, 0.15));
}

TEST_CASE("Sphere–sphere forces conserve horizontal momentum") {
  const Slab<> slab = small_slab(12.0);
  Random random(4);
  SoftSphereStore<> store(200);
  store.positions() = lattice_placement(slab, 200, random);
  thermal_velocities(store.velocities(), 1e-3, random);
  const auto smooth = SmoothSpringDashpot<>::paper();
  // Smooth plates push along z only, so the x–y momentum is the pairs' alone.
  TimeSteppedEngine<SmoothFree> engine(
      {.geometry = slab, .particles = store, .collision = smooth});
  const Vec3<double> p0 = engine.particles().velocities().rowwise().sum();
  const double scale = engine.particles().velocities().cwiseAbs().sum();
  engine.run(5000);
  const Vec3<double> p = engine.particles().velocities().rowwise().sum();
  CHECK(std::abs(p.x() - p0.x()) < 1e-12 * scale);
  CHECK(std::abs(p.y() - p0.y()) < 1e-12 * scale);
}

TEST_CASE("Results do not depend on the thread count beyond rounding") {
  // Several threads renumber the spheres at every list rebuild and sum the forces in another
  // order; particles() shows them in the order given. 400 steps take the layer through
  // several rebuilds. Shares by speed move the bands' ends with the timing, which changes
  // only where the sums are split: the same bound holds.
  auto one = vibrated_layer(50.0, 1);
  one.run(400);
  REQUIRE(one.list_refreshes().rebuilds > 2);
  for (const auto& [threads, shares] :
       {std::pair{2, ThreadShares::equal}, std::pair{3, ThreadShares::equal},
        std::pair{2, ThreadShares::by_speed}, std::pair{3, ThreadShares::by_speed}}) {
    INFO("threads = " << threads << (shares == ThreadShares::by_speed ? ", by speed" : ""));
    auto many = vibrated_layer(50.0, threads, shares);
#if defined(_OPENMP)
    REQUIRE(many.threads() == threads);
    const std::vector<Index> owned = many.thread_spheres();
    REQUIRE(owned.size() == std::size_t(threads));
#else
    WARN("built without OpenMP: both runs use one thread");
#endif
    many.run(400);
    Index owned_total = 0;
    for (const Index count : many.thread_spheres()) {
      CHECK(count > 0);
      owned_total += count;
    }
    CHECK(owned_total == many.particles().size());
    CHECK(many.list_refreshes().rebuilds == one.list_refreshes().rebuilds);
    const double difference =
        (one.particles().positions() - many.particles().positions()).cwiseAbs().maxCoeff();
    CHECK(difference < 1e-9 * sigma);
    const double spin_difference =
        (one.particles().angular_velocities() - many.particles().angular_velocities())
            .cwiseAbs()
            .maxCoeff();
    CHECK(spin_difference < 1e-6 * one.particles().angular_velocities().cwiseAbs().maxCoeff());
    CHECK_THAT(many.energy_accounts().plate_work[0],
               WithinRel(one.energy_accounts().plate_work[0], 1e-9));
    CHECK_THAT(many.pair_elastic_energy(), WithinRel(one.pair_elastic_energy(), 1e-6));
  }
}

TEST_CASE("The energy map does not depend on the thread count beyond rounding") {
  // On several threads each feeds a copy of the map, added in after the run.
  struct Mapped : SoftSpherePolicies<> {
    using probe = PlateWorkMap<>;
  };
  const Slab<> slab = small_slab(16.0);
  const auto map_on = [&](int threads) {
    TimeSteppedEngine<Mapped> engine(
        {.geometry = slab,
         .particles = small_layer(),
         .collision = SpringDashpot<>::paper(),
         .options = {.threads = threads},
         .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
         .probe = PlateWorkMap<>(XYBins<>(slab.lx, slab.ly, 0.5 * sigma))});
    engine.run(600);
    return engine.probe();
  };
  const PlateWorkMap<> one = map_on(1);
  const PlateWorkMap<> two = map_on(2);
  REQUIRE(one.totals().work(0) > 0);
  double largest = 0;
  double difference = 0;
  for (Index bin = 0; bin < one.bins().count(); ++bin) {
    largest = std::max(largest, std::abs(one.power_per_area(bin)));
    difference = std::max(difference, std::abs(one.power_per_area(bin) - two.power_per_area(bin)));
  }
  CHECK(largest > 0);
  CHECK(difference < 1e-9 * largest);
  CHECK_THAT(two.totals().work(0), WithinRel(one.totals().work(0), 1e-9));
  CHECK(two.totals().elapsed() == one.totals().elapsed());
}

TEST_CASE("On several threads the engine shows the spheres in the order they were given") {
  const Slab<> slab = small_slab(16.0);
  const RoughSphereStore<> store = small_layer();
  const auto engine_on = [&](int threads) {
    return TimeSteppedEngine<Probed>(
        {.geometry = slab,
         .particles = store,
         .collision = SpringDashpot<>::paper(),
         .options = {.threads = threads},
         .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80)});
  };
  auto one = engine_on(1);
  auto two = engine_on(2);
  CHECK_NOTHROW(one.neighbor_list());
#if defined(_OPENMP)
  // Renumbered by cell inside, the same spheres outside.
  CHECK((two.particles().positions() == store.positions()));
  CHECK((two.particles().velocities() == store.velocities()));
  // The threads' lists together hold the one list's pairs.
  CHECK(two.listed_pairs() == one.listed_pairs());
  CHECK_THROWS_AS(two.neighbor_list(), RuntimeError);
#else
  WARN("built without OpenMP: one thread only");
#endif
}

TEST_CASE("Bad soft-sphere settings are refused by name") {
  RoughSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.875 * sigma;
  const auto law = SpringDashpot<>::paper();
  const auto refused = [&](TimeStepOptions<> options, const char* name) {
    try {
      TimeSteppedEngine<Free> engine(
          {.geometry = small_slab(), .particles = store, .collision = law, .options = options});
      FAIL("accepted a bad " << name);
    } catch (const ParameterError& error) {
      CHECK(error.parameter() == name);
    }
  };
  refused({.steps_per_contact = 1.0}, "steps_per_contact");
  refused({.skin = -0.1}, "skin");
  refused({.threads = 0}, "threads");
  refused({.thread_shares = ThreadShares(7)}, "thread_shares");
  // Velocity Verlet is unstable for dt >= 2/ω₀. A contact near critical damping lasts many
  // times 1/ω₀, so a few steps per contact overshoot the limit.
  auto sluggish = law;
  sluggish.sphere.damping = 0.999 * std::sqrt(2 * law.sphere.young);
  sluggish.plate.damping = 0.999 * 2 * std::sqrt(law.plate.young);
  try {
    TimeSteppedEngine<Free> engine({.geometry = small_slab(),
                                    .particles = store,
                                    .collision = sluggish,
                                    .options = {.steps_per_contact = 4.0}});
    FAIL("accepted a step above the stability limit");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "steps_per_contact");
    CHECK_THAT(std::string(error.what()), Catch::Contains("stability limit"));
  }
  store.positions()(2, 0) = 2 * sigma;  // above the lid
  CHECK_THROWS_AS(
      TimeSteppedEngine<Free>({.geometry = small_slab(), .particles = store, .collision = law}),
      ParameterError);
}

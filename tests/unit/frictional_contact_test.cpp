// The frictional spring-dashpot law and the contact history the engine keeps for it (its
// concepts: tests/static/concepts_test.cpp): the kernel against the law written out (spring,
// dashpot, Coulomb cap, LAMMPS's rescaling of ξ), the step limit's tangential bounds, the
// refusals, the history carried across list renewals pair by pair, and a restart that
// continues bit for bit with contacts open across the checkpoint and list rebuilds after it.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <utility>

#include "granlayer/checkpoint/checkpoint.hpp"
#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/engine/detail/soft_contact_history.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/neighbor/verlet_list.hpp"
#include "support/engine_state.hpp"
#include "support/refusal.hpp"
#include "support/scratch_files.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double sigma = 1.19063e-3;  // m, the paper's spheres

FrictionalSpringDashpot<> frictional(double mu = 0.5, double mu_wall = 0.5) {
  return FrictionalSpringDashpot<>::with_friction(SpringDashpot<>::paper(), mu, mu_wall);
}

}  // namespace

TEST_CASE("with_friction keeps the viscous law and adds LAMMPS's k_t = 2/7 Y") {
  const auto law = frictional(0.3, 0.2);
  const auto paper = SpringDashpot<>::paper();
  CHECK(law.sphere.young == paper.sphere.young);
  CHECK(law.plate_shear == paper.plate_shear);
  CHECK_THAT(law.tangential_stiffness, WithinRel(2.0 / 7.0 * paper.sphere.young, 1e-15));
  CHECK_THAT(law.plate_tangential_stiffness, WithinRel(2.0 / 7.0 * paper.plate.young, 1e-15));
  CHECK(law.friction == 0.3);
  CHECK(law.plate_friction == 0.2);
  CHECK(law.contact_time() == paper.contact_time());
}

TEST_CASE("The frictional pair kernel is spring, dashpot and shear, capped at mu |F_n|") {
  auto law = frictional(0.5);
  const double dt = 1e-6;
  const auto kernel = law.pair_kernel(sigma, dt);
  // Overlap 1e-3 σ along x; sliding along y, no spin.
  const double r = 0.999 * sigma;
  const double d[3] = {r, 0, 0};
  const double w[3] = {0, 0, 0};
  const double normal = law.sphere.young * (sigma - r);
  SECTION("below the cap: −k_t ξ − γ_s v_t, ξ moved on by v_t dt") {
    const double dv[3] = {0, 1e-4, 0};
    double xi[3] = {0, 2e-8, 0};
    ContactResult<double> out{};
    kernel.apply<true, true>(d, r * r, dv, w, xi, out);
    CHECK_THAT(xi[1], WithinRel(2e-8 + 1e-4 * dt, 1e-12));
    const double ft = -law.tangential_stiffness * xi[1] - law.shear * 1e-4;
    REQUIRE(std::abs(ft) < 0.5 * normal);
    CHECK_THAT(out.force[0], WithinRel(normal, 1e-12));
    CHECK_THAT(out.force[1], WithinRel(ft, 1e-12));
    // α = −(m/I)(r/2) n × F_t, I/m = σ²/10.
    CHECK_THAT(out.spin_up[2], WithinRel(-10 / (sigma * sigma) * r / 2 * ft, 1e-12));
    CHECK_THAT(out.dissipated_tangential, WithinRel(-ft * 1e-4, 1e-12));
  }
  SECTION("above the cap: the force at the cap, ξ set to give it (LAMMPS's rescaling)") {
    const double dv[3] = {0, 0.05, 0};
    double xi[3] = {0, 1e-5, 0};
    ContactResult<double> out{};
    kernel.apply<true, false>(d, r * r, dv, w, xi, out);
    CHECK_THAT(std::abs(out.force[1]), WithinRel(0.5 * normal, 1e-12));
    CHECK(out.force[1] < 0);
    CHECK_THAT(-law.tangential_stiffness * xi[1] - law.shear * 0.05,
               WithinRel(out.force[1], 1e-9));
  }
  SECTION("ξ is kept in the tangent plane") {
    const double dv[3] = {0, 0, 0};
    double xi[3] = {1e-7, 1e-7, 0};
    ContactResult<double> out{};
    kernel.apply<true, false>(d, r * r, dv, w, xi, out);
    CHECK_THAT(xi[0], WithinAbs(0.0, 1e-7 * 1e-15));  // n is d/r to rounding
    CHECK(xi[1] == 1e-7);
  }
  SECTION("a pass of dt = 0 leaves ξ as it is below the cap") {
    const auto still = law.pair_kernel(sigma, 0.0);
    const double dv[3] = {0.3e-4, 1e-4, 0};
    double xi[3] = {1e-8, 2e-8, 0};
    ContactResult<double> out{};
    still.apply<true, false>(d, r * r, dv, w, xi, out);
    CHECK(xi[0] == 1e-8);
    CHECK(xi[1] == 2e-8);
  }
}

TEST_CASE("The frictional plate kernel caps at mu_w |F_n| and turns the sphere") {
  const auto law = frictional(0.5, 0.25);
  const auto kernel = law.plate_kernel(sigma, 1e-6);
  const double overlap = 1e-6;
  const double v[3] = {0.1, 0, 0};
  const double w[3] = {0, 0, 0};
  double xi[2] = {0, 0};
  ContactResult<double> out{};
  kernel.apply<true, true>(1.0, overlap, v, w, 0.0, xi, out);
  const double normal = law.plate.young * overlap;
  CHECK_THAT(out.force[2], WithinRel(normal, 1e-12));
  CHECK_THAT(out.force[0], WithinRel(-0.25 * normal, 1e-12));
  CHECK(out.force[1] == 0);
  // −(5/σ) n × F_t: a sphere pushed back at its bottom spins forward about y.
  CHECK_THAT(out.spin_up[1], WithinRel(5 / sigma * 0.25 * normal, 1e-12));
}

TEST_CASE("The frictional step limit includes the tangential oscillation, 7 k_t with spin") {
  auto law = frictional();
  law.tangential_stiffness = 1e9;  // far stiffer than the normal spring
  const StepLimit<double> spinning = law.step_limit(true);
  const double lambda = 7 * law.shear;
  CHECK_THAT(spinning.dt, WithinRel(4 / (lambda + std::sqrt(lambda * lambda + 28e9)), 1e-12));
  CHECK(std::string(spinning.bound).find("tangential spring between spheres") != std::string::npos);
  const double still = 2 * law.shear;
  CHECK_THAT(law.step_limit(false).dt,
             WithinRel(4 / (still + std::sqrt(still * still + 8e9)), 1e-12));
  law.tangential_stiffness = 0;
  law.plate_tangential_stiffness = 0;
  // Without springs the bounds are SpringDashpot's.
  CHECK_THAT(law.step_limit(true).dt, WithinRel(SpringDashpot<>::paper().step_limit(true).dt, 1e-12));
  // LAMMPS's k_t = 2/7 Y puts the tangential mode at the normal one's frequency, 7 k_t = 2Y,
  // and its damping 7 γ_s above the normal 2 γ_n: the paper's contacts with friction are
  // limited by the tangential spring.
  const auto usual = frictional();
  const double usual_lambda = 7 * usual.shear;
  CHECK_THAT(usual.step_limit(true).dt,
             WithinRel(4 / (usual_lambda + std::sqrt(usual_lambda * usual_lambda +
                                                     8 * usual.sphere.young)),
                       1e-12));
}

TEST_CASE("Frictional parameters out of range are refused by name") {
  using granlayer::testing::check_refused_naming;
  const auto with = [](auto change) {
    auto law = frictional();
    change(law);
    return law;
  };
  check_refused_naming([&] { with([](auto& l) { l.friction = -0.1; }).validate(); }, "mu");
  check_refused_naming([&] { with([](auto& l) { l.plate_friction = NAN; }).validate(); }, "mu_wall");
  check_refused_naming([&] { with([](auto& l) { l.tangential_stiffness = -1; }).validate(); }, "tangential_stiffness");
  check_refused_naming([&] {
    with([](auto& l) { l.plate_tangential_stiffness = INFINITY; }).validate();
  }, "wall_tangential_stiffness");
  check_refused_naming([&] { with([](auto& l) { l.shear = -1; }).validate(); }, "gamma_s");
  CHECK_NOTHROW(with([](auto& l) {
                  l.friction = 0;
                  l.tangential_stiffness = 0;
                }).validate());
}

namespace {

struct Frictional : SoftSpherePolicies<> {
  using collision = FrictionalSpringDashpot<>;
};

const Slab<> slab{.lx = 12 * sigma, .ly = 12 * sigma, .height = 1.75 * sigma, .diameter = sigma};

// 130 rough spheres (ρ = 0.52) on the paper's vibrated plates with gravity: contacts with
// each other and with both plates.
TimeSteppedEngine<Frictional> vibrated_frictional(TimeStepOptions<> options = {}) {
  Random random(8);
  RoughSphereStore<> store(130);
  store.positions() = lattice_placement(slab, 130, random);
  thermal_velocities(store.velocities(), 1e-3, random);
  return TimeSteppedEngine<Frictional>(
      {.geometry = slab,
       .particles = store,
       .collision = frictional(0.4, 0.3),
       .options = options,
       .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80)});
}

}  // namespace

TEST_CASE("A frictional law on several threads is refused by name") {
  granlayer::testing::check_refused_naming([] { (void)vibrated_frictional({.threads = 2}); },
                                           "threads");
}

TEST_CASE("A renewed list hands each pair's history to the same pair") {
  Random random(3);
  Matrix3X<double> r = lattice_placement(slab, 150, random);
  VerletList<double> list(slab, sigma, 0.3 * sigma);
  list.rebuild(r);
  detail::ContactHistory<double> history;
  history.size_plates(150);
  history.carry_to(list, 150);
  history.begin_pass();
  // Every third pair in contact, with ξ a function of the pair, oriented from the first
  // sphere listed to the second.
  std::map<std::pair<Index, Index>, Vec3<double>> given;
  for (Index k = 0; k < list.pair_count(); k += 3) {
    const Index i = list.firsts()[std::size_t(k)];
    const Index j = list.seconds()[std::size_t(k)];
    double* xi = history.pair(std::size_t(k));
    const Vec3<double> value(double(i) + 0.25, double(j) + 0.5, 0.75);
    for (int c = 0; c < 3; ++c) xi[c] = value[c];
    given[{i, j}] = value;
  }
  REQUIRE(history.pair_contacts() == Index(given.size()));
  // The spheres moved a little, listed with another skin: other cells, so the pairs come in
  // another order, some of them the other way round.
  r.row(0).array() += 0.01 * sigma;
  VerletList<double> other(slab, sigma, 0.55 * sigma);
  other.rebuild(r);
  history.stash(list);
  history.carry_to(other, 150);
  CHECK(history.pair_contacts() == Index(given.size()));
  Index same_way = 0;
  Index other_way = 0;
  for (Index k = 0; k < other.pair_count(); ++k) {
    const Index i = other.firsts()[std::size_t(k)];
    const Index j = other.seconds()[std::size_t(k)];
    const Vec3<double> xi = history.pair_displacement(std::size_t(k));
    if (const auto same = given.find({i, j}); same != given.end()) {
      CHECK(xi == same->second);
      ++same_way;
    } else if (const auto swapped = given.find({j, i}); swapped != given.end()) {
      CHECK(xi == -swapped->second);
      ++other_way;
    } else {
      CHECK(xi == Vec3<double>::Zero());
    }
  }
  CHECK(same_way + other_way == Index(given.size()));
  // A contact not touched by the next pass has opened: its ξ starts again from zero.
  history.begin_pass();
  history.begin_pass();
  const double* reopened = history.pair(0);
  CHECK(reopened[0] == 0);
  CHECK(reopened[2] == 0);
  INFO("pairs listed the other way round after the renewal: " << other_way);
}

namespace {

void check_restart_is_exact(TimeSteppedEngine<Frictional> straight, const std::string& name) {
  constexpr Index half = 1500;
  TimeSteppedEngine<Frictional> interrupted = straight;
  straight.run(half);
  straight.run(half);
  interrupted.run(half);
  // Contacts open across the checkpoint, and list renewals after it.
  REQUIRE(interrupted.contact_history().pair_contacts() > 0);
  const Index rebuilds_at_save = interrupted.list_refreshes().rebuilds;
  const Index refilters_at_save = interrupted.list_refreshes().near_refreshes;
  const auto file = granlayer::testing::scratch_file("friction_" + name);
  save_checkpoint(file, interrupted);
  auto resumed = load_checkpoint<TimeSteppedEngine<Frictional>>(file);
  REQUIRE(granlayer::testing::same_state(resumed, interrupted));
  resumed.run(half);
  CHECK(resumed.list_refreshes().rebuilds > rebuilds_at_save);
  CHECK(resumed.list_refreshes().near_refreshes + resumed.list_refreshes().rebuilds >
        refilters_at_save + rebuilds_at_save + 1);
  CHECK((resumed.positions() == straight.positions()));
  CHECK((resumed.particles().angular_velocities() == straight.particles().angular_velocities()));
  CHECK(granlayer::testing::same_state(resumed, straight));
  std::filesystem::remove(file);
}

}  // namespace

TEST_CASE("A restarted frictional run continues bit for bit, contact history included",
          "[checkpoint]") {
  SECTION("with the near list") { check_restart_is_exact(vibrated_frictional(), "near"); }
  SECTION("without it, a small skin") {
    check_restart_is_exact(vibrated_frictional({.skin = 0.1, .near_margin = 0}), "outer");
  }
}

TEST_CASE("The history does not depend on how often the lists are renewed") {
  // The same run with the near list refiltered often and with a wide skin rebuilt seldom: the
  // contacts see the same forces as long as each renewal carries every ξ (a dropped one would
  // change the tangential forces by k_t ξ, about μ g, at once).
  auto often = vibrated_frictional({.skin = 0.1, .near_margin = 0.02});
  auto seldom = vibrated_frictional({.skin = 1.0, .near_margin = 0});
  often.run(400);
  seldom.run(400);
  REQUIRE(often.list_refreshes().rebuilds + often.list_refreshes().near_refreshes > 5);
  // Sums in another order differ by rounding, which the collisions amplify; 400 steps (6 ms)
  // leave it far below what one lost ξ would make, a change of μ g dt² per step ~ 1e-10 m.
  CHECK((often.positions() - seldom.positions()).cwiseAbs().maxCoeff() < 1e-13);
}

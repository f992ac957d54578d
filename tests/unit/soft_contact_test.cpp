// The spring-dashpot contact law and its exact solution (restitution, contact time and the
// inverse), checked against the closed forms redone here and against the paper's numbers.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/error.hpp"

using namespace granlayer;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinAbs;

static_assert(ContactForceModel<SpringDashpot<double>>);
static_assert(ContactForceModel<SmoothSpringDashpot<float>>);
static_assert(SpringDashpot<>::has_shear && !SmoothSpringDashpot<>::has_shear);

TEST_CASE("Paper contacts give the restitution and contact times of the reading notes") {
  const auto law = SpringDashpot<>::paper();
  // Two spheres: δ'' + 2γδ' + 2Yδ = 0, so t_c = π/√(2Y − γ²) and e = exp(−γ t_c).
  const double tc_pair = std::numbers::pi / std::sqrt(2e7 - 200.0 * 200.0);
  CHECK_THAT(contact_time(law.sphere, ContactPartner::sphere), WithinRel(tc_pair, 1e-14));
  CHECK_THAT(restitution(law.sphere, ContactPartner::sphere),
             WithinRel(std::exp(-200.0 * tc_pair), 1e-14));
  // Plate: δ'' + γδ' + Yδ = 0, so t_c = π/√(Y − γ²/4) and e = exp(−γ t_c / 2).
  const double tc_plate = std::numbers::pi / std::sqrt(1e7 - 100.0 * 100.0);
  CHECK_THAT(contact_time(law.plate, ContactPartner::plate), WithinRel(tc_plate, 1e-14));
  // The numbers NOTES.md quotes, to the digits it quotes.
  CHECK_THAT(tc_pair, WithinAbs(0.7032e-3, 0.00005e-3));
  CHECK_THAT(restitution(law.sphere, ContactPartner::sphere), WithinAbs(0.8688, 0.00005));
  CHECK_THAT(tc_plate, WithinAbs(0.994e-3, 0.0005e-3));
  CHECK_THAT(restitution(law.plate, ContactPartner::plate), WithinAbs(0.905, 0.0005));
  CHECK_THAT(law.contact_time(), WithinRel(tc_pair, 1e-14));
}

TEST_CASE("Stiffness and damping from restitution invert the closed forms") {
  for (const ContactPartner partner : {ContactPartner::sphere, ContactPartner::plate}) {
    for (const double e : {0.1, 0.5, 0.869, 0.99, 1.0}) {
      for (const double tc : {1e-5, 7e-4, 0.3}) {
        const NormalContact<double> law = contact_from_restitution(e, tc, partner);
        CHECK_THAT(restitution(law, partner), WithinRel(e, 1e-12));
        CHECK_THAT(contact_time(law, partner), WithinRel(tc, 1e-12));
      }
    }
  }
}

TEST_CASE("Contact parameters out of range are refused by name") {
  CHECK_THROWS_AS(contact_from_restitution(0.0, 1e-3, ContactPartner::sphere), ParameterError);
  CHECK_THROWS_AS(contact_from_restitution(1.2, 1e-3, ContactPartner::sphere), ParameterError);
  CHECK_THROWS_AS(contact_from_restitution(0.9, -1.0, ContactPartner::sphere), ParameterError);
  auto law = SpringDashpot<>::paper();
  law.sphere.damping = 2 * std::sqrt(law.sphere.young / 2) * 1.01;  // overdamped pair
  try {
    law.validate();
    FAIL("an overdamped pair contact was accepted");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "gamma_n");
    CHECK_THAT(std::string(error.what()), Catch::Contains("overdamps"));
  }
  law = SpringDashpot<>::paper();
  law.plate_shear = -1;
  try {
    law.validate();
    FAIL("a negative wall shear damping was accepted");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "wall_gamma_s");
  }
  SpringDashpot<> unset{};
  CHECK_THROWS_AS(unset.validate(), ParameterError);
}

// The kernels the engine runs, against the direct form of the law written out here: with
// n = d/r, the contact point's velocity v_c = dv − (σ/2) w × n, v_n = v_c·n and v_t = v_c − v_n n,
// F = (Y δ − γ_n v_n) n − γ_s v_t and α = −(5/σ) n × F_t (I = mσ²/10, torque (σ/2)(−n) × F_t).
TEST_CASE("The pair kernel is the spring-dashpot law with shear") {
  const auto law = SpringDashpot<>::paper();
  const double sigma = 1.19063e-3;
  const Vec3<double> d = Vec3<double>(0.3, -0.5, 0.81).normalized() * (sigma * (1 - 2e-3));
  const Vec3<double> dv(0.02, -0.1, -0.05);
  const Vec3<double> w(30.0, -12.0, 55.0);  // ω_i + ω_j
  const double r = d.norm();
  const Vec3<double> n = d / r;
  const Vec3<double> vc = dv - sigma / 2 * w.cross(n);
  const double vn = vc.dot(n);
  const Vec3<double> vt = vc - vn * n;
  const Vec3<double> force = (1e7 * (sigma - r) - 200 * vn) * n - 200 * vt;
  const Vec3<double> spin_up = -5 / sigma * n.cross(-200 * vt);

  ContactResult<double> out{};
  law.pair_kernel(sigma).apply<true, true>(d.data(), d.squaredNorm(), dv.data(), w.data(), out);
  for (int c = 0; c < 3; ++c) {
    CHECK_THAT(out.force[c], WithinAbs(force[c], 1e-12 * force.norm()));
    CHECK_THAT(out.spin_up[c], WithinAbs(spin_up[c], 1e-12 * spin_up.norm()));
  }
  CHECK_THAT(out.dissipated_normal, WithinRel(200 * vn * vn, 1e-12));
  CHECK_THAT(out.dissipated_tangential, WithinRel(200 * vt.squaredNorm(), 1e-12));

  // The smooth law is the normal part alone.
  const SmoothSpringDashpot<> smooth = SmoothSpringDashpot<>::paper();
  ContactResult<double> normal_only{};
  smooth.pair_kernel(sigma).apply<false, true>(d.data(), d.squaredNorm(), dv.data(), nullptr,
                                               normal_only);
  const Vec3<double> expected = (1e7 * (sigma - r) - 200 * dv.dot(n)) * n;
  for (int c = 0; c < 3; ++c) {
    CHECK_THAT(normal_only.force[c], WithinAbs(expected[c], 1e-12 * expected.norm()));
  }
}

TEST_CASE("The plate kernel splits into the normal spring-dashpot and the shear") {
  const auto law = SpringDashpot<>::paper();
  const double sigma = 1e-3;
  const Vec3<double> v(0.3, -0.2, -0.5);  // approaching the bottom plate (normal +z)
  const Vec3<double> w(0.0, 0.0, 0.0);
  ContactResult<double> f{};
  law.plate_kernel(sigma).apply<true, true>(1.0, 1e-6, v.data(), w.data(), 0.0, f);
  CHECK_THAT(f.force[2], WithinRel(1e7 * 1e-6 + 200 * 0.5, 1e-14));
  CHECK_THAT(f.force[0], WithinRel(-200 * 0.3, 1e-14));
  CHECK_THAT(f.force[1], WithinRel(200 * 0.2, 1e-14));
  CHECK_THAT(f.dissipated_normal, WithinRel(200 * 0.25, 1e-14));
  // A moving plate: the law sees the velocity relative to it.
  ContactResult<double> moving{};
  law.plate_kernel(sigma).apply<true, false>(1.0, 1e-6, v.data(), w.data(), -0.5, moving);
  CHECK_THAT(moving.force[2], WithinRel(1e7 * 1e-6, 1e-14));
  ContactResult<double> smooth{};
  SmoothSpringDashpot<>::paper().plate_kernel(sigma).apply<false, false>(1.0, 1e-6, v.data(),
                                                                         nullptr, 0.0, smooth);
  CHECK(smooth.force[0] == 0.0);
  CHECK(smooth.force[1] == 0.0);
  CHECK_THAT(smooth.force[2], WithinRel(f.force[2], 1e-14));
  CHECK_THAT(law.pair_energy(1e-6), WithinRel(0.5 * 1e7 * 1e-12, 1e-14));
  CHECK_THAT(law.plate_energy(2e-6), WithinRel(0.5 * 1e7 * 4e-12, 1e-14));
}

TEST_CASE("The step limit is the tightest of the law's four bounds") {
  const auto law = SpringDashpot<>::paper();
  // The paper's law: the pair's oscillation bound 4/(2γ_n + √((2γ_n)² + 8Y)) ≈ 4.3e-4 s is
  // tighter than the slip between spinning spheres, 2/(7γ_s) ≈ 1.4e-3 s.
  const double oscillation = 4 / (400 + std::sqrt(400.0 * 400.0 + 8e7));
  const double slip = 2 / (7 * 200.0);
  const StepLimit<double> limit = law.step_limit(true);
  CHECK_THAT(limit.dt, WithinRel(std::min(oscillation, slip), 1e-14));
  CHECK_THAT(SmoothSpringDashpot<>::paper().step_limit(false).dt, WithinRel(oscillation, 1e-14));
  auto slippery = law;
  slippery.shear = 1e5;  // the slip bound 2/(7e5) now sets the limit
  CHECK_THAT(slippery.step_limit(true).dt, WithinRel(2 / 7e5, 1e-14));
  CHECK_THAT(std::string(slippery.step_limit(true).bound), Catch::Contains("7 gamma_s"));
  CHECK_THAT(slippery.step_limit(false).dt, WithinRel(2 / 2e5, 1e-14));
}

TEST_CASE("The paper's smooth contacts are its rough ones without the shear") {
  // NOTES.md: Y = Y_w = 1e7 s⁻², γ_n = γ_nw = 200 s⁻¹.
  constexpr SmoothSpringDashpot<> smooth = SmoothSpringDashpot<>::paper();
  CHECK(smooth.sphere.young == 1e7);
  CHECK(smooth.sphere.damping == 200);
  CHECK(smooth.plate.young == 1e7);
  CHECK(smooth.plate.damping == 200);
  CHECK(smooth.contact_time() == SpringDashpot<>::paper().contact_time());
}

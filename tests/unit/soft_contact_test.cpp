// The spring-dashpot contact law and its exact solution (restitution, contact time and the
// inverse), checked against the closed forms redone here and against the paper's numbers.
#include <catch2/catch.hpp>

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

TEST_CASE("The contact force splits into the normal spring-dashpot and the shear") {
  const auto law = SpringDashpot<>::paper();
  const Vec3<double> n(0, 0, 1);
  const Vec3<double> v(0.3, -0.2, -0.5);  // contact-point velocity, approaching along −n
  const ContactForce<double> f = law.pair_force(1e-6, n, v);
  CHECK_THAT(f.normal.z(), WithinRel(1e7 * 1e-6 + 200 * 0.5, 1e-14));
  CHECK_THAT(f.tangential.x(), WithinRel(-200 * 0.3, 1e-14));
  CHECK_THAT(f.tangential.y(), WithinRel(200 * 0.2, 1e-14));
  CHECK(f.tangential.z() == 0.0);
  const ContactForce<double> smooth =
      SmoothSpringDashpot<>{.sphere = law.sphere, .plate = law.plate}.wall_force(1e-6, n, v);
  CHECK(smooth.tangential.isZero());
  CHECK_THAT(smooth.normal.z(), WithinRel(f.normal.z(), 1e-14));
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

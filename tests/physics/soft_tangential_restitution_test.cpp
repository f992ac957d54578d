// The tangential restitution of the soft contacts' viscous shear, measured by colliding soft
// spheres obliquely, against collision/restitution.hpp's closed form β = −exp(−c(1 + 1/q)
// γ_s t_c) (c = 2 for a pair, 1 at a plate; q = 2/5): the rough hard-sphere rule that stands
// for the paper's soft contacts (docs/rough.md, docs/crosscheck.md). The slip of the contact
// point is read as the spheres separate.
#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Geometry>

#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "support/soft_scenes.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::WithinAbs;

namespace {

constexpr double sigma = 1.19063e-3;

Slab<> small_slab() {
  return {.lx = 8 * sigma, .ly = 8 * sigma, .height = 1.75 * sigma, .diameter = sigma};
}

// Two spheres touching along x approach at `speed` with a tangential speed a tenth of it along
// y and no spin; returns the contact point's tangential velocity after over before (−β).
double pair_slip_ratio(double steps_per_contact, double speed) {
  const double slip = 0.1 * speed;
  RoughSphereStore<> store(2);
  const double z = 0.875 * sigma;
  store.positions().col(0) << 3.5 * sigma, 4 * sigma, z;
  store.positions().col(1) << 4.5 * sigma, 4 * sigma, z;
  store.velocities().col(0) << speed / 2, slip / 2, 0;
  store.velocities().col(1) << -speed / 2, -slip / 2, 0;
  TimeSteppedEngine<Free> engine({.geometry = small_slab(),
                                  .particles = store,
                                  .collision = SpringDashpot<>::paper(),
                                  .options = {.steps_per_contact = steps_per_contact}});
  for (int step = 0; step < 100000; ++step) {
    engine.step();
    const auto& r = engine.particles().positions();
    const Vec3<double> d = (r.col(0) - r.col(1)).eval();
    if (d.norm() > sigma) {
      const Vec3<double> n = d.normalized();
      const auto& v = engine.particles().velocities();
      const auto& w = engine.particles().angular_velocities();
      const Vec3<double> g =
          (v.col(0) - v.col(1) - 0.5 * sigma * (w.col(0) + w.col(1)).cross(n)).eval();
      return (g - g.dot(n) * n).norm() * (g.y() > 0 ? 1 : -1) / slip;
    }
  }
  FAIL("the pair never separated");
  return 0;
}

// A sphere touching the bottom plate moves into it at 0.1 m/s, sliding at 0.01 m/s along x.
double plate_slip_ratio(double steps_per_contact) {
  RoughSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma;
  store.velocities().col(0) << 0.01, 0, -0.1;
  TimeSteppedEngine<Free> engine({.geometry = small_slab(),
                                  .particles = store,
                                  .collision = SpringDashpot<>::paper(),
                                  .options = {.steps_per_contact = steps_per_contact}});
  for (int step = 0; step < 100000; ++step) {
    engine.step();
    if (engine.particles().positions()(2, 0) > 0.5 * sigma) {
      const double slip = engine.particles().velocities()(0, 0) -
                          0.5 * sigma * engine.particles().angular_velocities()(1, 0);
      return slip / 0.01;
    }
  }
  FAIL("the sphere never left the plate");
  return 0;
}

}  // namespace

TEST_CASE("the soft contacts' shear restitutes the slip as a rough hard rule with beta",
          "[soft][rough][physics]") {
  const auto law = SpringDashpot<>::paper();
  const double beta = tangential_restitution(law.sphere, law.shear, ContactPartner::sphere);
  const double beta_wall =
      tangential_restitution(law.plate, law.plate_shear, ContactPartner::plate);
  CHECK_THAT(beta, WithinAbs(-0.3737, 1e-4));  // exp(−7 × 200 s⁻¹ × 0.7026 ms)
  CHECK_THAT(beta_wall, WithinAbs(-0.4987, 1e-4));
  // Between spheres the closed form is the limit of shallow contacts: during a contact the
  // normal turns with the pair, and the tangent it defines with it, which changes the slip by
  // a fraction of order the deepest overlap over σ, proportional to the impact speed (2.7 % at
  // 0.2 m/s, where the overlap reaches 4 % of σ). So the deviation must halve with the speed,
  // and its linear extrapolation to zero speed must land on the closed form, to within the
  // time step's error: the contact ends inside a step, which the slip feels as up to one
  // step's decay, 7 γ_s dt |β| (the same at every speed: the contact's dynamics are linear).
  const double k = 400;
  const double dt = contact_time(law.sphere, ContactPartner::sphere) / k;
  const double fast = pair_slip_ratio(k, 0.2), middle = pair_slip_ratio(k, 0.1),
               slow = pair_slip_ratio(k, 0.05);
  CAPTURE(fast, middle, slow);
  CHECK_THAT((middle + beta) / (fast + beta), WithinAbs(0.5, 0.02));
  CHECK_THAT((slow + beta) / (middle + beta), WithinAbs(0.5, 0.02));
  CHECK_THAT(2 * slow - middle, WithinAbs(-beta, 7 * law.shear * dt * -beta));
  // At a plate the normal stays put: the closed form holds at any speed, to one step's decay
  // of the slip, 3.5 γ_sw dt |β_w| (dt is the pair's: the plate contact lasts 567 steps).
  const double plate = plate_slip_ratio(k);
  CHECK_THAT(plate, WithinAbs(-beta_wall, 3.5 * law.plate_shear * dt * -beta_wall));
}

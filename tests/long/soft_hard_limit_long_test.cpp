// The vibrated layer run by both engines (ctest label "long", a few minutes): soft spheres
// approach the hard-sphere engine's result as their contacts get shorter at fixed restitution,
// smooth spheres against smooth hard ones, and rough spheres (the paper's shear) against rough
// hard ones whose tangential restitutions are the soft contacts' (tangential_restitution()).
// docs/crosscheck.md has the full comparison (scripts/crosscheck).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/temperature.hpp"

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;
constexpr double frequency = 60, gamma_accel = 3, g = 9.80;
constexpr double settle = 0.5, window = 1.0;  // s: 30 and 60 periods
constexpr Index spheres = 500;                  // in 22σ × 22σ: the paper's filling
constexpr int seeds = 3;

Slab<> layer() {
  return {.lx = 22 * sigma, .ly = 22 * sigma, .height = 1.75 * sigma, .diameter = sigma};
}
VibratedPlates<> plates() { return VibratedPlates<>::from_acceleration(gamma_accel, frequency, g); }

struct Smooth : SoftSpherePolicies<> {
  using store = SoftSphereStore<>;
  using collision = SmoothSpringDashpot<>;
  using probe = PlateWorkTotals<>;
};
struct Rough : SoftSpherePolicies<> {
  using probe = PlateWorkTotals<>;
};
struct Hard : HardSpherePolicies {
  using plates = VibratedPlates<double>;
  using body_force = Gravity<double>;
  using probe = PlateWorkTotals<double>;
};
struct RoughHard : Hard {
  using collision = RoughHardSphereCollision<double>;
};

// What a run measures: the horizontal temperature (m²/s², time average of snapshots ten times
// a period) and the plates' power into the layer (W/kg).
struct Reading {
  double temperature = 0, power = 0;
};

struct Start {
  Matrix3X<double> r, v;
};
Start start(int seed) {
  Random random{std::uint64_t(seed)};
  Start s{lattice_placement(layer(), spheres, random), Matrix3X<double>(3, spheres)};
  thermal_velocities(s.v, 1e-4, random);
  return s;
}

// The paper's contacts (without shear: Smooth), with each contact `shorter` times shorter at
// the same restitutions (Y × shorter², every γ × shorter).
template <class Policies = Smooth>
Reading soft_run(int seed, double shorter) {
  using Law = typename Policies::collision;
  Law contacts = Law::paper();
  for (NormalContact<>* c : {&contacts.sphere, &contacts.plate}) {
    c->young *= shorter * shorter;
    c->damping *= shorter;
  }
  if constexpr (Law::has_shear) {
    contacts.shear *= shorter;
    contacts.plate_shear *= shorter;
  }
  const Start s = start(seed);
  typename Policies::store store(spheres);
  store.positions() = s.r;
  store.velocities() = s.v;
  TimeSteppedEngine<Policies> engine({.geometry = layer(),
                                    .particles = store,
                                    .collision = contacts,
                                    .plates = plates(),
                                    .body_force = Gravity<>{.acceleration = g}});
  engine.run_for(settle);
  engine.start_measurement();
  const Index chunk = engine.steps_for(1 / (10 * frequency));
  double sum = 0;
  int samples = 0;
  for (; samples < int(std::lround(window * 10 * frequency)); ++samples) {
    engine.run(chunk);
    sum += granular_temperature(engine.particles().velocities()).horizontal;
  }
  return {sum / samples, double(engine.probe().power())};
}

// Hard spheres with the paper contacts' binary restitutions, in SI units: smooth (Hard), or
// rough (RoughHard) with the tangential restitutions of the contacts' shear.
template <class Policies = Hard>
Reading hard_run(int seed) {
  const SpringDashpot<> paper = SpringDashpot<>::paper();
  const Start s = start(seed);
  typename Policies::collision rule;
  rule.restitution = restitution(paper.sphere, ContactPartner::sphere);
  rule.wall_restitution = restitution(paper.plate, ContactPartner::plate);
  if constexpr (requires { rule.tangential_restitution; }) {
    rule.tangential_restitution =
        tangential_restitution(paper.sphere, paper.shear, ContactPartner::sphere);
    rule.wall_tangential_restitution =
        tangential_restitution(paper.plate, paper.plate_shear, ContactPartner::plate);
  }
  EventDrivenEngine<Slab<>, Policies> engine(
      {.geometry = layer(),
       .positions = s.r,
       .velocities = s.v,
       .collision = rule,
       .options = {.tc_duration = 1e-6},
       .plates = plates(),
       .body_force = Gravity<>{.acceleration = g},
       .seed = std::uint64_t(seed)});
  engine.run_until(settle);
  engine.start_measurement();
  double sum = 0;
  int samples = 0;
  for (; samples < int(std::lround(window * 10 * frequency)); ++samples) {
    engine.run_until(settle + (samples + 1) / (10 * frequency));
    sum += granular_temperature(engine.velocities()).horizontal;
  }
  CHECK(engine.largest_overlap() < 1e-9 * sigma);
  return {sum / samples, engine.probe().power()};
}

struct MeanError {
  double mean = 0, error = 0;
};
MeanError over_seeds(const std::vector<double>& x) {
  double m = 0;
  for (const double v : x) m += v;
  m /= double(x.size());
  double var = 0;
  for (const double v : x) var += (v - m) * (v - m);
  var /= double(x.size() - 1);
  return {m, std::sqrt(var / double(x.size()))};
}

// The soft runs at the paper's stiffness must differ from the hard ones by more than 4
// standard errors, and the stiff ones by less than a third of that (or be within 4 standard
// errors of them).
void check_approach(const char* what, const std::vector<double>& soft,
                    const std::vector<double>& stiff, const std::vector<double>& hard) {
  const MeanError s = over_seeds(soft), k = over_seeds(stiff), h = over_seeds(hard);
  const double far = std::abs(s.mean - h.mean), near = std::abs(k.mean - h.mean);
  const double far_error = std::hypot(s.error, h.error), near_error = std::hypot(k.error, h.error);
  INFO(what << ": soft " << s.mean << " ± " << s.error << ", stiff " << k.mean << " ± "
            << k.error << ", hard " << h.mean << " ± " << h.error);
  CHECK(far > 4 * far_error);
  CHECK((near < far / 3 || near < 4 * near_error));
}

// Three seeds of the paper-stiffness soft layer, the ten times stiffer one and the hard one.
template <class Soft, class HardPolicies>
void compare_engines() {
  std::vector<double> t_paper, t_stiff, t_hard, p_paper, p_stiff, p_hard;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Reading a = soft_run<Soft>(seed, 1), b = soft_run<Soft>(seed, 10),
                  c = hard_run<HardPolicies>(seed);
    t_paper.push_back(a.temperature);
    t_stiff.push_back(b.temperature);
    t_hard.push_back(c.temperature);
    p_paper.push_back(a.power);
    p_stiff.push_back(b.power);
    p_hard.push_back(c.power);
  }
  check_approach("horizontal temperature", t_paper, t_stiff, t_hard);
  check_approach("plates' power", p_paper, p_stiff, p_hard);
}

}  // namespace

TEST_CASE("soft spheres approach the hard-sphere engine as their contacts shorten",
          "[long][vibrated][crosscheck]") {
  // Collisions that last t_c out of a free time τ ≈ 1 ms change the layer by a fraction of
  // order t_c / τ, so the difference to the hard run should fall about tenfold from t_c = 0.70
  // to 0.070 ms. The test asks for a factor of 3 at least, in the horizontal temperature and
  // in the plates' power, with each difference known to its seed scatter.
  compare_engines<Smooth, Hard>();
}

TEST_CASE("rough soft spheres approach rough hard spheres as their contacts shorten",
          "[long][vibrated][crosscheck][rough]") {
  // The same with the paper's shear (γ_s scaled with γ_n, so β stays −0.374 between spheres
  // and −0.499 at the plates) against rough hard spheres of those β: the viscous shear acts
  // for the contact's duration, the rough rule at once.
  compare_engines<Rough, RoughHard>();
}

// The vibrated layer run by both engines (ctest label "long", about a minute): soft spheres
// approach the hard-sphere engine's result as their contacts get shorter at fixed restitution.
// docs/crosscheck.md has the full comparison (scripts/crosscheck).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/collision/restitution.hpp"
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
struct Hard : HardSpherePolicies {
  using plates = VibratedPlates<double>;
  using body_force = Gravity<double>;
  using probe = PlateWorkTotals<double>;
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

// The paper's contacts without shear, with each contact `shorter` times shorter at the same
// restitution (Y × shorter², γ × shorter).
Reading soft_run(int seed, double shorter) {
  SmoothSpringDashpot<> contacts = SmoothSpringDashpot<>::paper();
  for (NormalContact<>* c : {&contacts.sphere, &contacts.plate}) {
    c->young *= shorter * shorter;
    c->damping *= shorter;
  }
  const Start s = start(seed);
  SoftSphereStore<> store(spheres);
  store.positions() = s.r;
  store.velocities() = s.v;
  TimeSteppedEngine<Smooth> engine({.geometry = layer(),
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

// Smooth hard spheres with the paper contacts' binary restitutions, in SI units.
Reading hard_run(int seed) {
  const SpringDashpot<> paper = SpringDashpot<>::paper();
  const Start s = start(seed);
  EventDrivenEngine<Slab<>, Hard> engine(
      {.geometry = layer(),
       .positions = s.r,
       .velocities = s.v,
       .collision = {.restitution = restitution(paper.sphere, ContactPartner::sphere),
                     .wall_restitution = restitution(paper.plate, ContactPartner::plate)},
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

}  // namespace

TEST_CASE("soft spheres approach the hard-sphere engine as their contacts shorten",
          "[long][vibrated][crosscheck]") {
  // Collisions that last t_c out of a free time τ ≈ 1 ms change the layer by a fraction of
  // order t_c / τ, so the difference to the hard run should fall about tenfold from t_c = 0.70
  // to 0.070 ms. The test asks for a factor of 3 at least, in the horizontal temperature and
  // in the plates' power, with each difference known to its seed scatter: the paper's soft
  // layer must differ from the hard one by more than 4 standard errors, and the stiff one must
  // differ by less than a third of that (or be within 4 standard errors of it).
  std::vector<double> t_paper, t_stiff, t_hard, p_paper, p_stiff, p_hard;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Reading a = soft_run(seed, 1), b = soft_run(seed, 10), c = hard_run(seed);
    t_paper.push_back(a.temperature);
    t_stiff.push_back(b.temperature);
    t_hard.push_back(c.temperature);
    p_paper.push_back(a.power);
    p_stiff.push_back(b.power);
    p_hard.push_back(c.power);
  }
  auto check = [](const char* what, const std::vector<double>& soft, const std::vector<double>& stiff,
                  const std::vector<double>& hard) {
    const MeanError s = over_seeds(soft), k = over_seeds(stiff), h = over_seeds(hard);
    const double far = std::abs(s.mean - h.mean), near = std::abs(k.mean - h.mean);
    const double far_error = std::hypot(s.error, h.error), near_error = std::hypot(k.error, h.error);
    INFO(what << ": soft " << s.mean << " ± " << s.error << ", stiff " << k.mean << " ± "
              << k.error << ", hard " << h.mean << " ± " << h.error);
    CHECK(far > 4 * far_error);
    CHECK((near < far / 3 || near < 4 * near_error));
  };
  check("horizontal temperature", t_paper, t_stiff, t_hard);
  check("plates' power", p_paper, p_stiff, p_hard);
}

// The homogeneous cooling state of rough hard spheres in a periodic box, against kinetic
// theory (Huthmann & Zippelius, Phys. Rev. E 56, R6275 (1997); Luding, Huthmann, McNamara &
// Zippelius, Phys. Rev. E 58, 3416 (1998)).
//
// The theory (analysis/homogeneous_cooling.hpp) assumes molecular chaos and Maxwellian,
// uncorrelated velocities and spins; counting time in collisions takes the collision frequency
// out of the comparison.
//
// What the theory leaves out, and so what the comparison allows for on top of the statistics:
// the non-Maxwellian shape of the cooling state's distributions (its fourth cumulants) and the
// correlation of velocities with spins, both known to shift R and the cooling rate by a few
// per cent at the roughness and inelasticity below (Santos, Kremer & dos Santos, Phys. Fluids
// 23, 030604 (2011); Brilliantov, Pöschel, Kranz & Zippelius, Phys. Rev. Lett. 98, 128001
// (2007)): `theory_allowance`.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/analysis/homogeneous_cooling.hpp"
#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/temperature.hpp"

using namespace granlayer;

namespace {

struct Rough : HardSpherePolicies {
  using collision = RoughHardSphereCollision<double>;
  using neighbors = CellCrossing;  // a dilute gas
};

struct CoolingRun {
  double ratio;  // mean T_rot / T_tr over the measured stretch
  double rate;   // least-squares slope of −ln T_tr against c
};

// A dilute gas (number density 0.05 σ⁻³) started in the theory's cooling state, relaxed for
// two collisions per sphere, then measured while T_tr falls by e^{rate × 10}.
CoolingRun cool(double e, double beta, double q, std::uint64_t seed) {
  const Index n = 4000;
  const double side = std::cbrt(double(n) / 0.05);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side};
  const RoughCoolingState theory = rough_cooling_state(e, beta, q);
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(box, n, random);
  Matrix3X<double> v(3, n), w(3, n);
  thermal_velocities(v, 1.0, random);
  w.setZero();
  if (theory.ratio > 0) thermal_velocities(w, theory.ratio / (q / 4), random);  // I⟨ω_x²⟩ = R
  EventDrivenEngine<PeriodicBox<>, Rough> engine(
      {.geometry = box,
       .positions = r,
       .velocities = v,
       .angular_velocities = w,
       .collision = {.restitution = e, .tangential_restitution = beta, .inertia = q}});
  engine.run_collisions(n);  // c = 2
  std::vector<double> cs, logs, ratios;
  for (int sample = 0; sample <= 40; ++sample) {
    const double c = 2.0 * double(engine.counts().collisions) / double(n);
    const double t_tr = granular_temperature(engine.velocities()).total;
    const double t_rot = rotational_temperature(engine.angular_velocities(), q, box.diameter);
    cs.push_back(c);
    logs.push_back(std::log(t_tr));
    ratios.push_back(t_rot / t_tr);
    engine.run_collisions(n / 8);  // c += 0.25
  }
  double mc = 0, ml = 0, mr = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    mc += cs[k];
    ml += logs[k];
    mr += ratios[k];
  }
  const double m = double(cs.size());
  mc /= m;
  ml /= m;
  mr /= m;
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    sxy += (cs[k] - mc) * (logs[k] - ml);
    sxx += (cs[k] - mc) * (cs[k] - mc);
  }
  REQUIRE(engine.counts().elastic_by_tc == 0);
  return {mr, -sxy / sxx};
}

}  // namespace

TEST_CASE("rough spheres cool homogeneously at the kinetic theory's rate and temperature ratio",
          "[rough][event_driven][physics][cooling]") {
  const double theory_allowance = 0.03;
  struct Case {
    double e, beta, q;
  };
  for (const Case point : {Case{0.9, 0.0, 0.4}, Case{0.9, 0.5, 0.4}, Case{0.95, 0.8, 0.4},
                           Case{0.8, 0.3, 2.0 / 3.0}, Case{0.9, -1.0, 0.4}}) {
    CAPTURE(point.e, point.beta, point.q);
    const RoughCoolingState theory = rough_cooling_state(point.e, point.beta, point.q);
    // Independent runs: their spread gives the statistical error of the mean.
    const int runs = 4;
    double sum_ratio = 0, sum_ratio2 = 0, sum_rate = 0, sum_rate2 = 0;
    for (int k = 0; k < runs; ++k) {
      const CoolingRun run = cool(point.e, point.beta, point.q, 100 + std::uint64_t(k));
      sum_ratio += run.ratio;
      sum_ratio2 += run.ratio * run.ratio;
      sum_rate += run.rate;
      sum_rate2 += run.rate * run.rate;
    }
    const double ratio = sum_ratio / runs, rate = sum_rate / runs;
    const double ratio_error = std::sqrt((sum_ratio2 / runs - ratio * ratio) / (runs - 1));
    const double rate_error = std::sqrt((sum_rate2 / runs - rate * rate) / (runs - 1));
    CAPTURE(theory.ratio, ratio, ratio_error, theory.rate, rate, rate_error);
    if (point.beta > -1) {
      CHECK(std::abs(ratio - theory.ratio) < 4 * ratio_error + theory_allowance * theory.ratio);
    }
    CHECK(std::abs(rate - theory.rate) < 4 * rate_error + theory_allowance * theory.rate);
  }
}

// Pressure of hard spheres from the event-driven engine: an exact identity between the plates'
// impulse and the normal virial, and the bulk equation of state against Carnahan–Starling.
#include <catch2/catch.hpp>

#include <cmath>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/observe/temperature.hpp"

using namespace granlayer;

namespace {
struct MeasuredPolicies : HardSpherePolicies {
  using observer = CollisionalPressure;
};
}  // namespace

namespace {

template <class G>
using MeasuredEngine = EventDrivenEngine<G, MeasuredPolicies>;

template <class G>
MeasuredEngine<G> start(const G& g, Index n, std::uint64_t seed) {
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(g, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  return MeasuredEngine<G>({.geometry = g, .positions = r, .velocities = v});
}

// Σ (z_i − H/2) v_z,i: the boundary term of the virial identity in z.
double z_moment(const Matrix3X<double>& r, const Matrix3X<double>& v, double height) {
  return ((r.row(2).array() - height / 2) * v.row(2).array()).sum();
}

}  // namespace

TEST_CASE("plate impulse and normal virial obey the virial identity exactly",
          "[pressure][physics]") {
  // d/dt Σ (z_i − H/2) p_z,i = Σ m v_z² + Σ z_i F_z,i. The plates push at z = σ/2 and H − σ/2,
  // so over a span τ:  (H − σ) J̄ = K_z + W_z − [Σ (z − H/2) v_z],  with J̄ the mean impulse
  // per plate, K_z = ∫ Σ v_z² dt and W_z = Σ z_ij Δp_z. This holds to rounding for any τ; in the
  // reading it relates normal_from_plates and normal_from_virial.
  const Slab<> slab = square_slab_for_density<double>(500, 0.7);
  auto engine = start(slab, 500, 31);
  engine.run_collisions(20000);
  engine.start_measurement();
  const double b0 = z_moment(engine.positions(), engine.velocities(), slab.height);
  engine.run_collisions(100000);
  const double b1 = z_moment(engine.positions(), engine.velocities(), slab.height);
  const PressureReading p = engine.observer().reading(engine.time(), slab.lengths(), 1.0, true);
  const double area = slab.lx * slab.ly;
  const double plates = (slab.height - 1.0) * p.normal_from_plates * area * p.span;
  const double virial = p.normal_from_virial * area * (slab.height - 1.0) * p.span;
  CAPTURE(plates, virial, b1 - b0);
  CHECK(std::abs(plates - (virial - (b1 - b0))) < 1e-9 * std::abs(plates));
  // Over a long span the boundary term is negligible: the two agree to a fraction of a percent.
  CHECK(std::abs(p.normal_from_plates / p.normal_from_virial - 1) < 0.01);
}

TEST_CASE("bulk pressure follows Carnahan-Starling at packing fraction 0.3",
          "[pressure][physics]") {
  // Z = P/(n k T) = (1 + η + η² − η³)/(1 − η)³ (Carnahan & Starling 1969), within about 0.3 %
  // of simulation data at η = 0.3. The statistical error comes from 16 consecutive blocks
  // (block-averaged); the test allows 4 standard errors plus the 0.3 % of the equation itself.
  const double eta = 0.3;
  const double density = eta * 6 / std::numbers::pi;
  const PeriodicBox<> box = cubic_box_for_density<double>(500, density);
  auto engine = start(box, 500, 32);
  engine.run_collisions(50000);
  const double n_density = 500 / box.volume();
  const double temperature = granular_temperature(engine.velocities()).total;  // conserved
  BlockAverage z;
  for (int block = 0; block < 16; ++block) {
    engine.start_measurement();
    engine.run_collisions(25000);
    const PressureReading p = engine.observer().reading(engine.time(), box.lengths(), 1.0, false);
    z.add(p.tensor.mean() / (n_density * temperature));
  }
  const double expected = (1 + eta + eta * eta - eta * eta * eta) / std::pow(1 - eta, 3);
  CAPTURE(z.mean(), z.standard_error(), expected);
  CHECK(std::abs(z.mean() - expected) < 4 * z.standard_error() + 0.003 * expected);
}

TEST_CASE("bulk collision rate follows Enskog at packing fraction 0.3", "[pressure][physics]") {
  // Enskog: collisions per sphere per unit time ω = 4 n σ² g(σ) √(π T/m), with the contact
  // value g(σ) = (1 − η/2)/(1 − η)³ consistent with Carnahan–Starling; total rate N ω / 2.
  const double eta = 0.3;
  const PeriodicBox<> box = cubic_box_for_density<double>(500, eta * 6 / std::numbers::pi);
  auto engine = start(box, 500, 33);
  engine.run_collisions(50000);
  const double temperature = granular_temperature(engine.velocities()).total;
  BlockAverage rate;
  for (int block = 0; block < 16; ++block) {
    const double t0 = engine.time();
    engine.run_collisions(25000);
    rate.add(25000 / (engine.time() - t0));
  }
  const double n_density = 500 / box.volume();
  const double g = (1 - eta / 2) / std::pow(1 - eta, 3);
  const double expected = 500 * 0.5 * 4 * n_density * g * std::sqrt(std::numbers::pi * temperature);
  CAPTURE(rate.mean(), rate.standard_error(), expected);
  CHECK(std::abs(rate.mean() - expected) < 4 * rate.standard_error() + 0.005 * expected);
}

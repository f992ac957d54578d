// The paper's vibrated layer with the soft-sphere engine (ctest label "long", a few minutes):
// the layer stays between the plates, its horizontal temperature reaches a steady value, and
// at a density where the square phase nucleates an ordered region coexists with the liquid,
// denser and colder, and taking far less energy from the plates (the paper's Fig. "input").
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/layer_fields.hpp"
#include "granlayer/observe/psi8.hpp"
#include "granlayer/observe/xy_bins.hpp"

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;

struct Mapped : SoftSpherePolicies<> {
  using probe = PlateWorkMap<>;
};

// ⟨(v_x² + v_y²)/2⟩ per unit mass with the centre-of-mass velocity removed.
double horizontal_temperature(const Matrix3X<double>& v) {
  const Vec3<double> mean = v.rowwise().mean();
  return ((v.row(0).array() - mean.x()).square() + (v.row(1).array() - mean.y()).square()).sum() /
         (2.0 * double(v.cols()));
}

struct BinMeans {
  int bins = 0;
  double density = 0, temperature = 0, power = 0;
};

}  // namespace

TEST_CASE("the vibrated layer shows a cold, dense square region fed less by the plates",
          "[long][soft]") {
  // The paper's box, plates and contacts (L = 44σ, H = 1.75σ, 60 Hz, Γ = 3); N = 2300
  // (ρ = 0.68) instead of the paper's 2000 (ρ = 0.59), where the ordered patch grows larger
  // within the run.
  const Slab<> slab{.lx = 44 * sigma, .ly = 44 * sigma, .height = 1.75 * sigma, .diameter = sigma};
  const Index n = 2300;
  Random random(3);
  RoughSphereStore<> store(n);
  store.positions() = lattice_placement(slab, n, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  const XYBins<> bins(slab.lx, slab.ly, 2 * sigma);
  TimeSteppedEngine<Mapped> engine({.geometry = slab,
                                    .particles = store,
                                    .collision = SpringDashpot<>::paper(),
                                    .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80),
                                    .probe = PlateWorkMap<>(bins)});
  // Throughout, no sphere may leave the plates: the engine throws if one does.
  engine.run_for(3.0);
  engine.start_measurement();

  LayerFields<> fields(bins);
  Psi8Meter<Slab<>> meter(slab);
  BlockAverage first_half;
  BlockAverage second_half;
  const int samples = 200;  // every 5 ms for 1 s
  for (int s = 0; s < samples; ++s) {
    engine.run_for(0.005);
    const auto& r = engine.particles().positions();
    const auto& v = engine.particles().velocities();
    REQUIRE(((r.row(2).array() > engine.plate_offset()) &&
             (r.row(2).array() < engine.plate_offset() + slab.height))
                .all());
    meter.measure(r);
    fields.sample(r, v, meter.per_particle());
    (s < samples / 2 ? first_half : second_half).add(horizontal_temperature(v));
  }

  // Steady state: the two halves agree within four combined standard errors (block averaged,
  // so correlated samples do not shrink the error).
  const double spread = std::hypot(first_half.standard_error(), second_half.standard_error());
  CHECK(std::abs(first_half.mean() - second_half.mean()) < 4 * spread);

  // Ordered bins: strong local square order and above the mean density; liquid bins: little
  // order.
  const double mean_density = double(n) / (slab.lx * slab.ly);
  BinMeans ordered, liquid;
  for (Index b = 0; b < bins.count(); ++b) {
    BinMeans* kind = nullptr;
    if (fields.order(b) > 0.5 && fields.number_density(b) > mean_density) kind = &ordered;
    if (fields.order(b) < 0.25) kind = &liquid;
    if (kind == nullptr) continue;
    ++kind->bins;
    kind->density += fields.number_density(b);
    kind->temperature += fields.temperature_horizontal(b);
    kind->power += engine.probe().power_per_area(b);
  }
  // Coexistence: both phases cover a good part of the box (here 2σ bins: 10 bins ≈ 40 σ²).
  REQUIRE(ordered.bins >= 10);
  REQUIRE(liquid.bins >= 50);
  for (BinMeans* kind : {&ordered, &liquid}) {
    kind->density /= kind->bins;
    kind->temperature /= kind->bins;
    kind->power /= kind->bins;
  }
  INFO("ordered bins " << ordered.bins << ": density " << ordered.density * sigma * sigma
                       << "/σ², T_h " << ordered.temperature << " m²/s², power "
                       << ordered.power << " W/kg/m²");
  INFO("liquid bins " << liquid.bins << ": density " << liquid.density * sigma * sigma
                      << "/σ², T_h " << liquid.temperature << " m²/s², power " << liquid.power
                      << " W/kg/m²");
  CHECK(ordered.density > 1.2 * liquid.density);
  CHECK(ordered.temperature < 0.5 * liquid.temperature);
  // "Well below": under a third of the liquid's input per unit area.
  CHECK(ordered.power < liquid.power / 3);
}

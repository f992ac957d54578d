// The bulk equation of state of binary hard-sphere mixtures from the event-driven engine,
// against Boublík–Mansoori–Carnahan–Starling–Leland (the compressibility factor) and
// Boublík–Grundke–Henderson–Lee–Levesque (the contact value of each pair of species), for two
// diameter ratios and two packing fractions. The contact values are read from the collisional
// virial of each kind of pair: by the virial theorem the pairs of species i and j contribute
// (2π/3) n² x_i x_j d_ij³ g_ij kT (twice for i ≠ j) to the pressure.
//
// Errors: 16 consecutive blocks, block-averaged; each check allows 4 standard errors plus the
// approximations' own inaccuracy, 1 % for the pressure and 3 % for a contact value (the
// equations are fits to simulations and theory, less accurate for the contact values of
// unequal spheres).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>

#include "granlayer/analysis/hard_sphere_mixture.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/init/compressed_placement.hpp"
#include "granlayer/init/sphere_sizes.hpp"
#include "granlayer/init/velocities.hpp"
#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/collisional_pressure.hpp"

using namespace granlayer;

namespace {

// The collisional pressure, and the virial of each kind of pair apart: small–small, small–large
// and large–large, told by the contact distance |r_ij| each collision happens at.
class PressureByPair : public CollisionalPressure {
 public:
  void set_contacts(double small, double large) {
    contacts_ = {small, 0.5 * (small + large), large};
  }
  void start(double time, const Vec3<double>& squares) {
    CollisionalPressure::start(time, squares);
    virial_by_pair.fill(0);
  }
  void pair_collided(const Vec3<double>& r_ij, const Vec3<double>& dp_i) {
    CollisionalPressure::pair_collided(r_ij, dp_i);
    const double distance = r_ij.norm();
    std::size_t kind = 0;
    for (std::size_t k = 1; k < 3; ++k) {
      if (std::abs(distance - contacts_[k]) < std::abs(distance - contacts_[kind])) kind = k;
    }
    virial_by_pair[kind] += r_ij.dot(dp_i);
  }
  std::array<double, 3> virial_by_pair{};

 private:
  std::array<double, 3> contacts_{};
};

struct Measured : HardSpherePolicies {
  using sizes = MixedSpheres;
  using observer = PressureByPair;
};

}  // namespace

TEST_CASE("binary hard-sphere mixtures follow BMCSL and its contact values",
          "[mixture][pressure][physics]") {
  const Index n = 600;
  const auto [ratio, eta] = GENERATE(table<double, double>({{0.8, 0.2}, {0.8, 0.35}, {0.6, 0.2},
                                                             {0.6, 0.35}}));
  CAPTURE(ratio, eta);
  // Equal numbers of large (diameter 1) and small spheres.
  const SpeciesMix mix{.diameters = {ratio, 1.0}, .fractions = {0.5, 0.5}};
  Random random(std::uint64_t(100 * ratio + 1000 * eta));
  const std::vector<int> species = species_of_spheres(mix, n, random);
  const ArrayX<double> d = diameters_of(mix, species);
  const double side = std::cbrt(std::numbers::pi / 6 * d.cube().sum() / eta);
  const PeriodicBox<> box{.lx = side, .ly = side, .lz = side};
  const CompressedPlacement start = compressed_placement(box, d, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  EventDrivenEngine<PeriodicBox<>, Measured> engine(
      {.geometry = box, .positions = start.positions, .velocities = v, .diameters = d});
  engine.observer().set_contacts(ratio, 1.0);
  engine.run_collisions(40 * n);
  // kT from the kinetic energy, which the elastic collisions conserve: ⟨m v_a²⟩ = kT.
  const double temperature = 2 * engine.kinetic_energy() / (3.0 * n);
  const double number_density = n / box.volume();
  BlockAverage z;
  std::array<BlockAverage, 3> contact;
  const HardSphereMixture reference{.species = mix, .density = number_density};
  const std::array<double, 3> pair_diameter{ratio, 0.5 * (1 + ratio), 1.0};
  const std::array<double, 3> pair_weight{0.25, 2 * 0.25, 0.25};  // x_i x_j, twice for i ≠ j
  for (int block = 0; block < 16; ++block) {
    engine.start_measurement();
    engine.run_collisions(50 * n);
    const PressureReading p = engine.observer().reading(engine.time(), box.lengths(), 1.0, false);
    z.add(p.tensor.mean() / (number_density * temperature));
    for (std::size_t k = 0; k < 3; ++k) {
      const double pressure = engine.observer().virial_by_pair[k] / (3 * box.volume() * p.span);
      const double per_g = 2 * std::numbers::pi / 3 * number_density * number_density *
                           pair_weight[k] * std::pow(pair_diameter[k], 3) * temperature;
      contact[k].add(pressure / per_g);
    }
  }
  const double expected = bmcsl_compressibility(reference);
  CAPTURE(z.mean(), z.standard_error(), expected);
  CHECK(std::abs(z.mean() - expected) < 4 * z.standard_error() + 0.01 * expected);
  const std::array<std::array<int, 2>, 3> pairs{{{0, 0}, {0, 1}, {1, 1}}};
  for (std::size_t k = 0; k < 3; ++k) {
    const double g = bmcsl_contact_value(reference, pairs[k][0], pairs[k][1]);
    CAPTURE(k, contact[k].mean(), contact[k].standard_error(), g);
    CHECK(std::abs(contact[k].mean() - g) < 4 * contact[k].standard_error() + 0.03 * g);
  }
}

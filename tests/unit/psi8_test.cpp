// Ψ8 against exact values for perfect lattices, and against an independent O(N²) evaluation
// that uses atan2 and exp(8iθ) directly.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/psi8.hpp"

using namespace granlayer;
using Catch::Matchers::WithinAbs;

namespace {

// The two-layer square crystal (2□) in a slab of gap 1.75: in-layer square lattice of side a
// along the directions u = a(c, s) and v = a(−s, c), second layer over the square centres.
// With (c, s) a Pythagorean direction (3/5, 4/5) and side 5a·m the lattice is periodic in the box.
Matrix3X<double> square_bilayer(double a, int m, bool rotated, double& side) {
  const double c = rotated ? 0.6 : 1.0;
  const double s = rotated ? 0.8 : 0.0;
  const int per_axis = rotated ? 5 * m : m;
  side = a * per_axis;
  const Vec3<double> u(a * c, a * s, 0.0);
  const Vec3<double> v(-a * s, a * c, 0.0);
  // Keep the lattice points that fall in [0, side)²: one per site of the periodic crystal.
  // (For the rotated lattice, i, j in [0, per_axis) would not be one per site.)
  const double slack = 1e-9 * a;
  std::vector<Vec3<double>> sites;
  for (int layer = 0; layer < 2; ++layer) {
    for (int i = -2 * per_axis; i <= 2 * per_axis; ++i) {
      for (int j = -2 * per_axis; j <= 2 * per_axis; ++j) {
        Vec3<double> r = double(i) * u + double(j) * v;
        if (layer == 1) r += 0.5 * (u + v);
        if (r.x() < -slack || r.x() >= side - slack || r.y() < -slack || r.y() >= side - slack) {
          continue;
        }
        r.z() = layer ? 1.25 : 0.5;
        sites.push_back(r);
      }
    }
  }
  REQUIRE(sites.size() == std::size_t(2 * per_axis * per_axis));
  Matrix3X<double> p(3, Index(sites.size()));
  for (Index k = 0; k < p.cols(); ++k) p.col(k) = sites[std::size_t(k)];
  return p;
}

std::complex<double> brute_psi8_of(const Matrix3X<double>& p, Index i, double lx, double ly,
                                   double cutoff) {
  std::complex<double> sum{0, 0};
  int count = 0;
  for (Index j = 0; j < p.cols(); ++j) {
    if (j == i) continue;
    double dx = p(0, i) - p(0, j);
    double dy = p(1, i) - p(1, j);
    dx -= lx * std::round(dx / lx);
    dy -= ly * std::round(dy / ly);
    if (dx * dx + dy * dy < cutoff * cutoff && dx * dx + dy * dy > 0) {
      sum += std::exp(std::complex<double>(0, 8 * std::atan2(dy, dx)));
      ++count;
    }
  }
  return count ? sum / double(count) : std::complex<double>{0, 0};
}

}  // namespace

TEST_CASE("a perfect two-layer square crystal has Psi8 = 1", "[psi8]") {
  for (const double a : {1.0, 1.1, 1.3}) {
    for (const bool rotated : {false, true}) {
      CAPTURE(a, rotated);
      double side = 0;
      const auto p = square_bilayer(a, rotated ? 2 : 8, rotated, side);
      const Slab<> slab{.lx = side, .ly = side, .height = 1.75};
      const Psi8 order = measure_psi8(slab, p);
      CHECK_THAT(order.global, WithinAbs(1.0, 1e-12));
      CHECK_THAT(order.mean_magnitude, WithinAbs(1.0, 1e-12));
    }
  }
}

TEST_CASE("a crystal patch rotated by any angle still has Psi8 = 1", "[psi8]") {
  // An isolated patch in a large box: every bond is at a multiple of 45° plus the rotation φ,
  // so every ψ8_i = e^{8iφ} and the modulus of their mean is 1.
  double side = 0;
  const auto patch = square_bilayer(1.05, 6, false, side);
  for (const double phi : {0.1, 0.5, 1.0, 2.9}) {
    Matrix3X<double> p = patch;
    const double c = std::cos(phi);
    const double s = std::sin(phi);
    for (Index i = 0; i < p.cols(); ++i) {
      const double x = p(0, i);
      const double y = p(1, i);
      p(0, i) = 30 + c * x - s * y;
      p(1, i) = 30 + s * x + c * y;
    }
    const Slab<> slab{.lx = 60, .ly = 60, .height = 1.75};
    CAPTURE(phi);
    CHECK_THAT(measure_psi8(slab, p).global, WithinAbs(1.0, 1e-12));
  }
}

TEST_CASE("a triangular layer has Psi8 = 0", "[psi8]") {
  // Six neighbours at 60° steps: Σ_k e^{8i·kπ/3} = Σ_k e^{2πik·(4/3)} = 0. Next neighbours sit
  // at √3·a > 1.35σ for a = 1, outside the cutoff.
  const int nx = 20;
  const int ny = 12;  // rows √3/2 apart: ny even keeps the lattice periodic
  const double a = 1.0;
  Matrix3X<double> p(3, nx * ny);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      p.col(j * nx + i) = Vec3<double>(a * (i + 0.5 * (j % 2)), a * std::sqrt(3.0) / 2 * j, 0.875);
    }
  }
  const Slab<> slab{.lx = a * nx, .ly = a * std::sqrt(3.0) / 2 * ny, .height = 1.75};
  Psi8Meter<Slab<>> meter(slab);
  const Psi8 order = meter.measure(p);
  CHECK_THAT(order.global, WithinAbs(0.0, 1e-12));
  CHECK_THAT(order.mean_magnitude, WithinAbs(0.0, 1e-12));
  for (const int n : meter.neighbor_counts()) CHECK(n == 6);
}

TEST_CASE("per-particle psi8 matches an independent evaluation", "[psi8]") {
  Random random(5);
  for (const double cutoff : {1.35, 1.0, 2.0}) {
    const Slab<> slab{.lx = 11.0, .ly = 13.0, .height = 1.75};
    Matrix3X<double> p(3, 300);
    for (Index i = 0; i < p.cols(); ++i) {
      p.col(i) = Vec3<double>(random.uniform(-5, 16), random.uniform(0, 13), random.uniform(0.5, 1.25));
    }
    Psi8Meter<Slab<>> meter(slab, cutoff);
    const Psi8 order = meter.measure(p);
    std::complex<double> total{0, 0};
    double magnitude = 0;
    for (Index i = 0; i < p.cols(); ++i) {
      const auto expected = brute_psi8_of(p, i, slab.lx, slab.ly, cutoff);
      CHECK(std::abs(meter.per_particle()[std::size_t(i)] - expected) < 1e-12);
      total += expected;
      magnitude += std::abs(expected);
    }
    CHECK_THAT(order.global, WithinAbs(std::abs(total) / 300.0, 1e-12));
    CHECK_THAT(order.mean_magnitude, WithinAbs(magnitude / 300.0, 1e-12));
  }
}

TEST_CASE("Psi8 in float precision agrees with double", "[psi8][float]") {
  Random random(6);
  const Slab<> slab{.lx = 15, .ly = 15, .height = 1.75};
  Matrix3X<double> p(3, 400);
  for (Index i = 0; i < p.cols(); ++i) {
    p.col(i) = Vec3<double>(random.uniform(0, 15), random.uniform(0, 15), random.uniform(0.5, 1.25));
  }
  const Slab<float> slab_f{.lx = 15.f, .ly = 15.f, .height = 1.75f};
  const Psi8 in_double = measure_psi8(slab, p);
  const Psi8 in_float = measure_psi8(slab_f, Matrix3X<float>(p.cast<float>()));
  // float keeps ~7 digits of each bond angle; a pair within 1e-6 of the cutoff may flip in or
  // out, which these seeds do not hit.
  CHECK_THAT(in_float.global, WithinAbs(in_double.global, 1e-5));
  CHECK_THAT(in_float.mean_magnitude, WithinAbs(in_double.mean_magnitude, 1e-5));
}

TEST_CASE("spheres without neighbours contribute zero, empty input gives zero", "[psi8]") {
  const Slab<> slab{.lx = 20, .ly = 20, .height = 1.75};
  Matrix3X<double> p(3, 3);
  p.col(0) = Vec3<double>(1, 1, 1);
  p.col(1) = Vec3<double>(2, 1, 1);   // bond at 0°: e^{0} = 1
  p.col(2) = Vec3<double>(10, 10, 1); // alone
  Psi8Meter<Slab<>> meter(slab);
  const Psi8 order = meter.measure(p);
  CHECK_THAT(order.global, WithinAbs(2.0 / 3.0, 1e-15));
  CHECK(meter.per_particle()[2] == std::complex<double>(0, 0));
  CHECK(meter.measure(Matrix3X<double>(3, 0)).global == 0.0);
}

TEST_CASE("Psi8 refuses a bad cutoff or a box smaller than twice the cutoff", "[psi8][errors]") {
  CHECK_THROWS_AS(Psi8Meter<Slab<>>(Slab<>{.lx = 20, .ly = 20}, 0.0), ParameterError);
  CHECK_THROWS_AS(Psi8Meter<Slab<>>(Slab<>{.lx = 20, .ly = 20}, 11.0), ParameterError);
  CHECK_THROWS_AS(Psi8Meter<Slab<>>(Slab<>{.lx = 2.6, .ly = 20}), ParameterError);
}

TEST_CASE("a mixture's psi8 scales each pair's cutoff by its contact distance", "[psi8]") {
  const Slab<> slab{.lx = 20, .ly = 20, .height = 1.75};
  Psi8Meter<Slab<>> meter(slab, Psi8Meter<Slab<>>::default_cutoff, /*largest_diameter=*/1.5);
  SECTION("a pair 1.5 apart is a bond for two large spheres and not for two small ones") {
    Matrix3X<double> p(3, 2);
    p.col(0) = Vec3<double>(5, 5, 0.875);
    p.col(1) = Vec3<double>(6.5, 5, 0.875);
    ArrayX<double> large(2), small(2), mixed(2);
    large << 1.2, 1.2;  // 1.35 × 1.2 = 1.62 > 1.5
    small << 1.0, 1.0;  // 1.35 > 1.5? no
    mixed << 1.0, 1.3;  // 1.35 × 1.15 = 1.5525 > 1.5
    meter.measure(p, large);
    CHECK(meter.neighbor_counts() == std::vector<int>{1, 1});
    meter.measure(p, small);
    CHECK(meter.neighbor_counts() == std::vector<int>{0, 0});
    meter.measure(p, mixed);
    CHECK(meter.neighbor_counts() == std::vector<int>{1, 1});
  }
  SECTION("one size given as diameters measures as the one-size meter, bit for bit") {
    Random random(8);
    Matrix3X<double> p(3, 400);
    for (Index i = 0; i < p.cols(); ++i) {
      p.col(i) = Vec3<double>(random.uniform(0, 20), random.uniform(0, 20), random.uniform(0.5, 1.25));
    }
    // The same meter (the same cells, so the same order of pairs and of the sums).
    const Psi8 one_size = meter.measure(p);
    const std::vector<int> one_size_counts = meter.neighbor_counts();
    const Psi8 as_mixture = meter.measure(p, ArrayX<double>::Ones(400));
    CHECK(as_mixture.global == one_size.global);
    CHECK(as_mixture.mean_magnitude == one_size.mean_magnitude);
    CHECK(meter.neighbor_counts() == one_size_counts);
    // A meter sized for one diameter finds the same bonds, summed in another order.
    Psi8Meter<Slab<>> plain(slab);
    CHECK_THAT(plain.measure(p).global, WithinAbs(one_size.global, 1e-12));
    CHECK(plain.neighbor_counts() == one_size_counts);
  }
  SECTION("a square crystal of two sizes keeps Psi8 = 1") {
    // The two-layer square crystal of side a = 1 projects onto a square lattice of spacing
    // 1/√2: its shells lie at 0.707, 1 and 1.414 (bonds at multiples of 45°), then 1.581 (at
    // 18.4°). With diameters 1 and 1.1 the cutoffs are 1.35, 1.4175 and 1.485: the third shell
    // counts for pairs with a large sphere and not for two small ones, the fourth for none, so
    // every ψ8_i stays 1 while the neighbour counts follow the sizes.
    double side = 0;
    const auto p = square_bilayer(1.0, 8, false, side);
    const Slab<> crystal_slab{.lx = side, .ly = side, .height = 1.75};
    Psi8Meter<Slab<>> crystal_meter(crystal_slab, Psi8Meter<Slab<>>::default_cutoff, 1.1);
    Random random(9);
    ArrayX<double> d(p.cols());
    for (Index i = 0; i < d.size(); ++i) d[i] = random.uniform() < 0.5 ? 1.0 : 1.1;
    const Psi8 order = crystal_meter.measure(p, d);
    CHECK_THAT(order.global, WithinAbs(1.0, 1e-12));
    const auto& counts = crystal_meter.neighbor_counts();
    Psi8Meter<Slab<>> one_size(crystal_slab);
    one_size.measure(p);
    for (Index i = 0; i < d.size(); ++i) {
      CAPTURE(i, d[i]);
      CHECK(one_size.neighbor_counts()[std::size_t(i)] == 8);
      // A large sphere bonds with all four of its third shell; a small one with its large ones.
      if (d[i] > 1.05) CHECK(counts[std::size_t(i)] == 12);
      if (d[i] < 1.05) CHECK(counts[std::size_t(i)] >= 8);
    }
    CHECK(*std::max_element(counts.begin(), counts.end()) == 12);
  }
  SECTION("diameters the meter is not sized for are refused by name") {
    Matrix3X<double> p(3, 2);
    p.col(0) = Vec3<double>(5, 5, 0.875);
    p.col(1) = Vec3<double>(7, 5, 0.875);
    const auto refused = [&](const ArrayX<double>& d) {
      try {
        meter.measure(p, d);
      } catch (const ParameterError& error) {
        return error.parameter();
      }
      return std::string();
    };
    ArrayX<double> too_large(2), zero(2), one(1);
    too_large << 1.0, 1.6;
    zero << 1.0, 0.0;
    one << 1.0;
    CHECK(refused(too_large) == "diameters");
    CHECK(refused(zero) == "diameters");
    CHECK(refused(one) == "diameters");
  }
}

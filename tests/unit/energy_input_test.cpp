// Binning in the periodic plane, profiles along a line, and the plate-work probes.
#include <catch2/catch.hpp>

#include "granlayer/core/error.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/xy_bins.hpp"

using namespace granlayer;
using Catch::Matchers::WithinRel;

TEST_CASE("Bins cover the periodic plane and fold positions back in") {
  const XYBins<> bins(10.0, 6.0, 0.4);
  CHECK(bins.nx() == 25);
  CHECK(bins.ny() == 15);
  CHECK(bins.bin_width_x() <= 0.4);
  CHECK(bins.bin_of(0.1, 0.1) == 0);
  CHECK(bins.bin_of(10.1, 6.1) == 0);
  CHECK(bins.bin_of(-0.1, 0.1) == 24);
  CHECK(bins.bin_of(9.999999999999999, 5.999999999999999) == bins.count() - 1);
  const Vec2<double> c = bins.center(bins.bin_of(3.3, 2.1));
  CHECK(bins.bin_of(c.x(), c.y()) == bins.bin_of(3.3, 2.1));
  CHECK_THROWS_AS(XYBins<>(10.0, 6.0, 0.0), ParameterError);
  CHECK_THROWS_AS(XYBins<>(10.0, 6.0, 7.0), ParameterError);
}

TEST_CASE("A profile samples the bins along a straight line") {
  const XYBins<> bins(4.0, 4.0, 1.0);
  const auto profile = profile_along_line(bins, Vec2<double>(0.5, 0.5), Vec2<double>(3.5, 0.5),
                                          4, [&](Index bin) { return double(bin); });
  REQUIRE(profile.size() == 4);
  for (int k = 0; k < 4; ++k) {
    CHECK(profile[std::size_t(k)].value == double(k));
    CHECK_THAT(profile[std::size_t(k)].distance + 1.0, WithinRel(double(k) + 1.0, 1e-14));
  }
}

TEST_CASE("The plate-work map adds up to its totals, per unit area and time") {
  PlateWorkMap<> map(XYBins<>(2.0, 2.0, 1.0));
  map.add_plate_work(Vec3<double>(0.5, 0.5, 0.1), 0, 3.0);
  map.add_plate_work(Vec3<double>(1.5, 0.5, 1.6), 1, 1.0);
  map.end_step(0.5);
  map.end_step(0.5);
  CHECK(map.totals().work(0) == 3.0);
  CHECK(map.totals().work(1) == 1.0);
  CHECK(map.totals().power() == 4.0);
  CHECK(map.power_per_area(0, 0) == 3.0);
  CHECK(map.power_per_area(1) == 1.0);
  double sum = 0;
  for (Index b = 0; b < map.bins().count(); ++b) sum += map.power_per_area(b) * map.bins().bin_area();
  CHECK(sum == map.totals().power());
  map.reset();
  CHECK(map.totals().power() == 0.0);
  CHECK(map.power_per_area(0) == 0.0);
}

TEST_CASE("Vibrated plates follow A sin(2πνt), set by amplitude or by Γ") {
  const auto plates = VibratedPlates<>::from_acceleration(3.0, 60.0, 9.80);
  // A = Γ g / (2πν)², the paper's 0.2069 mm.
  CHECK_THAT(plates.amplitude, WithinRel(3.0 * 9.80 / std::pow(2 * M_PI * 60.0, 2), 1e-14));
  CHECK_THAT(plates.amplitude, Catch::Matchers::WithinAbs(0.2069e-3, 0.00005e-3));
  CHECK_THAT(plates.acceleration_ratio(9.80), WithinRel(3.0, 1e-14));
  // The velocity is the derivative of the offset (central difference).
  const double t = 0.0123;
  const double h = 1e-7;
  CHECK_THAT(plates.velocity(t),
             WithinRel((plates.offset(t + h) - plates.offset(t - h)) / (2 * h), 1e-6));
  CHECK_THROWS_AS(VibratedPlates<>::from_acceleration(3.0, 0.0, 9.8), ParameterError);
  CHECK_THROWS_AS((VibratedPlates<>{.amplitude = -1.0, .frequency = 60.0}.validate()),
                  ParameterError);
}

TEST_CASE("A map fed by two copies and joined equals one fed everything") {
  const XYBins<> bins(4.0, 3.0, 0.5);
  PlateWorkMap<> whole(bins);
  PlateWorkMap<> first(bins);
  PlateWorkMap<> second(bins);
  // Works that are sums of powers of two: the joined sums are exact whatever the order.
  const Vec3<double> where[4] = {{0.2, 0.3, 0}, {3.9, 2.9, 0}, {1.7, 0.1, 0}, {0.2, 0.4, 0}};
  for (int k = 0; k < 4; ++k) {
    const double work = 0.25 * (k + 1);
    whole.add_plate_work(where[k], k % 2, work);
    (k < 2 ? first : second).add_plate_work(where[k], k % 2, work);
  }
  whole.end_step(0.5);
  first.end_step(0.5);
  first.add_work_from(second);
  CHECK(first.totals().elapsed() == 0.5);  // the time is the probe's own
  CHECK(first.totals().work(0) == whole.totals().work(0));
  CHECK(first.totals().work(1) == whole.totals().work(1));
  for (Index bin = 0; bin < bins.count(); ++bin) {
    CHECK(first.power_per_area(0, bin) == whole.power_per_area(0, bin));
    CHECK(first.power_per_area(1, bin) == whole.power_per_area(1, bin));
  }
}

// The parts of granlayer-sweep that decide what a sweep is: list flags, the key a restart looks
// for, and how runs of one density are combined into a curve.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "sweep/sweep_fit.hpp"
#include "sweep/sweep_points.hpp"

using namespace granlayer;
using namespace granlayer::programs;

TEST_CASE("A list flag takes values and inclusive ranges, printed as the CSV prints them",
          "[sweep]") {
  const std::vector<double> values = parse_number_list("--density", "0.70:0.75:0.01,0.8");
  REQUIRE(values.size() == 7);
  for (std::size_t k = 0; k < values.size(); ++k) {
    // Each value reads back from its CSV text unchanged: keys made before and after a restart agree.
    CHECK(std::stod(csv_number(values[k])) == values[k]);
  }
  CHECK(csv_number(values[3]) == "0.73");
  CHECK(values.back() == 0.8);
  CHECK_THROWS_AS(parse_number_list("--density", "0.7:0.8:0.03"), ParameterError);
  CHECK_THROWS_AS(parse_number_list("--density", "0.8:0.7:0.01"), ParameterError);
  CHECK_THROWS_AS(parse_number_list("--density", "0.7,x"), ParameterError);
  CHECK_THROWS_AS(parse_number_list("--density", "0.7:0.8"), ParameterError);
  try {
    parse_number_list("--e", "1:0.5:0.1");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "--e");
  }
}

TEST_CASE("A row read back from the CSV has the key of the point that wrote it", "[sweep]") {
  HardScene scene;
  scene.side = 40;
  scene.density = 0.768;
  scene.e = 0.9;
  scene.forcing = "hot-wall";
  scene.seed = 7;
  const HardScene point = resolve(scene);
  CHECK(point.n == 2150);
  CHECK(point.equilibrate == 20 * 2150);
  CHECK(*point.kick == 0.1);
  CHECK(point.tc == 1e-5);
  HardResults results;
  results.psi8 = 0.5;
  const std::vector<std::string> fields = split_fields(csv_row(point, results));
  CHECK(fields.size() == point_columns().size() + result_columns().size());
  CHECK(row_key(fields) == point_key(point));
  CHECK(split_fields(csv_header()).size() == fields.size());
  // Resolving is idempotent: a resolved point resolves to itself.
  CHECK(point_key(resolve(point)) == point_key(point));
}

TEST_CASE("Runs of one density combine into a mean with the larger of two errors", "[sweep]") {
  // Two runs whose error bars are small against their difference: the scatter rules.
  auto [mean, error] = combine_runs({1.0, 2.0}, {0.01, 0.01});
  CHECK(mean == Approx(1.5));
  CHECK(error == Approx(std::sqrt(0.5 / 2.0)));  // s = 1/√2, s/√k with k = 2
  // Runs that agree within their error bars: the combined error bars rule.
  std::tie(mean, error) = combine_runs({1.0, 1.0, 1.0, 1.0}, {0.2, 0.2, 0.2, 0.2});
  CHECK(mean == 1.0);
  CHECK(error == Approx(0.1));  // √(4 × 0.04) / 4
  std::tie(mean, error) = combine_runs({3.0}, {0.3});
  CHECK(error == 0.3);
}

TEST_CASE("Rows group into curves by everything but density, seed, N and run length", "[sweep]") {
  SweepTable table;
  table.header = split_fields(csv_header());
  auto add = [&](double density, double e, std::uint64_t seed, double psi8) {
    HardScene scene;
    scene.side = 20;
    scene.density = density;
    scene.e = e;
    scene.seed = seed;
    if (e < 1) scene.forcing = "global-kick";
    HardResults results;
    results.psi8 = psi8;
    results.psi8_error = 0.01;
    results.pressure_lateral = 5;
    results.pressure_lateral_error = 0.1;
    table.rows.push_back(split_fields(csv_row(resolve(scene), results)));
  };
  for (const double density : {0.70, 0.72, 0.74}) {
    add(density, 1.0, 1, density);
    add(density, 1.0, 2, density + 0.1);
    add(density, 0.9, 1, 2 * density);
  }
  const std::vector<Curve> curves = curves_of(table);
  REQUIRE(curves.size() == 2);
  for (const Curve& curve : curves) {
    REQUIRE(curve.density.size() == 3);
    if (curve.elastic()) {
      CHECK(curve.runs == std::vector<int>{2, 2, 2});
      CHECK(curve.psi8[1] == Approx(0.72 + 0.05));
      CHECK(curve.psi8_error[1] == Approx(0.05));  // s = 0.1/√2, over √2
    } else {
      CHECK(curve.runs == std::vector<int>{1, 1, 1});
      CHECK(curve.psi8[2] == Approx(1.48));
      CHECK(curve.psi8_error[2] == Approx(0.01));
    }
  }
}

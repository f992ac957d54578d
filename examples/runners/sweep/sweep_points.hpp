#pragma once
// The points of a sweep and their rows in its CSV file.
//
// A point is a resolved HardScene (resolve() in hard/hard_scene.hpp). Its row starts with the
// parameters that define it, always printed the same way, so that a restarted sweep recognises
// the points it has already done by those columns alone; the measurements follow.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <granlayer/core/error.hpp>

#include "hard/hard_scene.hpp"
#include "common/table_file.hpp"

namespace granlayer::programs {

/// The columns that define a point, in order.
inline const std::vector<std::string>& point_columns() {
  static const std::vector<std::string> columns = {
      "geometry", "n",    "l",      "height", "density",    "e",
      "e_wall",   "forcing", "dissipation", "kick", "kicks_per_collision", "seed",
      "neighbors", "skin", "tc",     "equilibrate", "collisions_target"};
  return columns;
}

/// The columns of what a point measured, in order.
inline const std::vector<std::string>& result_columns() {
  static const std::vector<std::string> columns = {
      "psi8",          "psi8_error",       "pressure_lateral",  "pressure_lateral_error",
      "pressure_normal", "temperature",    "temperature_horizontal", "temperature_vertical",
      "collisions",    "wall_collisions",  "events",            "sim_time",
      "wall_seconds",  "collisions_per_second", "energy_relative_drift", "max_overlap",
      "power_in",      "power_out"};
  return columns;
}

inline std::string csv_header() {
  std::string line;
  for (const auto* columns : {&point_columns(), &result_columns()}) {
    for (const std::string& name : *columns) {
      if (!line.empty()) line += ',';
      line += name;
    }
  }
  return line;
}

/// The point's defining columns, joined by commas: the key a restart looks for.
inline std::string point_key(const HardScene& point) {
  const std::vector<std::string> fields = {
      point.geometry,
      std::to_string(point.n.value_or(0)),
      csv_number(point.side.value_or(0)),
      csv_number(point.height),
      csv_number(point.density),
      csv_number(point.e),
      csv_number(point.wall_restitution()),
      point.forcing,
      point.dissipation,
      csv_number(point.forcing == "none" ? 0.0 : point.kick.value_or(default_kick)),
      csv_number(point.kicks_per_collision),
      std::to_string(point.seed),
      point.neighbors,
      csv_number(point.skin),
      csv_number(point.tc),
      std::to_string(point.equilibrate),
      std::to_string(point.collisions)};
  std::string key;
  for (const std::string& field : fields) {
    if (!key.empty()) key += ',';
    key += field;
  }
  return key;
}

/// The whole row of a point that ran, without the line end.
inline std::string csv_row(const HardScene& point, const HardResults& r) {
  const std::vector<double> values = {
      r.psi8,
      r.psi8_error,
      r.pressure_lateral,
      r.pressure_lateral_error,
      r.pressure_normal,
      r.temperature.total,
      r.temperature.horizontal,
      r.temperature.vertical,
      double(r.production_collisions),
      double(r.counts.wall_collisions),
      double(r.counts.events()),
      r.sim_time,
      r.wall_seconds,
      r.collisions_per_second(),
      r.energy_drift,
      r.max_overlap,
      r.power_in,
      r.power_out};
  std::string row = point_key(point);
  for (const double value : values) {
    row += ',';
    row += csv_number(value);
  }
  return row;
}

/// A line split at its commas (the CSV holds no quoted fields).
inline std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.emplace_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

/// The key of a row read from the CSV: its first point_columns().size() fields.
inline std::string row_key(const std::vector<std::string>& fields) {
  std::string key;
  for (std::size_t k = 0; k < point_columns().size() && k < fields.size(); ++k) {
    if (k > 0) key += ',';
    key += fields[k];
  }
  return key;
}

/// The values of a list flag: numbers separated by commas, each a single value or an inclusive
/// range START:STOP:STEP (0.70:0.80:0.01 is eleven values).
inline std::vector<double> parse_number_list(std::string_view flag, const std::string& text) {
  std::vector<double> values;
  for (const std::string& part : split_fields(text)) {
    auto number = [&](const std::string& item) {
      char* end = nullptr;
      const double value = std::strtod(item.c_str(), &end);
      if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(value)) {
        throw ParameterError(flag, std::string(flag) + ": '" + item + "' is not a number");
      }
      return value;
    };
    const std::size_t colon = part.find(':');
    if (colon == std::string::npos) {
      values.push_back(number(part));
      continue;
    }
    const std::size_t second = part.find(':', colon + 1);
    if (second == std::string::npos || part.find(':', second + 1) != std::string::npos) {
      throw ParameterError(flag, std::string(flag) + ": a range is START:STOP:STEP, got '" + part + "'");
    }
    const double start = number(part.substr(0, colon));
    const double stop = number(part.substr(colon + 1, second - colon - 1));
    const double step = number(part.substr(second + 1));
    if (!(step > 0) || stop < start) {
      throw ParameterError(flag, std::string(flag) + ": a range START:STOP:STEP needs STEP > 0 and "
                                                     "STOP >= START, got '" + part + "'");
    }
    const double intervals = (stop - start) / step;
    const long count = std::lround(intervals);
    if (std::abs(intervals - double(count)) > 1e-6 * std::max(1.0, intervals) || count > 100000) {
      throw ParameterError(flag, std::string(flag) + ": STOP - START must be a whole number of "
                                                     "STEPs (at most 100000), got '" + part + "'");
    }
    // Rounded to ten digits, as the CSV will print them: 0.7 + 3 × 0.01 is 0.73, not 0.7300000001.
    for (long k = 0; k <= count; ++k) values.push_back(std::stod(csv_number(start + double(k) * step)));
  }
  return values;
}

}  // namespace granlayer::programs

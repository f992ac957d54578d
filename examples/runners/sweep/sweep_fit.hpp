#pragma once
// Coexistence windows from a sweep: the rows are grouped by everything but density and seed,
// runs of the same density (several seeds) are combined, and each group's curves are fitted with
// three straight segments (analysis/three_segment_fit.hpp): Ψ8(ρ) flat, rising, flat (the
// paper's fit), and again with all three slopes free, since the crystal's Ψ8 keeps rising with
// density; and, for elastic collisions, P_xy/T(ρ) rising, flat (the coexistence plateau), rising.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <map>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include <granlayer/analysis/three_segment_fit.hpp>

#include "sweep/sweep_file.hpp"

namespace granlayer::programs {

/// The columns that set a curve apart from another (all of point_columns() but n, density,
/// seed and the run lengths, which vary along a curve or only repeat it).
inline const std::vector<std::string>& curve_columns() {
  static const std::vector<std::string> columns = {
      "geometry", "l", "height", "e", "e_wall", "forcing", "dissipation", "kick",
      "kicks_per_collision", "tc"};
  return columns;
}

/// One curve: a measured quantity against density, seeds combined.
struct Curve {
  std::vector<std::string> identity;  // values of curve_columns()
  std::vector<double> density, psi8, psi8_error, pressure, pressure_error;
  std::vector<int> runs;  // how many rows each density combines

  [[nodiscard]] bool elastic() const { return identity[3] == "1" && identity[4] == "1"; }
  [[nodiscard]] std::string label() const {
    std::string text;
    for (std::size_t k = 0; k < identity.size(); ++k) {
      if (k) text += ' ';
      text += curve_columns()[k] + "=" + identity[k];
    }
    return text;
  }
};

/// The mean of k independent runs and its error: the larger of √(Σ σᵢ²) / k (their own error
/// bars) and s / √k (their scatter, k ≥ 2).
inline std::pair<double, double> combine_runs(const std::vector<double>& values,
                                              const std::vector<double>& errors) {
  const double k = double(values.size());
  double mean = 0, variance = 0, scatter = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    mean += values[i] / k;
    variance += errors[i] * errors[i];
  }
  for (const double v : values) scatter += (v - mean) * (v - mean);
  const double own = std::sqrt(variance) / k;
  const double between = values.size() > 1 ? std::sqrt(scatter / (k - 1) / k) : 0.0;
  return {mean, std::max(own, between)};
}

/// Groups a table's rows into curves. Independent runs (seeds) at one density are averaged. The
/// error of the mean is the larger of two estimates: the runs' own error bars combined as
/// independent, √(Σ σᵢ²) / k, and the scatter of the k runs, s / √k. Near coexistence the
/// order relaxes over longer times than one run's block averages can see, and only the scatter
/// between seeds shows it.
inline std::vector<Curve> curves_of(const SweepTable& table) {
  auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < table.header.size(); ++k) {
      if (table.header[k] == name) return k;
    }
    throw RuntimeError("sweep file has no column '" + name + "'");
  };
  std::vector<std::size_t> identity_columns;
  for (const std::string& name : curve_columns()) identity_columns.push_back(column(name));
  const std::size_t density = column("density"), psi8 = column("psi8"),
                    psi8_error = column("psi8_error"), pressure = column("pressure_lateral"),
                    pressure_error = column("pressure_lateral_error");
  struct Sums {
    std::vector<double> psi8, psi8_error, pressure, pressure_error;
  };
  std::map<std::vector<std::string>, std::map<double, Sums>> grouped;
  for (const auto& row : table.rows) {
    std::vector<std::string> identity;
    for (const std::size_t k : identity_columns) identity.push_back(row[k]);
    Sums& sums = grouped[identity][std::stod(row[density])];
    sums.psi8.push_back(std::stod(row[psi8]));
    sums.psi8_error.push_back(std::stod(row[psi8_error]));
    sums.pressure.push_back(std::stod(row[pressure]));
    sums.pressure_error.push_back(std::stod(row[pressure_error]));
  }
  std::vector<Curve> curves;
  for (const auto& [identity, by_density] : grouped) {
    Curve curve;
    curve.identity = identity;
    for (const auto& [rho, sums] : by_density) {
      const auto [psi8_mean, psi8_err] = combine_runs(sums.psi8, sums.psi8_error);
      const auto [pressure_mean, pressure_err] = combine_runs(sums.pressure, sums.pressure_error);
      curve.density.push_back(rho);
      curve.psi8.push_back(psi8_mean);
      curve.psi8_error.push_back(psi8_err);
      curve.pressure.push_back(pressure_mean);
      curve.pressure_error.push_back(pressure_err);
      curve.runs.push_back(int(sums.psi8.size()));
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

/// A fitted window of one curve, or why there is none.
struct CurveFit {
  const Curve* curve = nullptr;
  std::string observable;  // "psi8" or "pressure_lateral"
  SegmentShape shape = SegmentShape::step;
  std::optional<ThreeSegmentFit> fit;
  std::string skipped;  // why no fit was made
};

inline const char* shape_name(SegmentShape shape) {
  switch (shape) {
    case SegmentShape::step: return "step";
    case SegmentShape::plateau: return "plateau";
    case SegmentShape::general: return "general";
  }
  return "?";
}

/// Fits every curve: Ψ8 always (step and general), P_xy/T (plateau) for elastic ones. A curve with too few densities, or
/// with an error bar of zero (a run too short to estimate one), is reported and skipped.
inline std::vector<CurveFit> fit_curves(const std::vector<Curve>& curves,
                                        const ThreeSegmentFitOptions& options = {}) {
  std::vector<CurveFit> fits;
  for (const Curve& curve : curves) {
    auto fit_one = [&](const std::string& observable, const std::vector<double>& y,
                       const std::vector<double>& error, SegmentShape shape) {
      CurveFit result;
      result.curve = &curve;
      result.observable = observable;
      result.shape = shape;
      try {
        result.fit = fit_three_segments(curve.density, y, error, shape, options);
      } catch (const ParameterError& why) {
        result.skipped = why.what();
      }
      fits.push_back(std::move(result));
    };
    fit_one("psi8", curve.psi8, curve.psi8_error, SegmentShape::step);
    fit_one("psi8", curve.psi8, curve.psi8_error, SegmentShape::general);
    if (curve.elastic()) {
      fit_one("pressure_lateral", curve.pressure, curve.pressure_error, SegmentShape::plateau);
    }
  }
  return fits;
}

inline std::string fit_csv_header() {
  std::string line;
  for (const std::string& name : curve_columns()) line += name + ",";
  return line + "observable,shape,points,low,low_error,high,high_error,value_at_low,value_at_high,"
                "slope_1,slope_2,slope_3,chi_squared,degrees_of_freedom,error_scale";
}

inline std::string fit_csv_row(const CurveFit& f) {
  std::string line;
  for (const std::string& value : f.curve->identity) line += value + ",";
  const ThreeSegmentFit& fit = *f.fit;
  line += f.observable + "," + shape_name(f.shape) + "," + std::to_string(f.curve->density.size());
  for (const double value : {fit.low, fit.low_error, fit.high, fit.high_error, fit.value_at_low,
                             fit.value_at_high, fit.slopes[0], fit.slopes[1], fit.slopes[2],
                             fit.chi_squared, double(fit.degrees_of_freedom), fit.error_scale}) {
    line += ',';
    line += csv_number(value);
  }
  return line;
}

/// Prints the windows, one line per fit, and writes them as CSV to `path` unless it is empty.
inline void report_fits(const std::vector<CurveFit>& fits, const std::string& path, std::FILE* out) {
  const Curve* previous = nullptr;
  for (const CurveFit& f : fits) {
    if (f.curve != previous) std::fprintf(out, "%s (%zu densities)\n", f.curve->label().c_str(), f.curve->density.size());
    previous = f.curve;
    const char* name = f.observable == "pressure_lateral"  ? "P_xy/T flat"
                       : f.shape == SegmentShape::step ? "Psi8 rises"
                                                       : "Psi8 bends";
    if (!f.fit) {
      std::fprintf(out, "  %-11s no fit: %s\n", name, f.skipped.c_str());
      continue;
    }
    std::fprintf(out, "  %-11s from rho = %.4f +- %.4f to %.4f +- %.4f  (chi2/dof = %.3g/%d)\n", name,
                 f.fit->low, f.fit->low_error, f.fit->high, f.fit->high_error, f.fit->chi_squared,
                 f.fit->degrees_of_freedom);
  }
  if (path.empty()) return;
  std::string text = fit_csv_header() + "\n";
  for (const CurveFit& f : fits) {
    if (f.fit) text += fit_csv_row(f) + "\n";
  }
  write_file_whole("fit-out", path, text);  // a reader never sees half a file
}

}  // namespace granlayer::programs

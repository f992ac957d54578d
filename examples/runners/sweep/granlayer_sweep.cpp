// granlayer-sweep: runs a list of event-driven scenes (density × e × forcing × dissipation × kick
// × seed) and writes one CSV row per point; then fits the coexistence windows.
//
//   granlayer-sweep --density 0.70:0.82:0.01 --out elastic.csv --fit-out elastic_fit.csv
//   granlayer-sweep --density 0.72:0.86:0.01 --e 0.9 --seed 1,2 --out driven.csv
//                   --forcing global-kick,local-kick,hot-wall
//   granlayer-sweep --points windows.csv --forcing global-kick --out driven.csv
//   granlayer-sweep --fit-only elastic.csv driven.csv --fit-out windows.csv
//
// Every point is an independent run of hard/hard_scene.hpp (granlayer-hard runs one with the same
// flags and the same defaults, except that here the box side defaults to the paper's L = 40σ).
// Points run in parallel, one per thread (--jobs). A point that fails is reported and the others
// go on; a sweep that is stopped and started again with the same --out skips the points already
// in the file. --shard K/M takes every M-th point from the K-th (0-based): the M tasks of a batch
// job array write their own files, which `--fit-only` reads together.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/cli_checks.hpp"
#include "common/command_line.hpp"
#include "common/output_paths.hpp"
#include "common/scene_file.hpp"
#include "hard/hard_scene.hpp"
#include "sweep/sweep_file.hpp"
#include "sweep/sweep_fit.hpp"
#include "sweep/sweep_points.hpp"
#ifdef GRANLAYER_SWEEP_MPI
#include "sweep/sweep_mpi.hpp"
#endif

using namespace granlayer;
using namespace granlayer::programs;

namespace {

struct SweepRequest {
  HardScene base;
  std::string densities, restitutions = "1", wall_restitutions, forcings = "none",
                         dissipations = "inelastic", kicks, seeds = "1";
};

std::vector<std::string> parse_word_list(const std::string& flag, const std::string& text,
                                         const std::vector<std::string>& allowed) {
  std::vector<std::string> words = split_fields(text);
  for (const std::string& word : words) {
    if (std::find(allowed.begin(), allowed.end(), word) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) {
        if (!list.empty()) list += ", ";
        list += a;
      }
      throw ParameterError(flag, flag + ": '" + word + "' is not one of " + list);
    }
  }
  return words;
}

// A list of numbers, each in [lo, hi] (or (lo, hi]); a refusal quotes the value as given (a
// number of a START:STOP:STEP range, with the range) and the range as the docs write it.
std::vector<double> parse_in_range(const std::string& flag, const std::string& text, double lo,
                                   double hi, bool lo_open) {
  std::vector<double> values;
  for (const std::string& part : split_fields(text)) {
    for (const double value : parse_number_list(flag, part)) {
      if (value > hi || value < lo || (lo_open && value == lo)) {
        const std::string given = part.find(':') == std::string::npos
                                      ? part
                                      : number_text(value) + " (of the range " + part + ")";
        throw ParameterError(flag, flag + ": value " + given + " is outside " + (lo_open ? "(" : "[") +
                                       bound_text(lo) + ", " + bound_text(hi) + "]");
      }
      values.push_back(value);
    }
  }
  return values;
}

// The product of the lists, each point resolved (and so checked) before anything runs.
std::vector<HardScene> expand(const SweepRequest& request) {
  const std::vector<double> densities = parse_in_range("--density", request.densities, 0, 1.5, true);
  const std::vector<double> es = parse_in_range("--e", request.restitutions, 0, 1, true);
  const std::vector<double> e_walls =
      request.wall_restitutions.empty() ? std::vector<double>{}
                                        : parse_in_range("--e-wall", request.wall_restitutions, 0, 1, true);
  const std::vector<std::string> forcings = parse_word_list(
      "--forcing", request.forcings, forcing_names);
  const std::vector<std::string> dissipations =
      parse_word_list("--dissipation", request.dissipations, dissipation_names);
  if (!request.kicks.empty() &&
      std::all_of(forcings.begin(), forcings.end(), [](const std::string& f) { return f == "none"; })) {
    throw ParameterError("--kick", "--kick " + request.kicks +
                                       " given without a --forcing; allowed only with --forcing "
                                       "global-kick, local-kick or hot-wall");
  }
  const std::vector<double> kicks = request.kicks.empty()
                                        ? std::vector<double>{default_kick}
                                        : parse_in_range("--kick", request.kicks, 0, 1e6, true);
  std::vector<std::uint64_t> seeds;
  for (const double seed : parse_in_range("--seed", request.seeds, 0, 9.0e15, false)) {
    if (seed != std::floor(seed)) throw ParameterError("--seed", "--seed: " + csv_number(seed) + " is not a whole number");
    seeds.push_back(std::uint64_t(seed));
  }
  std::vector<HardScene> points;
  for (const double e : es) {
    for (const double e_wall : e_walls.empty() ? std::vector<double>{e} : e_walls) {
      for (const std::string& forcing : forcings) {
        for (const std::string& dissipation : dissipations) {
          // The kick list applies to driven points; an undriven one has no kick.
          for (const double kick : forcing == "none" ? std::vector<double>{0} : kicks) {
            for (const std::uint64_t seed : seeds) {
              for (const double density : densities) {
                HardScene point = request.base;
                point.density = density;
                point.e = e;
                point.e_wall = e_wall;
                point.forcing = forcing;
                point.dissipation = dissipation;
                if (forcing != "none") point.kick = kick;
                point.seed = seed;
                try {
                  points.push_back(resolve(point));
                } catch (const std::exception& why) {
                  throw ParameterError("point", "the point density=" + csv_number(density) +
                                                    " e=" + csv_number(e) + " e_wall=" + csv_number(e_wall) +
                                                    " forcing=" + forcing + " dissipation=" + dissipation +
                                                    " is refused: " + why.what());
                }
              }
            }
          }
        }
      }
    }
  }
  return points;
}

// --points FILE: a CSV whose header names some of density, e, e_wall, forcing, dissipation,
// kick, seed. Each row sets those flags for itself (a cell may hold a START:STOP:STEP range); the
// flags given on the command line apply to every row, and each row expands as a command line
// would. Lines that are empty or start with '#' are skipped.
std::vector<HardScene> expand_points_file(const std::string& path, const SweepRequest& request) {
  std::ifstream in(path);
  if (!in) throw ParameterError("--points", "--points: cannot read '" + path + "'");
  std::vector<std::string> header;
  std::vector<HardScene> points;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields = split_fields(line);
    const std::string where = "--points: " + path + ", line " + std::to_string(number);
    if (header.empty()) {
      header = std::move(fields);
      std::set<std::string> named;
      for (const std::string& name : header) {
        if (!named.insert(name).second) {
          throw ParameterError("--points", where + ": the column '" + name +
                                               "' appears twice in the header");
        }
        if (!std::set<std::string>{"density", "e", "e_wall", "forcing", "dissipation", "kick", "seed"}
                 .contains(name)) {
          throw ParameterError("--points", where + ": unknown column '" + name + "' (allowed: density, e, "
                                           "e_wall, forcing, dissipation, kick, seed)");
        }
      }
      continue;
    }
    if (fields.size() != header.size()) {
      throw ParameterError("--points", where + ": " + std::to_string(fields.size()) + " fields, the header has " +
                                           std::to_string(header.size()));
    }
    SweepRequest row = request;
    for (std::size_t k = 0; k < header.size(); ++k) {
      std::string* flag = header[k] == "density"       ? &row.densities
                          : header[k] == "e"           ? &row.restitutions
                          : header[k] == "e_wall"      ? &row.wall_restitutions
                          : header[k] == "forcing"     ? &row.forcings
                          : header[k] == "dissipation" ? &row.dissipations
                          : header[k] == "kick"        ? &row.kicks
                                                       : &row.seeds;
      *flag = fields[k];
    }
    if (row.densities.empty()) throw ParameterError("--points", where + ": no density (give a column or --density)");
    try {
      for (HardScene& point : expand(row)) points.push_back(std::move(point));
    } catch (const ParameterError& why) {
      throw ParameterError("--points", where + ": " + why.what());
    }
  }
  if (points.empty()) throw ParameterError("--points", "--points: " + path + " holds no points");
  return points;
}

std::string describe(const HardScene& p) {
  std::string text = "density=" + csv_number(p.density) + " e=" + csv_number(p.e);
  if (p.wall_restitution() != p.e) text += " e_wall=" + csv_number(p.wall_restitution());
  if (p.forcing != "none") text += " " + p.forcing + "/" + p.dissipation + " kick=" + csv_number(*p.kick);
  return text + " seed=" + std::to_string(p.seed);
}

struct Shard {
  long index = 0, count = 1;
};

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  Shard shard;
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    std::size_t used = 0;
    shard.index = std::stol(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument(text);
    shard.count = std::stol(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw ParameterError("--shard", "--shard: expected K/M (two whole numbers), got '" + text + "'");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw ParameterError("--shard", "--shard K/M needs M >= 1 and 0 <= K < M, got '" + text + "'");
  }
  return shard;
}

// Runs points, `jobs` at a time, handing each finished row to `on_row` (from any of the
// threads); returns how many failed.
int run_points(const std::vector<HardScene>& todo, const std::function<void(const std::string&)>& on_row,
               int jobs, const std::string& label) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> failed{0}, finished{0};
  std::mutex log;
  auto work = [&] {
    for (std::size_t k = next++; k < todo.size(); k = next++) {
      const HardScene& point = todo[k];
      std::string line;
      try {
        const HardResults results = run_scene(point);
        on_row(csv_row(point, results));
        char summary[160];
        std::snprintf(summary, sizeof summary, "psi8 = %.4f +- %.4f, P_xy/T = %.4f +- %.4f, %.1f s",
                      results.psi8, results.psi8_error, results.pressure_lateral,
                      results.pressure_lateral_error, results.wall_seconds);
        line = describe(point) + ": " + summary;
      } catch (const std::exception& why) {
        ++failed;
        line = describe(point) + ": FAILED: " + why.what();
      }
      const std::lock_guard lock(log);
      std::fprintf(stderr, "%s: [%d/%zu] %s\n", label.c_str(), ++finished, todo.size(), line.c_str());
    }
  };
  jobs = std::min<int>(jobs, int(std::max<std::size_t>(1, todo.size())));
  std::vector<std::thread> threads;
  for (int t = 1; t < jobs; ++t) threads.emplace_back(work);
  work();
  for (std::thread& thread : threads) thread.join();
  return failed;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef GRANLAYER_SWEEP_MPI
  std::optional<MpiSession> mpi;
  if (launched_by_mpi()) mpi.emplace(argc, argv);
  const int rank = mpi ? mpi->rank() : 0, ranks = mpi ? mpi->size() : 1;
#else
  [[maybe_unused]] const int rank = 0, ranks = 1;
#endif
  SweepRequest request;
  request.base.side = 40;
  std::string out, fit_out, shard_text = "0/1", points_file;
  std::vector<std::string> fit_only;
  // One rank per core is the usual MPI layout, so each rank then runs one point at a time.
  int jobs = ranks > 1 ? 1 : int(std::max(1u, std::thread::hardware_concurrency()));
  bool dry_run = false, no_fit = false;
  std::optional<double> side;
  std::optional<long> n;

  CLI::App app{"granlayer-sweep: many event-driven hard-sphere scenes, one CSV row each, and "
               "their coexistence windows (units: sigma = m = 1, initial kT = 1)"};
  app.add_option("--out", out, "the CSV file; points already in it are skipped");
  app.add_option("--density", request.densities,
                 "densities rho = N sigma^3 / V: a comma list of values in (0, 1.5] or "
                 "START:STOP:STEP ranges");
  app.add_option("--e", request.restitutions, "sphere-sphere restitutions, list in (0, 1]")
      ->capture_default_str();
  app.add_option("--e-wall", request.wall_restitutions,
                 "sphere-plate restitutions, list in (0, 1]; default: each point's e");
  app.add_option("--forcing", request.forcings, "list of none, global-kick, local-kick, hot-wall")
      ->capture_default_str();
  app.add_option("--dissipation", request.dissipations, "list of inelastic, global-sink")
      ->capture_default_str();
  app.add_option("--kick", request.kicks,
                 "kick sizes for driven points, list > 0; default 0.1 (units as granlayer-hard)");
  app.add_option("--seed", request.seeds, "seeds, list of whole numbers")->capture_default_str();
  app.add_option("--points", points_file,
                 "CSV of points: a header naming some of density, e, e_wall, forcing, dissipation, "
                 "kick, seed, and one row per point (or range); other flags apply to every row")
      ->check(CLI::ExistingFile);
  auto* l_option = app.add_option("--l", side, "box side L in sigma (default 40)")->check(positive());
  app.add_option("--n", n, "number of spheres (instead of --l)")
      ->transform(whole_number<long>("[1, 1e8]", 1, 100000000))
      ->excludes(l_option);
  app.add_option("--height", request.base.height, "plate gap H in sigma")->capture_default_str()
      ->check(within(1.0, 10.0));
  app.add_option("--geometry", request.base.geometry, "slab or periodic")->capture_default_str()
      ->check(CLI::IsMember({"slab", "periodic"}));
  app.add_option("--equilibrate-per-sphere", request.base.equilibrate_per_sphere,
                 "sphere-sphere collisions per sphere before measuring")
      ->capture_default_str()->check(non_negative());
  app.add_option("--collisions-per-sphere", request.base.collisions_per_sphere,
                 "sphere-sphere collisions per sphere measured")
      ->capture_default_str()->check(non_negative());
  app.add_option("--neighbors", request.base.neighbors, "cells or list")->capture_default_str()
      ->check(CLI::IsMember({"cells", "list"}));
  app.add_option("--skin", request.base.skin, "shell skin of --neighbors list, (0, 1]")
      ->capture_default_str()->check(above_zero_up_to(1.0));
  app.add_option("--tc", request.base.tc, "TC-model duration; default 0 if elastic, else 1e-5")
      ->check(non_negative());
  app.add_option("--kicks-per-collision", request.base.kicks_per_collision,
                 "pair kicks per sphere-sphere collision, in (0, 100]")
      ->capture_default_str()->check(above_zero_up_to(programs::most_kicks_per_collision));
  app.add_option("--jobs", jobs, "points run at once (default: the number of cores; under MPI, 1 per rank)")
      ->transform(whole_number<int>("[1, 4096]", 1, 4096));
  app.add_option("--shard", shard_text, "K/M: run only points K, K+M, K+2M, ... (0 <= K < M)")
      ->capture_default_str();
  app.add_flag("--dry-run", dry_run, "list the points to run and stop");
  auto* fit_out_option = app.add_option("--fit-out", fit_out, "write the fitted windows to this CSV file");
  auto* no_fit_option = app.add_flag("--no-fit", no_fit, "do not fit after the sweep")
                            ->excludes(fit_out_option);
  app.add_option("--fit-only", fit_only, "fit these sweep files (read together) and run nothing")
      ->check(CLI::ExistingFile)
      ->excludes(no_fit_option);
  // --out is kept in the scene: read back, the scene resumes the same sweep file.
  std::string scene_out;
  accept_scene_file(app, scene_out, {"--dry-run"});
  if (const int code = programs::parse_command_line(app, argc, argv); code >= 0) return code;

  try {
    check_output_paths(app, {{"out", out}, {"fit-out", fit_out}, {"write-scene", scene_out}});
    if (!fit_only.empty()) {
      if (!out.empty() || !request.densities.empty()) {
        throw ParameterError("--fit-only", "--fit-only runs nothing: give no --out or --density with it");
      }
      if (!scene_out.empty() && rank == 0) write_scene_file(app, scene_out);
      SweepTable all;
      for (const std::string& path : fit_only) {
        SweepTable table = read_sweep_file(path, false, stderr);
        all.header = table.header;
        all.rows.insert(all.rows.end(), table.rows.begin(), table.rows.end());
      }
      report_fits(fit_curves(curves_of(all)), fit_out, stdout);
      return 0;
    }
    if (request.densities.empty() && points_file.empty()) {
      throw ParameterError("--density", "--density (or --points) is required");
    }
    if (out.empty() && !dry_run) throw ParameterError("--out", "--out is required");
    if (n) {
      request.base.n = n;
      request.base.side.reset();
    } else if (side) {
      request.base.side = side;
    }
    const Shard shard = parse_shard(shard_text);
    if (ranks > 1 && shard.count > 1) {
      throw ParameterError("--shard", "--shard splits a sweep between separate runs; under MPI the "
                                      "ranks share the points already: give no --shard");
    }
    std::vector<HardScene> points =
        points_file.empty() ? expand(request) : expand_points_file(points_file, request);
    // Written once every point has passed its checks: a refused sweep writes nothing.
    if (!scene_out.empty() && rank == 0) write_scene_file(app, scene_out);
    // A point listed twice (two rows of --points, or a value repeated in a list) runs once.
    std::set<std::string> keys;
    std::erase_if(points, [&](const HardScene& p) { return !keys.insert(point_key(p)).second; });
    int failed = 0;
    if (ranks > 1) {
#ifdef GRANLAYER_SWEEP_MPI
      if (dry_run) throw ParameterError("--dry-run", "--dry-run lists points: run it without mpirun");
      const std::string label = "granlayer-sweep[rank " + std::to_string(rank) + "]";
      try {
        failed = run_points_mpi(*mpi, points, out,
                                [&](const std::vector<HardScene>& mine, const auto& on_row) {
                                  return run_points(mine, on_row, jobs, label);
                                });
      } catch (const std::exception& error) {
        // The other ranks wait for this one in a collective call: end them all.
        std::fprintf(stderr, "%s: %s\n", label.c_str(), error.what());
        MpiSession::abort(2);
      }
      if (rank != 0) return 0;
#endif
    } else {
      const std::set<std::string> done = done_keys(out, !dry_run, stderr);
      std::vector<HardScene> todo;
      std::size_t in_shard = 0;
      for (std::size_t k = std::size_t(shard.index); k < points.size(); k += std::size_t(shard.count)) {
        ++in_shard;
        if (!done.contains(point_key(points[k]))) todo.push_back(points[k]);
      }
      std::fprintf(stderr, "granlayer-sweep: %zu points, %zu in this shard, %zu of them already done\n",
                   points.size(), in_shard, in_shard - todo.size());
      if (dry_run) {
        for (const HardScene& point : todo) std::printf("%s\n", point_key(point).c_str());
        return 0;
      }
      SweepWriter writer(out);
      failed = run_points(todo, [&](const std::string& row) { writer.append(row); }, jobs,
                          "granlayer-sweep");
    }
    if (!no_fit) report_fits(fit_curves(curves_of(read_sweep_file(out, false, stderr))), fit_out, stdout);
    if (failed > 0) {
      std::fprintf(stderr, "granlayer-sweep: points that failed: %d (see above); run again to retry them\n",
                   failed);
      return 3;
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "granlayer-sweep: %s\n", error.what());
    return 2;
  }
  return 0;
}

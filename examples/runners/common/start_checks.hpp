#pragma once
// Checks of a scene's start, shared by the runners: the density must be below the close packing
// of the geometry, and the layered lattice the runs start from (lattice_placement) must hold the
// spheres in this box. Both are refused before anything runs or is written, with the flags, the
// value and the limit named.
#include <string>

#include <granlayer/core/error.hpp>
#include <granlayer/core/types.hpp>
#include <granlayer/geometry/close_packing.hpp>
#include <granlayer/geometry/concepts.hpp>
#include <granlayer/geometry/density.hpp>
#include <granlayer/geometry/periodic_box.hpp>
#include <granlayer/geometry/slab.hpp>
#include <granlayer/init/lattice_placement.hpp>

namespace granlayer::programs {

/// The close packing `density` must not pass, as "(0, limit]: the close packing at --height 1.75
/// (2R (rhombic layers))"; `gap_flag` names the plate gap's flag. Throws ParameterError naming
/// `flags` (also as its parameter) when `density` is above it (or not a number); `what` names
/// the number in the message ("value" when `flags` is the density's own flag).
inline void check_close_packing(const std::string& flags, const std::string& what, double density,
                                bool slab, double gap, const std::string& gap_flag) {
  const ClosePacking packing = slab ? slab_close_packing(gap)
                                    : ClosePacking{bulk_close_packing_density, "fcc"};
  if (!(density > 0 && density <= packing.density)) {
    throw ParameterError(flags,
                         flags + ": " + what + " " + detail::format_value(density) + " is outside (0, " +
                             detail::format_value(packing.density) + "]: the close packing " +
                             (slab ? "at " + gap_flag + " " + detail::format_value(gap)
                                   : std::string("in the periodic box")) +
                             " (" + packing.structure + ")");
  }
}

/// Throws ParameterError naming `flags` unless the layered start holds `n` spheres in `geometry`
/// without overlap; the message gives the most spheres it holds there.
template <Geometry G>
void check_layered_start(const std::string& flags, const G& geometry, Index n) {
  const double sigma = double(geometry.diameter);
  auto fits = [&](Index count) {
    return detail::best_layered_lattice(geometry, count).min_distance >=
           sigma * (1.0 - detail::lattice_rounding_slack);
  };
  if (n < 1 || fits(n)) return;
  Index lo = 0, hi = n;  // fits(lo), !fits(hi)
  while (hi - lo > 1) {
    const Index mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  throw ParameterError(
      flags, flags + ": " + std::to_string(n) + " spheres at density " +
                     detail::format_value(density_of(geometry, n)) +
                     " do not fit the layered start in this box (side " +
                     detail::format_value(double(geometry.lengths().x()) / sigma) +
                     " sigma): it holds at most " + std::to_string(lo) + " (density " +
                     detail::format_value(density_of(geometry, lo)) +
                     "); give a lower density or a larger box");
}

}  // namespace granlayer::programs

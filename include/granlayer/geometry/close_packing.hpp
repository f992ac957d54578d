#pragma once
/// \file
/// The densest packing of equal spheres between two flat plates, as a function of the gap.
///
/// Derivation (lengths in units of σ, gap h = H/σ ≥ 1). A structure of k layers puts them at
/// z = 1/2 … h − 1/2, adjacent layers a height d = (h − 1)/(k − 1) apart, so two spheres in
/// adjacent layers may sit as close as s = √(1 − d²) in projection. Each layer is a lattice:
///  - square, side a, the next layer over the square centres (projected distance a/√2):
///    a = max(1, √2 s), areal density k/a²;
///  - rhombic, side 1 and angle θ ∈ [60°, 90°], the next layer over the rhombus centres (nearest
///    projected distance sin(θ/2)): θ = max(60°, 2 asin s), areal density k / sin θ;
///  - triangular, side a, the next layer over the triangle centres (distance a/√3):
///    a = max(1, √3 s), areal density 2k/(√3 a²).
///  Alternate layers sit on the same sites, so with three layers or more they need 2d ≥ 1;
///  structures that break this are not considered. Besides these, the one-layer triangular lattice (areal density 2/√3) and the
///  buckled two-layer phase: straight rows of touching spheres, alternately on the two plates,
///  neighbouring rows y apart and shifted by 1/2, with y = max(1/2, √(3/4 − d²)), areal density
///  1/y.
/// The close-packing density is the largest areal density over this list, divided by h. At the
/// paper's gap h = 1.75 the rhombic bilayer wins with ρ ≈ 1.152 (the two-layer square crystal
/// reaches 8/7 ≈ 1.143). The list holds the lattice structures of the confined hard-sphere phase
/// diagram; prism phases, which appear at close packing in narrow windows of gaps above 2σ, are
/// not in it, so there the value may lie slightly below the true close packing.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// The densest structure found for a gap, and its density ρ = N σ³ / (L² H).
struct ClosePacking {
  double density = 0;  ///< N σ³ / (A H) at close packing.
  std::string structure;  ///< Name of the densest structure, e.g. "2R (rhombic layers)".
};

/// Close packing of a slab whose plate-to-plate distance is `gap` (in units of the diameter,
/// allowed range [1, 10]). See the file comment for the derivation.
inline ClosePacking slab_close_packing(double gap) {
  require_in_range("gap", gap, 1.0, 10.0, "[1, 10] diameters");
  const double sqrt3 = std::numbers::sqrt3;
  ClosePacking best{2.0 / sqrt3 / gap, "1T (triangular monolayer)"};
  auto consider = [&](double areal, std::string name) {
    if (areal / gap > best.density) best = {areal / gap, std::move(name)};
  };

  const double d2 = gap - 1.0;
  if (d2 > 0) consider(1.0 / std::max(0.5, std::sqrt(std::max(0.0, 0.75 - d2 * d2))),
                       "2B (buckled rows)");

  // Two layers have no alternate layer, so the 2d >= 1 condition binds from three layers on.
  const int most_layers = d2 > 0 ? std::max(2, 1 + static_cast<int>(std::floor(2 * d2))) : 1;
  for (int layers = 2; layers <= most_layers; ++layers) {
    const double d = (gap - 1.0) / (layers - 1);
    const double s = std::sqrt(std::max(0.0, 1.0 - d * d));
    const auto k = static_cast<double>(layers);
    const std::string n = std::to_string(layers);

    const double a_square = std::max(1.0, std::numbers::sqrt2 * s);
    consider(k / (a_square * a_square), n + "S (square layers)");

    // At θ = 60° the rhombic layer is the triangular one with the other layer over bond
    // midpoints: never denser than the triangular stacking, so it is left to that candidate.
    if (s <= std::numbers::sqrt2 / 2 && s > 0.5) {
      const double theta = std::max(std::numbers::pi / 3, 2 * std::asin(s));
      consider(k / std::sin(theta), n + "R (rhombic layers)");
    }

    const double a_triangle = std::max(1.0, sqrt3 * s);
    consider(2 * k / (sqrt3 * a_triangle * a_triangle), n + "T (triangular layers)");
  }
  return best;
}

/// Close packing in a fully periodic box: the face-centred cubic crystal, ρ = √2.
inline constexpr double bulk_close_packing_density = std::numbers::sqrt2;

}  // namespace granlayer

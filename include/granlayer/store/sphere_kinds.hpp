#pragma once
/// \file
/// Whether a scene's spheres are all alike or each has its own diameter and mass: the `sizes`
/// policy of the engines. A scene of equal spheres stores nothing for it, and its hot loops
/// read the diameter and the unit mass as constants; a mixture (binary, polydisperse) keeps a
/// radius and a mass per sphere.
///
/// Units. Lengths are those of the geometry; a mixture's masses are in units of the mass of a
/// sphere of diameter 1, so the default mass of a sphere of diameter d is d³ (same material).
/// In a mixture the geometry's `diameter` is the largest sphere's diameter, or more: it sizes
/// the neighbour structures (cells, list ranges) and bounds every sphere's diameter.

#include <cmath>
#include <concepts>
#include <limits>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// Every sphere has the geometry's diameter and unit mass.
struct EqualSpheres {
  static constexpr bool mixed = false;
};

/// Each sphere has its own diameter and mass, given in the scene's set-up.
struct MixedSpheres {
  static constexpr bool mixed = true;
};

template <class P>
concept SphereKinds = requires {
  { P::mixed } -> std::convertible_to<bool>;
};

namespace detail {

/// The per-sphere masses a set-up asks for: `masses` as given, or d³ for each diameter when
/// empty. Throws ParameterError naming `diameters` or `masses` for a count other than `n`, a
/// diameter outside (0, `largest`] or a mass that is not finite and positive.
inline ArrayX<double> checked_masses(const ArrayX<double>& diameters, const ArrayX<double>& masses,
                                     Index n, double largest) {
  if (diameters.size() != n) {
    throw ParameterError("diameters", "granlayer: 'diameters' has " +
                                          std::to_string(diameters.size()) +
                                          " entries; a mixture needs one per sphere (" +
                                          std::to_string(n) + ")");
  }
  for (Index i = 0; i < n; ++i) {
    if (!(diameters[i] > 0 && diameters[i] <= largest)) {
      throw ParameterError("diameters", "granlayer: 'diameters' of sphere " + std::to_string(i) +
                                            " = " + format_value(diameters[i]) +
                                            " is out of range; allowed: (0, " +
                                            format_value(largest) +
                                            "] (the geometry's diameter bounds every sphere)");
    }
  }
  if (masses.size() == 0) return diameters.cube();
  if (masses.size() != n) {
    throw ParameterError("masses", "granlayer: 'masses' has " + std::to_string(masses.size()) +
                                       " entries; it must be empty (masses d^3) or have one per "
                                       "sphere (" + std::to_string(n) + ")");
  }
  for (Index i = 0; i < n; ++i) {
    if (!(masses[i] > 0 && masses[i] < std::numeric_limits<double>::infinity())) {
      throw ParameterError("masses", "granlayer: 'masses' of sphere " + std::to_string(i) + " = " +
                                         format_value(masses[i]) +
                                         " is out of range; allowed: (0, inf)");
    }
  }
  return masses;
}

/// Refuses sizes handed to a scene of equal spheres, which would silently ignore them.
inline void refuse_sizes_of_equal_spheres(const ArrayX<double>& diameters,
                                          const ArrayX<double>& masses) {
  if (diameters.size() != 0 || masses.size() != 0) {
    const char* name = diameters.size() != 0 ? "diameters" : "masses";
    throw ParameterError(name, std::string("granlayer: '") + name +
                                   "' given, but the scene's spheres are all alike (its `sizes` "
                                   "policy is EqualSpheres; a mixture needs MixedSpheres)");
  }
}

/// A radius and a mass per sphere, in the engine's storage order (MixedSpheres).
struct PerSphereSizes {
  std::vector<double> radii;
  std::vector<double> masses;
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(radii, masses);
  }
};

/// Nothing (EqualSpheres).
struct NoSphereSizes {
  template <class Archive>
  void visit_state(Archive&) {}
};

}  // namespace detail
}  // namespace granlayer

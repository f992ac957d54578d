#pragma once
/// \file
/// Species labels of a mixture's spheres: sphere i belongs to species `species[i]`, a number
/// from 0 to the count of species − 1, as `species_of_spheres` (init/sphere_sizes.hpp) draws
/// them and the per-species observables read them.

#include <cstddef>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Throws ParameterError naming "species" unless every label is in [0, `count` − 1].
inline void require_species_labels(const std::vector<int>& species, std::size_t count) {
  for (std::size_t i = 0; i < species.size(); ++i) {
    const int k = species[i];
    if (k < 0 || std::size_t(k) >= count) {
      throw ParameterError("species", "granlayer: sphere " + std::to_string(i) + " has species " +
                                          std::to_string(k) + "; allowed: [0, " +
                                          std::to_string(int(count) - 1) + "]");
    }
  }
}

}  // namespace granlayer

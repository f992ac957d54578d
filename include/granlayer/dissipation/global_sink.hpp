#pragma once
/// \file
/// The paper's global energy sink: collisions are elastic, and after every kick all velocities
/// are rescaled by one common factor so that the total kinetic energy keeps its value.
///
/// A common rescaling by f leaves every trajectory's path unchanged and only runs it f times
/// faster, so every predicted event stays valid with its remaining time divided by f. The
/// event-driven engine therefore keeps a global velocity scale (rescales_velocities) and its
/// own internal time, in which nothing changes: a rescaling costs O(1), not O(N) predictions.

#include <cmath>
#include <string>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Elastic collisions; after each energy input the velocities are scaled back to the target
/// kinetic energy (by default the energy at the start of the run).
struct GlobalSink {
  static constexpr bool elastic_collisions = true;
  static constexpr bool rescales_velocities = true;

  /// Kinetic energy Σ m v²/2 to hold; ≤ 0 (the default) takes the energy the run starts with.
  double target_energy = 0;
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(target_energy);
  }

  template <class Context>
  void begin(Context& ctx) {
    if (!(target_energy > 0)) target_energy = ctx.kinetic_energy();
    if (!(target_energy > 0) || !std::isfinite(target_energy)) {
      throw ParameterError("target_energy",
                           "granlayer: the global sink needs a positive, finite kinetic energy "
                           "to hold; the spheres start at rest");
    }
  }

  template <class Context>
  void after_energy_input(Context& ctx) {
    ctx.scale_velocities(std::sqrt(target_energy / ctx.kinetic_energy()));
  }
};

}  // namespace granlayer

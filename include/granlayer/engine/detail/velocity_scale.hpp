#pragma once
/// \file
/// The event-driven engine's global velocity scale, for a dissipation policy that rescales every
/// velocity at once (GlobalSink). Rescaling every velocity by f leaves every path unchanged and
/// runs it f times faster, so the engine stores velocities in an internal time in which a
/// rescaling changes nothing: real velocity = factor × stored, and real time runs as internal
/// time / factor from the last rescaling.

#include "granlayer/core/types.hpp"

namespace granlayer::detail {

struct VelocityScale {
  double factor = 1;
  double internal_base = 0;  // internal time of the last rescaling
  double real_base = 0;      // real time of the last rescaling
  double squares = 0;        // Σ |stored v|², kept up to date by kicks
  Index rescalings_since_sum = 0;

  /// Real time of internal absolute time τ, and back.
  [[nodiscard]] double real_time_of(double internal) const {
    return real_base + (internal - internal_base) / factor;
  }
  [[nodiscard]] double internal_time_of(double real) const {
    return internal_base + (real - real_base) * factor;
  }

  template <class Archive>
  void visit_state(Archive& archive) {
    archive(factor, internal_base, real_base, squares, rescalings_since_sum);
  }
};

}  // namespace granlayer::detail

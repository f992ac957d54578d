#pragma once
/// \file
/// A uniform body force along −z for the time-stepped engine, or none. Without gravity the
/// engine adds no term and stores no constant.

#include <limits>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Gravity pulling every sphere towards the bottom plate.
template <class S = double>
struct Gravity {
  using scalar_type = S;
  static constexpr bool acts = true;

  S acceleration = S(9.80);  ///< g (length / time²), >= 0; the paper's 9.80 m/s² by default.

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(acceleration);
  }

  void validate() const {
    require_in_range("gravity", acceleration, S(0), std::numeric_limits<S>::max(), "[0, inf)");
  }
};

/// No body force.
struct NoGravity {
  static constexpr bool acts = false;
  void validate() const {}
};

}  // namespace granlayer

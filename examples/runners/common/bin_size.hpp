#pragma once
// The --bin of both runners' maps: square bins of at most --bin on an L × L box, no more of them
// than the maps hold (XYBins::most_bins, 8192 × 8192), checked where the flag is known, so that
// the refusal names the flag, the value as given and the range in sphere diameters.

#include <cmath>
#include <string>

#include <granlayer/core/error.hpp>
#include <granlayer/observe/xy_bins.hpp>

#include "common/cli_checks.hpp"

namespace granlayer::programs {

inline constexpr double most_bins_per_side = 8192;  // squared: XYBins<>::most_bins

/// Throws ParameterError naming --bin unless `bin` (σ) makes from 1 to 8192 bins along a side
/// `side` (σ).
inline void check_bin_size(double bin, double side) {
  static_assert(most_bins_per_side * most_bins_per_side == double(XYBins<>::most_bins));
  if (!(bin > 0 && bin <= side && std::ceil(side / bin) <= most_bins_per_side)) {
    throw ParameterError("bin", "--bin: value " + number_text(bin) +
                                    " is outside [L/8192, L] = [" +
                                    detail::format_value(side / most_bins_per_side) + ", " +
                                    detail::format_value(side) +
                                    "] sigma (L the box side; at most 8192 x 8192 bins)");
  }
}

}  // namespace granlayer::programs

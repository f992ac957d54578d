#pragma once
// Validators shared by the runners' command lines.
#include <CLI/CLI.hpp>

#include <exception>
#include <string>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

// A value in an interval, with a message that names it (CLI11's Range prints its bounds to six
// decimals, so a lower bound of 1e-9 would read as 0). `open_low`: the lower bound is excluded.
inline CLI::Validator within(double lo, double hi, bool open_low = false) {
  const std::string range = std::string(open_low ? "(" : "[") + detail::format_value(lo) + ", " +
                            detail::format_value(hi) + "]";
  return CLI::Validator(
      [lo, hi, open_low, range](std::string& text) -> std::string {
        double value = 0;
        try {
          value = std::stod(text);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!((open_low ? value > lo : value >= lo) && value <= hi)) {
          return "value " + text + " is outside " + range;
        }
        return {};
      },
      range);
}

// A value in the half-open interval (0, hi].
inline CLI::Validator above_zero_up_to(double hi) { return within(0, hi, /*open_low=*/true); }

}  // namespace granlayer::programs

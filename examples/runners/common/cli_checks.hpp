#pragma once
// Validators shared by the runners' command lines.
#include <CLI/CLI.hpp>

#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

// A finite value in an interval, with a message that names it (CLI11's Range prints its bounds
// to six decimals, so a lower bound of 1e-9 would read as 0, and lets nan through). `open_low`:
// the lower bound is excluded; `hi` may be infinite (no upper bound, but still a finite value).
inline CLI::Validator within(double lo, double hi, bool open_low = false) {
  const std::string range = std::string(open_low ? "(" : "[") + detail::format_value(lo) + ", " +
                            (std::isinf(hi) ? std::string("inf)") : detail::format_value(hi) + "]");
  return CLI::Validator(
      [lo, hi, open_low, range](std::string& text) -> std::string {
        double value = 0;
        std::size_t used = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return "'" + text + "' is not a number in " + range;
        if (!(std::isfinite(value) && (open_low ? value > lo : value >= lo) && value <= hi)) {
          return "value " + text + " is outside " + range;
        }
        return {};
      },
      range);
}

// A finite value > 0, and one >= 0 (CLI11's PositiveNumber and NonNegativeNumber let nan pass).
inline CLI::Validator positive() {
  return within(0, std::numeric_limits<double>::infinity(), /*open_low=*/true);
}
inline CLI::Validator non_negative() { return within(0, std::numeric_limits<double>::infinity()); }

// Counts may be written as 2e9: the text becomes the integer it names, which the option's own
// range check then sees. A fraction or a number beyond 2^63 is refused with the text named.
inline CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.find_first_of("eE.") == std::string::npos) return {};
        double value = 0;
        try {
          value = std::stod(text);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!(value >= -9.2e18 && value <= 9.2e18) || value != std::floor(value)) {
          return "'" + text + "' is not a whole number below 2^63";
        }
        text = std::to_string(static_cast<long long>(value));
        return {};
      },
      "", "whole number");
}

// A value in the half-open interval (0, hi].
inline CLI::Validator above_zero_up_to(double hi) { return within(0, hi, /*open_low=*/true); }

}  // namespace granlayer::programs

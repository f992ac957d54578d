#pragma once
// Validators shared by the runners' command lines.
#include <CLI/CLI.hpp>

#include <exception>
#include <string>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

// A value in the half-open interval (0, hi], with a message that says so (CLI11's Range prints
// its bounds to six decimals, so a lower bound of 1e-9 would read as 0).
inline CLI::Validator above_zero_up_to(double hi) {
  return CLI::Validator(
      [hi](std::string& text) -> std::string {
        double value = 0;
        try {
          value = std::stod(text);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!(value > 0 && value <= hi)) {
          return "value " + text + " is outside (0, " + detail::format_value(hi) + "]";
        }
        return {};
      },
      "(0, " + detail::format_value(hi) + "]");
}

}  // namespace granlayer::programs

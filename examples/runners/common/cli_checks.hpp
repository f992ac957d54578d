#pragma once
// Validators shared by the runners' command lines.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <type_traits>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

// `text` read whole as a number (std::stod, which also takes nan and inf), or nothing if it is
// not one or has text after it.
inline std::optional<double> whole_text_number(const std::string& text) {
  double value = 0;
  std::size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) return std::nullopt;
  return value;
}

// A finite value in an interval, with a message that names it (CLI11's Range prints its bounds
// to six decimals, so a lower bound of 1e-9 would read as 0, and lets nan through). `open_low`:
// the lower bound is excluded; `hi` may be infinite (no upper bound, but still a finite value).
inline CLI::Validator within(double lo, double hi, bool open_low = false) {
  const std::string range = std::string(open_low ? "(" : "[") + detail::format_value(lo) + ", " +
                            (std::isinf(hi) ? std::string("inf)") : detail::format_value(hi) + "]");
  return CLI::Validator(
      [lo, hi, open_low, range](std::string& text) -> std::string {
        const std::optional<double> number = whole_text_number(text);
        if (!number) return "'" + text + "' is not a number in " + range;
        const double value = *number;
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

// The range of integer type T as the docs write it: [0, 2^64), [-2^63, 2^63), ...
template <class T>
std::string integer_range_text() {
  const int bits = std::numeric_limits<T>::digits;  // 64 for uint64, 63 for int64
  if constexpr (std::is_signed_v<T>) {
    return "[-2^" + std::to_string(bits) + ", 2^" + std::to_string(bits) + ")";
  } else {
    return "[0, 2^" + std::to_string(bits) + ")";
  }
}

// A whole number of type T, always read in decimal: a leading zero is ignored (010 is ten, where
// the parser would read octal) and 0x or 0b prefixes are refused. Counts may also be written as
// 2e9. The text becomes the integer it names, which the option's own range check then sees; a
// fraction, or a value beyond what T holds (which the parser would clamp), is refused with the
// text named and `range`, the option's range as the docs write it (default: T's).
template <class T = long long>
CLI::Validator whole_number(std::string range = integer_range_text<T>()) {
  static_assert(std::is_integral_v<T>);
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        // nan and inf are numbers, just not finite ones.
        if (text == "nan" || text == "inf" || text == "-inf" || text == "+inf") {
          return "value " + text + " is outside " + range;
        }
        if (text.find_first_of("eE.") != std::string::npos) {
          const std::optional<double> number = whole_text_number(text);
          if (!number || !(*number == std::floor(*number))) {
            return "'" + text + "' is not a whole number in " + range;
          }
          const double value = *number;
          // 2^digits is exact in double; the lowest value of a signed T is too.
          const double top = std::ldexp(1.0, std::numeric_limits<T>::digits);
          if (!(value >= double(std::numeric_limits<T>::lowest()) && value < top)) {
            return "value " + text + " is outside " + range;
          }
          text = std::to_string(static_cast<T>(value));
          return {};
        }
        const char* begin = text.data();
        const char* end = begin + text.size();
        if (begin != end && *begin == '+') ++begin;
        // A negative number for an unsigned T is a value out of range, not a malformed one.
        if constexpr (std::is_unsigned_v<T>) {
          if (begin != end && *begin == '-' && end - begin > 1 &&
              std::all_of(begin + 1, end, [](char c) { return c >= '0' && c <= '9'; })) {
            return "value " + text + " is outside " + range;
          }
        }
        T value{};
        const auto [stop, error] = std::from_chars(begin, end, value, 10);
        if (error == std::errc::result_out_of_range) return "value " + text + " is outside " + range;
        // Within T but outside the option's range: the option's own check says so.
        if (error != std::errc() || stop != end || begin == end) {
          return "'" + text + "' is not a whole number in " + range + " (decimal digits, or 2e6 and the like)";
        }
        text = std::to_string(value);
        return {};
      },
      "", "whole number");
}

// A value in the half-open interval (0, hi].
inline CLI::Validator above_zero_up_to(double hi) { return within(0, hi, /*open_low=*/true); }

}  // namespace granlayer::programs

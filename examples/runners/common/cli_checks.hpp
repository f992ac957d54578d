#pragma once
// Validators shared by the runners' command lines.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <type_traits>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

// `text` read whole as a number (std::strtod, which also takes nan and inf), or nothing if it is
// not one or has text after it. A value beyond the doubles reads as ±inf, one below the smallest
// as 0 or a denormal (std::stod would throw for both, and for every denormal: 1e-310 would be
// "not a number").
inline std::optional<double> whole_text_number(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || end != begin + text.size()) return std::nullopt;
  return value;
}

// `value` as a user would write it: the shortest text that reads back as it, with a plain
// exponent (1e-6, 1e30, 0.25; not 1e-06 or 1e+30).
inline std::string number_text(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (error != std::errc()) return detail::format_value(value);
  std::string text(buffer, end);
  if (const std::size_t e = text.find('e'); e != std::string::npos) {
    std::size_t digits = e + 1;
    if (digits < text.size() && text[digits] == '+') text.erase(digits, 1);
    if (digits < text.size() && text[digits] == '-') ++digits;
    while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
  }
  return text;
}

// A bound of a range as the docs write it: powers of ten from 1e3 up and from 1e-3 down as 1eK
// (1e9, not 1000000000), other values in the shorter of number_text's form and ten digits (9e15,
// 4096, 0.25, 0.6666666667), unless ten digits round up past the largest double (they would
// read back as inf).
inline std::string bound_text(double value) {
  if (value > 0) {
    const int exponent = int(std::lround(std::log10(value)));
    const std::string power = "1e" + std::to_string(exponent);
    if (std::abs(exponent) >= 3 && std::abs(exponent) < 300 && value == std::stod(power)) return power;
  }
  std::string exact = number_text(value), rounded = detail::format_value(value);
  if (exact.size() <= rounded.size() || !std::isfinite(std::strtod(rounded.c_str(), nullptr))) {
    return exact;
  }
  return rounded;
}

// A finite value in an interval, with a message that names it (CLI11's Range prints its bounds
// to six decimals, so a lower bound of 1e-9 would read as 0, and lets nan through). `open_low`:
// the lower bound is excluded; `hi` may be infinite (no upper bound, but still a finite value).
inline CLI::Validator within(double lo, double hi, bool open_low = false) {
  const std::string range = std::string(open_low ? "(" : "[") + bound_text(lo) + ", " +
                            (std::isinf(hi) ? std::string("inf)") : bound_text(hi) + "]");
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

// `text`, a whole number of type T always read in decimal, into `value`: "" when it is one, else
// the refusal, naming the text and `range`. A leading zero is ignored (010 is ten, where the
// parser would read octal), 0x and 0b prefixes are refused (0x1e too, which std::strtod would
// read as 30), 2e9 is a count; white space, a fraction, two signs, or a value beyond what T
// holds (which the parser would clamp), is refused. -0 is 0.
template <class T>
std::string read_whole_number(const std::string& text, const std::string& range, T& value) {
  // nan and inf are numbers, just not finite ones.
  if (text == "nan" || text == "inf" || text == "-inf" || text == "+inf") {
    return "value " + text + " is outside " + range;
  }
  if (text.find_first_of("eE.") != std::string::npos) {
    // Decimal only: no spaces (std::strtod skips them in front), no hex digits or floats.
    const bool decimal = text.find_first_not_of("0123456789+-.eE") == std::string::npos;
    const std::optional<double> number = whole_text_number(text);
    // 1e-400 reads as 0, but is no whole number.
    const std::string mantissa = text.substr(0, text.find_first_of("eE"));
    const bool underflow =
        number && *number == 0 && mantissa.find_first_of("123456789") != std::string::npos;
    if (!decimal || !number || underflow || !(*number == std::floor(*number))) {
      return "'" + text + "' is not a whole number in " + range;
    }
    // 2^digits is exact in double; the lowest value of a signed T is too.
    const double top = std::ldexp(1.0, std::numeric_limits<T>::digits);
    if (!(*number >= double(std::numeric_limits<T>::lowest()) && *number < top)) {
      return "value " + text + " is outside " + range;
    }
    value = static_cast<T>(*number);
    return {};
  }
  const char* begin = text.data();
  const char* end = begin + text.size();
  // A '+' before a digit only: +-5 is no number.
  if (end - begin > 1 && *begin == '+' && begin[1] >= '0' && begin[1] <= '9') ++begin;
  // A negative number for an unsigned T is a value out of range, not a malformed one; -0 is 0.
  if constexpr (std::is_unsigned_v<T>) {
    if (begin != end && *begin == '-' && end - begin > 1 &&
        std::all_of(begin + 1, end, [](char c) { return c >= '0' && c <= '9'; })) {
      if (std::all_of(begin + 1, end, [](char c) { return c == '0'; })) {
        value = 0;
        return {};
      }
      return "value " + text + " is outside " + range;
    }
  }
  const auto [stop, error] = std::from_chars(begin, end, value, 10);
  if (error == std::errc::result_out_of_range) return "value " + text + " is outside " + range;
  if (error != std::errc() || stop != end || begin == end) {
    return "'" + text + "' is not a whole number in " + range + " (decimal digits, or 2e6 and the like)";
  }
  return {};
}

// A whole number of type T (read_whole_number): the text becomes the integer it names. `range` is
// the option's range as the docs write it (default: T's); with `lo` and `hi`, a value outside
// [lo, hi] is refused too, with the text as given and that range (CLI11's own Range check would
// print its bounds as long decimals).
template <class T = long long>
CLI::Validator whole_number(std::string range = integer_range_text<T>(),
                            T lo = std::numeric_limits<T>::lowest(),
                            T hi = std::numeric_limits<T>::max()) {
  static_assert(std::is_integral_v<T>);
  return CLI::Validator(
      [range, lo, hi](std::string& text) -> std::string {
        T value{};
        if (std::string refusal = read_whole_number(text, range, value); !refusal.empty()) {
          return refusal;
        }
        if (value < lo || value > hi) return "value " + text + " is outside " + range;
        text = std::to_string(value);
        return {};
      },
      "", "whole number");
}

// A value in the half-open interval (0, hi].
inline CLI::Validator above_zero_up_to(double hi) { return within(0, hi, /*open_low=*/true); }

}  // namespace granlayer::programs

#pragma once
/// \file
/// Numbers as text that reads back to the same bits: the trajectory writers' one number format.

#include <charconv>
#include <concepts>
#include <cstdint>
#include <string>
#include <system_error>

namespace granlayer::io::detail {

/// Appends the shortest decimal form of `value` that parses back to exactly `value`
/// (std::to_chars without a precision), so a frame read back is bit-identical to the one
/// written and no digit is spent beyond that.
inline void append_number(std::string& out, double value) {
  char buffer[32];  // the longest shortest form, "-2.2250738585072014e-308", has 24 characters
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  (void)error;  // cannot fail: the buffer holds every double
  out.append(buffer, end);
}

/// Appends `value` in decimal.
template <std::integral I>
void append_number(std::string& out, I value) {
  char buffer[24];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  (void)error;
  out.append(buffer, end);
}

/// `value` as text, in the form `append_number` writes.
template <class T>
std::string number_text(T value) {
  std::string text;
  append_number(text, value);
  return text;
}

}  // namespace granlayer::io::detail

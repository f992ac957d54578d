#pragma once
/// \file
/// The exception a bad parameter raises, and the checks that raise it.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granlayer {

/// Thrown when a parameter is outside its allowed range. The message names the parameter, the
/// value given and the range allowed, so a user can fix the input without reading the source.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string_view parameter, const std::string& message)
      : std::invalid_argument(message), parameter_(parameter) {}

  /// Name of the offending parameter, as the user spells it.
  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// Thrown when a computation cannot deliver what was asked of it (for instance, no
/// non-overlapping placement found), as opposed to a parameter being out of range.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

template <class T>
std::string format_value(const T& value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

}  // namespace detail

/// Throws ParameterError unless `value` is finite and `lo <= value <= hi`. `range` is the
/// human-readable form of the allowed range, e.g. "[1, 3] (in units of the diameter)".
template <class T>
void require_in_range(std::string_view parameter, T value, T lo, T hi, std::string_view range) {
  bool finite = true;
  if constexpr (std::is_floating_point_v<T>) finite = std::isfinite(value);
  if (!finite || value < lo || value > hi) {
    throw ParameterError(parameter, "granlayer: parameter '" + std::string(parameter) + "' = " +
                                        detail::format_value(value) + " is out of range; allowed: " +
                                        std::string(range));
  }
}

/// Throws ParameterError unless `value` is finite and strictly positive.
template <class T>
void require_positive(std::string_view parameter, T value) {
  bool ok = value > T(0);
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(value);
  if (!ok) {
    throw ParameterError(parameter, "granlayer: parameter '" + std::string(parameter) + "' = " +
                                        detail::format_value(value) +
                                        " is out of range; allowed: > 0 and finite");
  }
}

}  // namespace granlayer

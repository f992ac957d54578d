// Randomised input for the runners' command-line helpers (examples/runners/common/cli_checks.hpp
// and command_line.hpp). Each property is checked against a reference written here, never
// against the helper's own output:
//
// - number_text: random finite doubles (random bit patterns, denormals, powers of ten, the
//   extremes, ±0) read back bit for bit with std::strtod, and their exponent is plain: no "e+",
//   no leading zero ("1e-6", not "1e-06").
// - bound_text: reads back within 1e-9 relative (it may keep ten digits only); the exact powers
//   of ten 1e3 ... 1e299 and 1e-3 ... 1e-299 are written "1eK".
// - whole_number<T> for long, std::int64_t, std::uint64_t and int, with T's own range or a
//   random [lo, hi]: random texts (leading zeros, signs, 2e6-like forms, fractions, 0x and 0b
//   prefixes, spaces, nan and inf, thousands of digits, values next to T's limits and to lo and
//   hi) pass exactly when they name an integer in [lo, hi]: plain decimal is read digit by digit,
//   a form with '.' or an exponent through std::strtod (a whole value, not one that underflowed
//   to 0). The text then becomes std::to_string of that integer; a refusal names the text as
//   given and the range, and cut as the runners print it (with_long_words_cut) keeps the text's
//   start.
// - with_long_words_cut: random messages (words of 0 to 1000 characters between spaces and
//   newlines, random `longest` and `kept`) equal a reference cut made word by word: words up to
//   `longest` unchanged, longer ones as their first `kept` characters and "... (N characters)",
//   so no word longer than max(longest, kept + 30); the message itself when nothing is too long.
// - within(lo, hi, open_low): random numeric texts (near the bounds, denormals, overflow and
//   underflow, hex floats) and garbage pass exactly when std::strtod reads the whole text as a
//   finite value in the interval.
// - parse_command_line: random command lines for a small CLI::App (a within() option, a
//   whole_number option, a flag; unknown options, stray arguments, missing values, values of
//   10^6 characters) return -1 exactly when every argument is good, else a nonzero code, and
//   never throw; what they print on stderr (read back from a temporary file) has no word longer
//   than 200 characters.
//
// Case k of property p for seed s is drawn from Random(s, (p << 32) + k) alone, so a failure is
// the same whatever the number of cases; the case and its input (shortened when long, with
// control characters escaped) are CAPTUREd.
//
// Environment (small defaults, so that the file takes about a second):
//   GRANLAYER_FUZZ_SCENES  scales the cases: 4 × this per property, 2 × for parse_command_line
//                          (default 100)
//   GRANLAYER_FUZZ_SEED    seed of the generator that draws them (default 1)
// e.g. `GRANLAYER_FUZZ_SCENES=5000 GRANLAYER_FUZZ_SEED=7 granlayer_stability_tests "[fuzz]"`.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>
#include <CLI/CLI.hpp>

#include "common/cli_checks.hpp"
#include "common/command_line.hpp"
#include "granlayer/core/random.hpp"
#include "support/fuzz_environment.hpp"

using granlayer::Random;
namespace programs = granlayer::programs;

namespace {

__extension__ using i128 = __int128;

std::uint64_t case_count(std::uint64_t per_scene) {
  return per_scene * granlayer::testing::fuzz_scenes();
}
using granlayer::testing::fuzz_seed;

// Independent streams of one seed, one per property (and per integer type).
enum Stream : std::uint64_t {
  number_stream = 0,
  bound_stream = 1,
  whole_long_stream = 2,
  whole_int64_stream = 3,
  whole_uint64_stream = 4,
  whole_int_stream = 5,
  cut_stream = 6,
  within_stream = 7,
  command_line_stream = 8
};
using granlayer::testing::chance;
using granlayer::testing::fuzz_stream;
std::size_t below(Random& random, std::size_t n) { return std::size_t(random.below(n)); }
template <class C>
const auto& pick(Random& random, const C& options) {
  return options[below(random, std::size(options))];
}

// Both outcomes drawn often enough for the generator to mean something (from 100 cases on).
void check_both_outcomes(std::uint64_t cases, std::uint64_t accepted) {
  if (cases < 100) return;
  CAPTURE(cases, accepted);
  CHECK(accepted >= cases / 10);
  CHECK(cases - accepted >= cases / 10);
}

// `text` for a failure report: control and non-ASCII bytes escaped, long texts shortened to
// their start and end with their length between.
std::string shown(const std::string& text) {
  auto escaped = [](const std::string& part) {
    std::string out;
    for (const char c : part) {
      const auto byte = static_cast<unsigned char>(c);
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\t') {
        out += "\\t";
      } else if (c == '\\') {
        out += "\\\\";
      } else if (byte < 0x20 || byte >= 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(byte));
        out += hex;
      } else {
        out += c;
      }
    }
    return out;
  };
  if (text.size() <= 300) return '"' + escaped(text) + '"';
  return '"' + escaped(text.substr(0, 120)) + "\" ... (" + std::to_string(text.size()) +
         " characters) ... \"" + escaped(text.substr(text.size() - 60)) + '"';
}

std::string text_of(i128 value) {
  if (value == 0) return "0";
  __extension__ using u128 = unsigned __int128;
  const bool negative = value < 0;
  u128 magnitude = negative ? u128(0) - u128(value) : u128(value);
  std::string digits;
  while (magnitude != 0) {
    digits += char('0' + int(magnitude % 10));
    magnitude /= 10;
  }
  if (negative) digits += '-';
  std::reverse(digits.begin(), digits.end());
  return digits;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The words of `text` between spaces and newlines (empty ones included).
std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> words(1);
  for (const char c : text) {
    if (c == ' ' || c == '\n') {
      words.emplace_back();
    } else {
      words.back() += c;
    }
  }
  return words;
}
std::size_t longest_word(const std::string& text) {
  std::size_t longest = 0;
  for (const std::string& word : words_of(text)) longest = std::max(longest, word.size());
  return longest;
}

// `text` read whole by std::strtod (which skips leading white space), or nothing.
std::optional<double> strtod_whole(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (end == begin || end != begin + text.size()) return std::nullopt;
  return value;
}

std::string printed(const char* format, double value) {
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}
std::string printed(const char* format, int precision, double value) {
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer, format, precision, value);
  return buffer;
}

double from_bits(std::uint64_t bits) {
  double value = 0;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}
std::uint64_t bits_of(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}
double power_of_ten(int k) { return std::strtod(("1e" + std::to_string(k)).c_str(), nullptr); }

// ---------------------------------------------------------------------------------------------
// Doubles: number_text and bound_text
// ---------------------------------------------------------------------------------------------

constexpr double max_double = std::numeric_limits<double>::max();
constexpr double min_normal = std::numeric_limits<double>::min();
constexpr double min_denormal = std::numeric_limits<double>::denorm_min();
constexpr double infinity = std::numeric_limits<double>::infinity();

const std::array edge_doubles{0.0,
                              -0.0,
                              min_denormal,
                              -min_denormal,
                              3 * min_denormal,
                              min_normal / 2,
                              min_normal / 3,
                              std::nextafter(min_normal, 0.0),
                              min_normal,
                              -min_normal,
                              max_double,
                              -max_double,
                              std::nextafter(max_double, 0.0),
                              1e-300,
                              1e300,
                              -1e-300,
                              1e-6,
                              1e-5,
                              1e-4,
                              1e15,
                              1e16,
                              9e15,
                              1e21,
                              1e22,
                              1e23,
                              0.1,
                              1.0 / 3,
                              2.0 / 3,
                              0.25,
                              4096.0,
                              9007199254740993.0,
                              1e308,
                              1e-308,
                              1e-320};

// A finite double: a random bit pattern, an edge value, a power of ten or a neighbour of one,
// or a short decimal times a power of ten (1.5e-7, 25e30).
double draw_double(Random& random) {
  const double u = random.uniform();
  if (u < 0.4) {
    for (;;) {
      const double value = from_bits(random());
      if (std::isfinite(value)) return value;
    }
  }
  if (u < 0.55) return pick(random, edge_doubles);
  const double sign = chance(random, 0.2) ? -1.0 : 1.0;
  if (u < 0.75) {
    const double power = power_of_ten(int(random.below(632)) - 323);
    if (chance(random, 0.3))
      return sign * std::nextafter(power, chance(random, 0.5) ? 0.0 : infinity);
    return sign * power;
  }
  const std::string text =
      std::to_string(1 + random.below(999)) + "e" + std::to_string(int(random.below(620)) - 320);
  return sign * std::strtod(text.c_str(), nullptr);
}

// Whether the exponent of `text` (if it has one) is plain: after 'e', an optional '-' and digits
// with no leading zero, and nothing else.
bool plain_exponent(const std::string& text) {
  const std::size_t e = text.find_first_of("eE");
  if (e == std::string::npos) return true;
  std::size_t i = e + 1;
  if (i < text.size() && text[i] == '-') ++i;
  if (i == text.size() || text[i] == '0') return false;
  return std::all_of(text.begin() + std::ptrdiff_t(i), text.end(), is_digit);
}

// ---------------------------------------------------------------------------------------------
// Whole numbers
// ---------------------------------------------------------------------------------------------

constexpr i128 huge = i128(1) << 100;  // beyond every type here: saturated magnitudes

// The integer `text` names, found without the helpers: an optional sign, then either decimal
// digits only (leading zeros allowed), read digit by digit; or a decimal number with '.' or an
// exponent (1.5e3, .5e1, 5., 2E+06), whose value is std::strtod's when that is a whole number
// and not a nonzero mantissa that underflowed to 0. Nothing for anything else: spaces, 0x and
// 0b, nan, inf, two signs, an empty mantissa or exponent. Magnitudes saturate at 2^100.
std::optional<i128> reference_integer(const std::string& text) {
  const std::size_t n = text.size();
  std::size_t i = 0;
  bool negative = false;
  if (i < n && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  const std::size_t integer_begin = i;
  while (i < n && is_digit(text[i])) ++i;
  const std::size_t integer_end = i;
  bool point = false;
  std::size_t fraction_digits = 0;
  if (i < n && text[i] == '.') {
    point = true;
    const std::size_t fraction_begin = ++i;
    while (i < n && is_digit(text[i])) ++i;
    fraction_digits = i - fraction_begin;
  }
  if (integer_end - integer_begin + fraction_digits == 0) return std::nullopt;
  const std::size_t mantissa_end = i;
  bool exponent = false;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    exponent = true;
    ++i;
    if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
    const std::size_t digits_begin = i;
    while (i < n && is_digit(text[i])) ++i;
    if (i == digits_begin) return std::nullopt;
  }
  if (i != n) return std::nullopt;
  if (!point && !exponent) {
    i128 value = 0;
    for (std::size_t k = integer_begin; k < integer_end; ++k) {
      value = std::min(huge, value * 10 + (text[k] - '0'));
    }
    return negative ? -value : value;
  }
  const double value = std::strtod(text.c_str(), nullptr);
  if (!std::isfinite(value) || value != std::floor(value)) return std::nullopt;
  const bool nonzero_mantissa =
      std::any_of(text.begin(), text.begin() + std::ptrdiff_t(mantissa_end),
                  [](char c) { return c >= '1' && c <= '9'; });
  if (value == 0 && nonzero_mantissa) return std::nullopt;  // 1e-400: not a whole number
  if (std::fabs(value) >= 0x1p100) return negative ? -huge : huge;
  return i128(value);
}

template <class T>
constexpr i128 lowest_of = i128(std::numeric_limits<T>::lowest());
template <class T>
constexpr i128 max_of = i128(std::numeric_limits<T>::max());

// An integer near where the validator decides: T's limits, lo and hi, 0, powers of ten, or a
// random 64-bit value.
template <class T>
i128 draw_target(Random& random, T lo, T hi) {
  const i128 d = i128(random.below(7)) - 3;
  switch (random.below(8)) {
    case 0:
      return lowest_of<T> + d;
    case 1:
      return max_of<T> + d;
    case 2:
      return i128(lo) + d;
    case 3:
      return i128(hi) + d;
    case 4:
      return d;
    case 5: {
      const std::uint64_t bits = random();
      return chance(random, 0.5) ? i128(static_cast<std::int64_t>(bits)) : i128(bits);
    }
    case 6: {
      i128 power = 1;
      for (std::size_t k = below(random, 21); k > 0; --k) power *= 10;
      return (chance(random, 0.3) ? -power : power) + d;
    }
    default: {
      const std::uint64_t magnitude = random() >> random.below(64);
      return chance(random, 0.3) ? -i128(magnitude) : i128(magnitude);
    }
  }
}

std::string digits_of(i128 value) { return text_of(value < 0 ? -value : value); }

// `value` in plain decimal: its sign ('+' or none when not negative, "-0" for zero at times),
// leading zeros at times (up to a thousand).
std::string plain_text(Random& random, i128 value) {
  std::string sign = value < 0 ? "-" : "";
  if (value >= 0 && chance(random, 0.2)) sign = "+";
  if (value == 0 && chance(random, 0.2)) sign = "-";
  std::string zeros;
  const double u = random.uniform();
  if (u < 0.2) zeros.assign(1 + below(random, 3), '0');
  if (u > 0.93) zeros.assign(10 + below(random, 991), '0');
  return sign + zeros + digits_of(value);
}

// `value` × 10^-shift in a form with '.' or an exponent: the point anywhere in the digits (or
// none), the exponent to match, in 'e' or 'E', with '+' or leading zeros at times; trailing
// zeros of the digits moved into the exponent at times (2000000 as 2e6).
std::string exponent_text(Random& random, i128 value, int shift) {
  std::string digits = digits_of(value);
  int power = -shift;  // value = digits × 10^power
  if (chance(random, 0.5)) {
    while (digits.size() > 1 && digits.back() == '0') {
      digits.pop_back();
      ++power;
    }
  }
  const std::size_t length = digits.size();
  std::string text = value < 0 ? "-" : (chance(random, 0.15) ? "+" : "");
  const bool with_point = chance(random, 0.6);
  std::size_t before = length;  // digits before the point
  if (with_point) {
    before = below(random, length + 1);
    text += before == 0 && chance(random, 0.5) ? "0" : digits.substr(0, before);
    text += '.';
    text += digits.substr(before);
    if (chance(random, 0.2)) text.append(below(random, 4), '0');
  } else {
    text += digits;
  }
  const long exponent = long(power) + long(length) - long(before);
  if (with_point && exponent == 0 && chance(random, 0.5)) return text;
  text += chance(random, 0.2) ? 'E' : 'e';
  if (exponent >= 0 && chance(random, 0.2)) text += '+';
  if (exponent < 0) text += '-';
  if (chance(random, 0.1)) text.append(1 + below(random, 2), '0');
  text += std::to_string(std::labs(exponent));
  return text;
}

// clang-format off
const std::array whole_specials{
    "", "+", "-", ".", "e", "e5", "1e", "1e+", "1e-", "E1", "nan", "inf", "-inf", "+inf", "NaN",
    "-nan", "infinity", "-infinity", "INF", "nan(e)", "0x10", "0x1e", "0X1E", "-0x1e", "+0x1e",
    "0x1.8p1", "0xe", "0x", "0b101", "0b1e1", "0B1", " 5", "5 ", " 2e6", "2e6 ", "\t7", "\n2e3",
    "7\n", "1 000", "1_000", "1,000", "1'000", "+-5", "-+5", "++5", "--5", "+-0", "+-2e3",
    "1e5e5", "1e400", "-1e400", "1e-400", "-1e-400", "0e-400", "0e400", "-0", "-00", "+0",
    "-0e0", "-0.0", "1.", ".5e1", "5.e0", "2e6", "2E6", "2e+6", "2e-0", "1.5", "1.5e0", "15e-1",
    "25e-1", "0.1e1", "1e-1", "00", "007", "1.0000000000000000001", "0.99999999999999999999",
    "4294967296", "2147483648", "-2147483649", "9223372036854775808", "-9223372036854775809",
    "18446744073709551616", "9.223372036854775807e18", "1.8446744073709551615e19",
    "\xd9\xa1\xd9\xa2"};
// clang-format on

std::string random_text(Random& random, const char* alphabet, std::size_t longest) {
  const std::size_t size = std::strlen(alphabet);
  std::string text(below(random, longest + 1), ' ');
  for (char& c : text) c = alphabet[below(random, size)];
  return text;
}

// A long text: thousands of leading zeros, thousands of digits, a long mantissa with an
// exponent that brings it back to 1, a tiny fraction, or garbage.
std::string long_whole_text(Random& random) {
  const std::size_t length = 200 + below(random, 3000);
  switch (random.below(6)) {
    case 0:
      return std::string(length, '0') + std::to_string(random.below(1000));
    case 1:
      return (chance(random, 0.3) ? "-" : "") + std::to_string(1 + random.below(9)) +
             random_text(random, "0123456789", length);
    case 2:
      return "1" + std::string(length, '0') + "e-" + std::to_string(length);
    case 3:
      return "0." + std::string(length, '0') + "1";
    case 4:
      return "-" + std::string(length, '0');
    default:
      return random_text(random, "0123456789+-.eExX ", length);
  }
}

// A text for whole_number<T>: the specials, garbage, long texts, and integers next to T's
// limits and lo and hi in plain decimal and in exponent forms (with a fraction at times),
// damaged now and then (a space, a sign or a prefix inserted).
template <class T>
std::string draw_whole_text(Random& random, T lo, T hi) {
  const double u = random.uniform();
  if (u < 0.12) return pick(random, whole_specials);
  if (u < 0.2) return random_text(random, "0123456789+-.eExXbB \t", 30);
  if (u < 0.25) return long_whole_text(random);
  const i128 target = draw_target(random, lo, hi);
  std::string text = u < 0.65 ? plain_text(random, target)
                              : exponent_text(random, target,
                                              chance(random, 0.25) ? 1 + int(below(random, 3)) : 0);
  if (chance(random, 0.08)) {
    static constexpr std::array damage{" ", "\t", "+", "-", "x", "0x", "0b", ".", "e"};
    text.insert(below(random, text.size() + 1), pick(random, damage));
  }
  return text;
}

template <class T>
struct WholeSetup {
  CLI::Validator validator;
  std::string range;
  T lo, hi;
};

// The validator as the runners make it: T's range, a range text only, or [lo, hi] of the
// runners' own or random ones.
template <class T>
WholeSetup<T> draw_whole_setup(Random& random) {
  constexpr T lowest = std::numeric_limits<T>::lowest(), top = std::numeric_limits<T>::max();
  const double u = random.uniform();
  if (u < 0.3) return {programs::whole_number<T>(), programs::integer_range_text<T>(), lowest, top};
  if (u < 0.4) return {programs::whole_number<T>("[T's range]"), "[T's range]", lowest, top};
  T lo = 0, hi = 0;
  if (u < 0.5) {
    lo = 1;
    hi = 4096;
  } else if (u < 0.6) {
    lo = 1;
    hi = T(std::min<i128>(100000000, max_of<T>));
  } else if (u < 0.7) {
    lo = chance(random, 0.5) ? 0 : 1;
    hi = top;
  } else {
    auto in_range = [&](i128 v) { return T(std::clamp(v, lowest_of<T>, max_of<T>)); };
    lo = in_range(draw_target<T>(random, 0, 0));
    hi = chance(random, 0.1) ? lo : in_range(draw_target<T>(random, 0, 0));
    if (hi < lo) std::swap(lo, hi);
  }
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return {programs::whole_number<T>(range, lo, hi), range, lo, hi};
}

template <class T>
void fuzz_whole_number(Stream kind) {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(4);
  std::uint64_t accepted = 0;
  for (std::uint64_t k = 0; k < cases; ++k) {
    Random random = fuzz_stream(seed, k, kind);
    const WholeSetup<T> setup = draw_whole_setup<T>(random);
    const std::string text = draw_whole_text<T>(random, setup.lo, setup.hi);
    const std::optional<i128> integer = reference_integer(text);
    const bool expected = integer && *integer >= i128(setup.lo) && *integer <= i128(setup.hi);
    const std::string shown_text = shown(text), lo = std::to_string(setup.lo),
                      hi = std::to_string(setup.hi);
    const std::string named = integer ? text_of(*integer) : std::string("(none)");
    CAPTURE(seed, k, shown_text, lo, hi, setup.range, named);
    std::string rewritten = text;
    const std::string refusal = setup.validator(rewritten);
    CAPTURE(shown(refusal));
    CHECK(refusal.empty() == expected);
    accepted += expected;
    if (refusal.empty()) {
      if (expected) CHECK(rewritten == std::to_string(T(*integer)));
    } else {
      CHECK(rewritten == text);
      CHECK(contains(refusal, setup.range));
      CHECK(contains(refusal, text));
      // As parse_command_line prints it: a long text cut, its start kept.
      const std::string cut = programs::with_long_words_cut(refusal);
      CHECK(longest_word(cut) <= 200);
      if (text.size() > 200 && text.find_first_of(" \n") == std::string::npos) {
        CHECK(contains(cut, text.substr(0, 50)));
        CHECK(cut.size() < refusal.size());
      }
    }
  }
  check_both_outcomes(cases, accepted);
}

// ---------------------------------------------------------------------------------------------
// Long words
// ---------------------------------------------------------------------------------------------

// with_long_words_cut as its comment says, made here word by word.
std::string reference_cut(const std::string& message, std::size_t longest, std::size_t kept) {
  std::string out, word;
  auto flush = [&] {
    if (word.size() > longest) {
      out += word.substr(0, kept) + "... (" + std::to_string(word.size()) + " characters)";
    } else {
      out += word;
    }
    word.clear();
  };
  for (const char c : message) {
    if (c == ' ' || c == '\n') {
      flush();
      out += c;
    } else {
      word += c;
    }
  }
  flush();
  return out;
}

// A message of up to 12 words of 0 to 1000 characters (some just around `longest`), with runs
// of spaces and newlines between, before and after; the words hold tabs, NUL and UTF-8 bytes.
std::string draw_message(Random& random, std::size_t longest) {
  static constexpr char alphabet[] =
      "abcdefghijklmnopqrstuvwxyz0123456789'.,:;()[]-+=_\t\r\0\xc3\xa9";
  auto separators = [&] {
    std::string run(1 + below(random, 3), ' ');
    for (char& c : run) c = chance(random, 0.3) ? '\n' : ' ';
    return run;
  };
  std::string message;
  if (chance(random, 0.2)) message += separators();
  const std::size_t words = below(random, 13);
  for (std::size_t w = 0; w < words; ++w) {
    if (w > 0) message += separators();
    std::size_t length = 0;
    const double u = random.uniform();
    if (u < 0.4) {
      length = below(random, 12);
    } else if (u < 0.7) {
      length = std::size_t(std::max<long>(0, long(longest) + long(below(random, 5)) - 2));
    } else {
      length = below(random, 1001);
    }
    for (std::size_t i = 0; i < length; ++i)
      message += alphabet[below(random, sizeof alphabet - 1)];
  }
  if (chance(random, 0.2)) message += separators();
  return message;
}

// ---------------------------------------------------------------------------------------------
// Intervals
// ---------------------------------------------------------------------------------------------

struct Interval {
  double lo = 0, hi = infinity;
  bool open_low = false;
};

// The runners' own intervals, or random ones (either sign, 1e-12 to 1e12 in size, a point,
// no upper bound, the whole line of doubles, from the smallest denormal).
Interval draw_interval(Random& random) {
  static constexpr std::array runner_intervals{
      Interval{0, infinity, true}, Interval{0, infinity, false}, Interval{1, 10, false},
      Interval{-1, 1, false},      Interval{0, 1e6, false},      Interval{1e-7, 1, false},
      Interval{0, 1e9, false},     Interval{0, 1e3, false},      Interval{3, 1e4, false},
      Interval{0, 1, false},       Interval{0, 1e15, false},     Interval{2, 1e6, false},
      Interval{0, 2, false},       Interval{0, 1, true}};
  const double u = random.uniform();
  if (u < 0.35) return pick(random, runner_intervals);
  if (u < 0.4) return {-max_double, max_double, chance(random, 0.5)};
  if (u < 0.45) return {min_denormal, 1, chance(random, 0.5)};
  auto end = [&] {
    if (chance(random, 0.15)) return 0.0;
    const double magnitude = 1e-12 * std::pow(1e24, random.uniform());
    return chance(random, 0.3) ? -magnitude : magnitude;
  };
  Interval interval{end(), end(), chance(random, 0.4)};
  if (chance(random, 0.05)) interval.hi = interval.lo;
  if (interval.hi < interval.lo) std::swap(interval.lo, interval.hi);
  if (chance(random, 0.2)) interval.hi = infinity;
  return interval;
}

// clang-format off
const std::array number_specials{
    "", " ", "0", "-0", "+0", "0.0", ".", "e", "1e", "1e+", "-", "+", "nan", "-nan", "NaN",
    "inf", "-inf", "+inf", "infinity", "INF", "nan(1)", "1e400", "-1e400", "1e-400", "-1e-400",
    "1e-310", "-1e-310", "4.9e-324", "2.4e-324", "2.5e-324", "2.2250738585072011e-308",
    "1.7976931348623157e308", "1.7976931348623158e308", "1.797693134862316e308", "0x1p-3",
    "0x1.8p1", "0X10", "0x", "0x1p-1074", "0x1p-1080", "1,5", "1 5", " 0.5", "0.5 ", "\t1",
    "1\n", "1e5.5", "--1", "+-1", "1..2", "0.5f", "1d0", "1e-7", "1e-08", "1e9", "1e+09",
    "\xd9\xa1"};
// clang-format on

// A double written by printf in one of its forms (%.17g, %.{1..25}g, %a, %e, %f).
std::string format_double(Random& random, double value) {
  switch (random.below(5)) {
    case 0:
      return printed("%.17g", value);
    case 1:
      return printed("%.*g", 1 + int(random.below(25)), value);
    case 2:
      return printed("%a", value);
    case 3:
      return printed("%.*e", int(random.below(20)), value);
    default:
      return std::fabs(value) < 1e30 ? printed("%.*f", int(random.below(30)), value)
                                     : printed("%.17g", value);
  }
}

// A text for within(): specials, garbage, the bounds and their neighbours, values inside and
// anywhere (1e-330 to 1e310, random bit patterns), now and then with a space, a '+', leading
// zeros or an 'E'.
std::string draw_number_text(Random& random, const Interval& interval) {
  const double u = random.uniform();
  if (u < 0.12) return pick(random, number_specials);
  if (u < 0.22) return random_text(random, "0123456789+-.eExXpPaAfFinIN \t,", 25);
  double value = 0;
  if (u < 0.55) {
    const std::array near{interval.lo,
                          interval.hi,
                          std::nextafter(interval.lo, -infinity),
                          std::nextafter(interval.lo, infinity),
                          std::nextafter(interval.hi, -infinity),
                          std::nextafter(interval.hi, infinity),
                          0.0,
                          -0.0,
                          interval.lo * (1 + 1e-12),
                          interval.hi * (1 - 1e-12)};
    value = pick(random, near);
  } else if (u < 0.7) {
    value = std::isinf(interval.hi) ? interval.lo + std::pow(10.0, 12 * random.uniform())
                                    : interval.lo + (interval.hi - interval.lo) * random.uniform();
  } else if (u < 0.85) {
    value = std::pow(10.0, -330 + 640 * random.uniform()) * (chance(random, 0.3) ? -1 : 1);
  } else {
    value = from_bits(random());
  }
  std::string text = format_double(random, value);
  if (chance(random, 0.15)) {
    switch (random.below(5)) {
      case 0:
        text = " " + text;
        break;
      case 1:
        text += " ";
        break;
      case 2:
        if (text[0] != '-') text = "+" + text;
        break;
      case 3:
        if (text[0] != '-') text = std::string(1 + below(random, 5), '0') + text;
        break;
      default:
        std::replace(text.begin(), text.end(), 'e', 'E');
    }
  }
  return text;
}

bool reference_within(const std::string& text, const Interval& interval) {
  const std::optional<double> value = strtod_whole(text);
  return value && std::isfinite(*value) &&
         (interval.open_low ? *value > interval.lo : *value >= interval.lo) &&
         *value <= interval.hi;
}

// ---------------------------------------------------------------------------------------------
// Command lines
// ---------------------------------------------------------------------------------------------

// What `run` writes on stderr (file descriptor 2), through a temporary file.
template <class Run>
std::string stderr_of(Run&& run) {
  std::FILE* file = std::tmpfile();
  REQUIRE(file != nullptr);
  std::fflush(stderr);
  const int saved = ::dup(2);
  REQUIRE(saved >= 0);
  ::dup2(::fileno(file), 2);
  run();  // must not throw
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::string text;
  std::rewind(file);
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, file)) > 0;)
    text.append(buffer, got);
  std::fclose(file);
  return text;
}

// A value of 10^6 characters: a million digits (infinite), a tiny fraction, leading zeros
// before a small number, a mantissa brought back by its exponent, or garbage.
std::string million_character_value(Random& random) {
  constexpr std::size_t length = 1000000;
  switch (random.below(5)) {
    case 0:
      return std::string(length, char('1' + random.below(9)));
    case 1:
      return "0." + std::string(length - 3, '0') + "1";
    case 2:
      return std::string(length - 1, '0') + char('1' + random.below(9));
    case 3:
      return "1" + std::string(length - 9, '0') + "e-" + std::to_string(length - 9);
    default:
      return random_text(random, "0123456789+-.eE x", length);
  }
}

struct Argument {
  std::vector<std::string> tokens;
  bool good = true;
};

// An option and its value, as two arguments or as --name=value.
Argument option_argument(Random& random, const std::string& name, const std::string& value,
                         bool good) {
  if (chance(random, 0.5)) return {{name, value}, good};
  return {{name + "=" + value}, good};
}

// Whether the command line was good (as drawn).
bool check_command_line(std::uint64_t seed, std::uint64_t k) {
  Random random = fuzz_stream(seed, k, command_line_stream);
  const Interval interval = draw_interval(random);
  std::vector<Argument> arguments;
  if (chance(random, 0.6)) {
    std::string value;
    do {
      value = chance(random, 0.15) ? million_character_value(random)
                                   : draw_number_text(random, interval);
    } while (value.empty());
    arguments.push_back(option_argument(random, "--x", value, reference_within(value, interval)));
  }
  if (chance(random, 0.5)) {
    std::string value;
    do {
      value = chance(random, 0.1) ? million_character_value(random)
                                  : draw_whole_text<long>(random, 1, 100000000);
    } while (value.empty());
    const std::optional<i128> integer = reference_integer(value);
    arguments.push_back(
        option_argument(random, "--n", value, integer && *integer >= 1 && *integer <= 100000000));
  }
  if (chance(random, 0.4)) arguments.push_back({{"--quiet"}, true});
  for (std::size_t bad = chance(random, 0.3) ? 1 + below(random, 2) : 0; bad > 0; --bad) {
    static constexpr std::array unknown{"--bogus", "--xx",  "--X",      "-z",
                                        "-qz",     "--n-x", "--quiet-x"};
    if (chance(random, 0.5)) {
      arguments.push_back({{pick(random, unknown)}, false});
    } else {
      // A stray argument (the app takes none), at times of 10^6 characters.
      std::string stray = chance(random, 0.1) ? std::string(1000000, 'a')
                                              : random_text(random, "abcxyz0123456789./", 20);
      if (stray.empty()) stray = "a";
      arguments.push_back({{stray}, false});
    }
  }
  std::shuffle(arguments.begin(), arguments.end(), random);
  // An option without its value, at the end.
  if (chance(random, 0.1)) arguments.push_back({{chance(random, 0.5) ? "--x" : "--n"}, false});

  std::vector<std::string> tokens{"granlayer-fuzz"};
  bool good = true;
  for (const Argument& argument : arguments) {
    tokens.insert(tokens.end(), argument.tokens.begin(), argument.tokens.end());
    good = good && argument.good;
  }
  std::vector<const char*> argv;
  for (const std::string& token : tokens) argv.push_back(token.c_str());
  std::vector<std::string> shown_tokens;
  for (const std::string& token : tokens) shown_tokens.push_back(shown(token));
  CAPTURE(seed, k, interval.lo, interval.hi, interval.open_low, shown_tokens, good);

  CLI::App app{"fuzz"};
  double x = 0;
  long n = 0;
  bool quiet = false;
  app.add_option("--x", x)->check(programs::within(interval.lo, interval.hi, interval.open_low));
  app.add_option("--n", n)->transform(programs::whole_number<long>("[1, 1e8]", 1, 100000000));
  app.add_flag("--quiet", quiet);

  int code = 0;
  std::string thrown;
  const std::string message = stderr_of([&] {
    try {
      code = programs::parse_command_line(app, int(argv.size()), argv.data());
    } catch (const std::exception& e) {
      thrown = e.what();
    } catch (...) {
      thrown = "(an exception that is not a std::exception)";
    }
  });
  CAPTURE(code, shown(message), shown(thrown));
  CHECK(thrown.empty());
  if (good) {
    CHECK(code == -1);
    CHECK(message.empty());
  } else {
    CHECK(code != -1);
    CHECK(code != 0);
    CHECK(longest_word(message) <= 200);
    // Only runs without a space are cut: a long value with spaces is printed whole.
    const bool spaced = std::any_of(tokens.begin(), tokens.end(), [](const std::string& token) {
      return token.find_first_of(" \n") != std::string::npos;
    });
    if (!spaced) CHECK(message.size() < 2000);
    CHECK(contains(message, "Run with --help for more information."));
  }
  return good;
}

}  // namespace

TEST_CASE("number_text reads back exactly, with a plain exponent", "[stability][fuzz]") {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(4);
  for (std::uint64_t k = 0; k < cases; ++k) {
    Random random = fuzz_stream(seed, k, number_stream);
    const double value = draw_double(random);
    const std::string text = programs::number_text(value);
    CAPTURE(seed, k, printed("%a", value), printed("%.17g", value), text);
    const std::optional<double> back = strtod_whole(text);
    REQUIRE(back.has_value());
    CHECK(bits_of(*back) == bits_of(value));
    CHECK_FALSE(contains(text, "e+"));
    CHECK(plain_exponent(text));
  }
}

TEST_CASE("bound_text reads back within 1e-9 and writes powers of ten as 1eK",
          "[stability][fuzz]") {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(4);
  for (std::uint64_t k = 0; k < cases; ++k) {
    Random random = fuzz_stream(seed, k, bound_stream);
    const double value = draw_double(random);
    const std::string text = programs::bound_text(value);
    CAPTURE(seed, k, printed("%a", value), printed("%.17g", value), text);
    const std::optional<double> back = strtod_whole(text);
    REQUIRE(back.has_value());
    CHECK(std::fabs(*back - value) <= 1e-9 * std::fabs(value));

    // An exact power of ten from 1e3 up or 1e-3 down, within what the helper promises.
    const int exponent = (chance(random, 0.5) ? 1 : -1) * (3 + int(random.below(297)));
    const double power = power_of_ten(exponent);
    CAPTURE(exponent);
    CHECK(programs::bound_text(power) == "1e" + std::to_string(exponent));
  }
}

TEST_CASE("whole_number<long> accepts exactly the integers in its range", "[stability][fuzz]") {
  fuzz_whole_number<long>(whole_long_stream);
}
TEST_CASE("whole_number<std::int64_t> accepts exactly the integers in its range",
          "[stability][fuzz]") {
  fuzz_whole_number<std::int64_t>(whole_int64_stream);
}
TEST_CASE("whole_number<std::uint64_t> accepts exactly the integers in its range",
          "[stability][fuzz]") {
  fuzz_whole_number<std::uint64_t>(whole_uint64_stream);
}
TEST_CASE("whole_number<int> accepts exactly the integers in its range", "[stability][fuzz]") {
  fuzz_whole_number<int>(whole_int_stream);
}

TEST_CASE("with_long_words_cut cuts exactly the words longer than its limit", "[stability][fuzz]") {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(4);
  for (std::uint64_t k = 0; k < cases; ++k) {
    Random random = fuzz_stream(seed, k, cut_stream);
    const bool defaults = chance(random, 0.3);
    const std::size_t longest = defaults ? 200 : below(random, 301);
    // Mostly kept <= longest, as the runners cut; at times more (the word is then kept whole).
    const std::size_t kept =
        defaults ? 60 : below(random, chance(random, 0.85) ? longest + 1 : longest + 100);
    const std::string message = draw_message(random, longest);
    const std::string out = defaults ? programs::with_long_words_cut(message)
                                     : programs::with_long_words_cut(message, longest, kept);
    const std::string expected = reference_cut(message, longest, kept);
    const std::size_t first_difference =
        std::size_t(std::mismatch(out.begin(), out.end(), expected.begin(), expected.end()).first -
                    out.begin());
    CAPTURE(seed, k, longest, kept, shown(message), shown(out), shown(expected), first_difference);
    CHECK(out.size() == expected.size());
    CHECK(first_difference == out.size());
    CHECK(longest_word(out) <= std::max(longest, kept + 30));
    if (longest_word(message) <= longest) CHECK(out == message);
  }
}

TEST_CASE("within accepts exactly the texts strtod reads whole as a finite value inside",
          "[stability][fuzz]") {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(4);
  std::uint64_t accepted = 0;
  for (std::uint64_t k = 0; k < cases; ++k) {
    Random random = fuzz_stream(seed, k, within_stream);
    const Interval interval = draw_interval(random);
    const std::string text = draw_number_text(random, interval);
    const bool expected = reference_within(text, interval);
    const CLI::Validator check = programs::within(interval.lo, interval.hi, interval.open_low);
    const std::string range = check.get_description();
    CAPTURE(seed, k, interval.lo, interval.hi, interval.open_low, range, shown(text), expected);
    std::string given = text;
    const std::string refusal = check(given);
    CAPTURE(shown(refusal));
    CHECK(refusal.empty() == expected);
    accepted += expected;
    CHECK(given == text);
    CHECK(range.front() == (interval.open_low ? '(' : '['));
    CHECK(range.back() == (std::isinf(interval.hi) ? ')' : ']'));
    if (!refusal.empty()) {
      CHECK(contains(refusal, text));
      CHECK(contains(refusal, range));
    }
  }
  check_both_outcomes(cases, accepted);
}

TEST_CASE("parse_command_line returns -1 exactly for a good command line, and never throws",
          "[stability][fuzz]") {
  const std::uint64_t seed = fuzz_seed(), cases = case_count(2);
  std::uint64_t good = 0;
  for (std::uint64_t k = 0; k < cases; ++k) good += check_command_line(seed, k);
  check_both_outcomes(cases, good);
}

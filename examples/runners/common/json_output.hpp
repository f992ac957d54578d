#pragma once
// What the runners print on standard output, made safe: a JSON object whose numbers are all
// finite (printf's nan and inf are not JSON), and a check that the output really was written.
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace granlayer::programs {

/// printf into a string, of any length.
[[gnu::format(printf, 1, 2)]] inline std::string formatted(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::va_list again;
  va_copy(again, args);
  const int size = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string text(size > 0 ? std::size_t(size) : 0, '\0');
  if (size > 0) std::vsnprintf(text.data(), text.size() + 1, format, again);
  va_end(again);
  return text;
}

/// Replaces each number of a printf-written JSON object that is not finite (nan, -nan, inf,
/// -inf, where a value starts) with null, and returns the keys whose values it replaced (an
/// array's key once). Strings are left alone.
inline std::vector<std::string> null_non_finite(std::string& json) {
  std::vector<std::string> keys;
  std::string out;
  out.reserve(json.size());
  std::string key;       // the key whose value is being read
  bool in_string = false;
  std::string string_text;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < json.size()) {
        out += json[++i];
        string_text += '?';
      } else if (c == '"') {
        in_string = false;
      } else {
        string_text += c;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      string_text.clear();
      out += c;
      continue;
    }
    if (c == ':') key = string_text;  // the string just closed was a key
    // A value starts after ':', '[' or ',' and the spaces after them.
    const bool value_start = !out.empty() && (out.back() == ' ' || out.back() == ':' ||
                                              out.back() == '[' || out.back() == ',');
    if (value_start && (c == 'n' || c == 'i' || c == '-')) {
      std::size_t j = i + (c == '-' ? 1 : 0);
      const bool nan = json.compare(j, 3, "nan") == 0;
      const bool inf = json.compare(j, 3, "inf") == 0;
      if (nan || inf) {
        out += "null";
        if (keys.empty() || keys.back() != key) keys.push_back(key);
        i = j + 2;
        continue;
      }
    }
    out += c;
  }
  json = std::move(out);
  return keys;
}

/// Prints a JSON object (one line) with its non-finite numbers as null and, when there were
/// any, a "not_finite" list naming them, so that no reader meets invalid JSON.
inline void print_json_object(std::string json) {
  const std::vector<std::string> replaced = null_non_finite(json);
  if (!replaced.empty() && !json.empty() && json.back() == '}') {
    json.pop_back();
    json += ", \"not_finite\": [";
    for (std::size_t k = 0; k < replaced.size(); ++k) {
      json += (k ? ", \"" : "\"") + replaced[k] + "\"";
    }
    json += "]}";
  }
  std::fputs(json.c_str(), stdout);
  std::fputc('\n', stdout);
}

/// Flushes standard output; on a failed write (a full disk, /dev/full, a closed pipe) says so
/// on stderr and returns false: the results did not reach their reader, and the run must not
/// exit as if they had.
inline bool stdout_written(const char* program) {
  errno = 0;
  if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return true;
  std::fprintf(stderr, "%s: writing the results to standard output failed: %s\n", program,
               errno != 0 ? std::strerror(errno) : "write error");
  return false;
}

}  // namespace granlayer::programs

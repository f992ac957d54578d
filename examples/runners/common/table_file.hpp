#pragma once
// Files the runners write whole (maps, positions, fitted windows): written to FILE.tmp and
// renamed, so FILE is either complete or untouched, and checked for writability before a long run
// starts. Numbers print as the sweep's CSV prints them.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>
#include <granlayer/core/types.hpp>

namespace granlayer::programs {

// A path given to --fields or --positions must be writable before an hour-long run starts.
inline void check_writable(const std::string& flag, const std::string& path) {
  if (std::filesystem::is_directory(path)) {
    throw ParameterError(flag, "--" + flag + ": " + path + " is a directory");
  }
  const std::string temporary = path + ".tmp";
  std::FILE* probe = std::fopen(temporary.c_str(), "w");
  if (probe == nullptr) {
    throw ParameterError(flag, "--" + flag + ": cannot write " + temporary + ": " +
                                   std::strerror(errno));
  }
  std::fclose(probe);
  std::remove(temporary.c_str());
}

/// A number as the CSV files hold it: ten significant digits, so a value read back and written
/// again is the same text.
inline std::string csv_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

/// `text` written to FILE.tmp and renamed: FILE is complete or untouched. Errors name `flag`.
inline void write_file_whole(const std::string& flag, const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  std::FILE* out = std::fopen(temporary.c_str(), "w");
  if (out == nullptr) {
    throw RuntimeError("--" + flag + ": cannot write " + temporary + ": " + std::strerror(errno));
  }
  bool ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  ok = std::fclose(out) == 0 && ok;
  if (!ok || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw RuntimeError("--" + flag + ": writing " + path + " failed: " + reason);
  }
}

// A table of numbers. Bins no sphere visited have no temperature or order: "nan", which CSV
// readers parse.
inline void write_table(const std::string& flag, const std::string& path, const char* header,
                        const std::vector<std::vector<double>>& rows) {
  std::string text = std::string(header) + "\n";
  for (const std::vector<double>& row : rows) {
    std::string line;
    for (const double x : row) {
      if (!line.empty()) line += ',';
      line += std::isnan(x) ? "nan" : csv_number(x);
    }
    text += line + "\n";
  }
  write_file_whole(flag, path, text);
}

/// Sphere centres as a CSV table x, y, z.
inline void write_positions(const std::string& flag, const std::string& path, const Matrix3X<double>& r) {
  std::vector<std::vector<double>> rows;
  for (Index i = 0; i < r.cols(); ++i) rows.push_back({r(0, i), r(1, i), r(2, i)});
  write_table(flag, path, "x,y,z", rows);
}

}  // namespace granlayer::programs

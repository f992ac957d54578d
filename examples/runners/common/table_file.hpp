#pragma once
// Files the runners write whole (maps, positions, fitted windows, scene files): written to
// FILE.partial and renamed (io/whole_file.hpp), so FILE is either complete or untouched, and
// checked for writability before a long run starts. Numbers print as the sweep's CSV prints them.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>
#include <granlayer/core/types.hpp>
#include <granlayer/io/whole_file.hpp>

namespace granlayer::programs {

// A path given to --fields or --positions must be writable before an hour-long run starts: not
// empty, not a directory, and (a regular file or none yet) creatable beside it. A link is
// checked as what it names; a device or FIFO is taken as it is (opening a FIFO to try it would
// wait for its reader).
inline void check_writable(const std::string& flag, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw ParameterError(flag, "--" + flag + ": the path is empty");
  std::error_code error;
  const fs::path target = fs::is_symlink(fs::symlink_status(path, error)) ? fs::weakly_canonical(path, error)
                                                                         : fs::path(path);
  const fs::file_status status = fs::status(target, error);
  if (fs::is_directory(status)) {
    throw ParameterError(flag, "--" + flag + ": " + path + " is a directory");
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) return;
  const std::string temporary = target.string() + ".partial";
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

/// `text` written whole (io/whole_file.hpp): FILE is complete or untouched; a link is followed,
/// a device or FIFO written to. Errors name `flag`.
inline void write_file_whole(const std::string& flag, const std::string& path, const std::string& text) {
  try {
    write_whole_file(path, text);
  } catch (const RuntimeError& error) {
    throw RuntimeError("--" + flag + ": " + error.what());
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

#pragma once
// The sweep's CSV file: what is already in it, and rows appended so that none is lost.
//
// A row is written whole, flushed and synced as soon as its point ends, so a sweep killed at any
// moment (Ctrl-C, a batch system's time limit, a crash) keeps every point it finished. The only
// damage a kill can do is a last line cut short; the next run drops that line and says so.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>

#include "sweep/sweep_points.hpp"

namespace granlayer::programs {

/// The rows of a sweep file, as fields. `path` must exist and start with this program's header.
struct SweepTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// Reads a sweep file. A last line without its line end (a run killed while writing it) is
/// ignored, and with `repair` also removed from the file; any other malformed line is an error.
inline SweepTable read_sweep_file(const std::string& path, bool repair, std::FILE* log) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParameterError("out", "cannot read '" + path + "'");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  SweepTable table;
  std::size_t start = 0, line_number = 0;
  const std::size_t expected = point_columns().size() + result_columns().size();
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    ++line_number;
    if (end == std::string::npos) {
      if (log) std::fprintf(log, "%s: line %zu was cut short (a run stopped while writing it); it is ignored%s\n",
                            path.c_str(), line_number, repair ? " and removed" : "");
      if (repair) std::filesystem::resize_file(path, start);
      break;
    }
    std::vector<std::string> fields = split_fields(std::string_view(text).substr(start, end - start));
    start = end + 1;
    if (line_number == 1) {
      table.header = std::move(fields);
      if (table.header != split_fields(csv_header())) {
        throw ParameterError("out", "'" + path + "' is not a sweep file of this version (its header "
                                    "differs from: " + csv_header() + "); give another file");
      }
      continue;
    }
    if (fields.size() != expected) {
      throw RuntimeError(path + ": line " + std::to_string(line_number) + " has " +
                         std::to_string(fields.size()) + " fields, expected " +
                         std::to_string(expected) + "; the file is damaged");
    }
    table.rows.push_back(std::move(fields));
  }
  return table;
}

/// Appends rows to a sweep file, creating it (with its header) if needed. Safe to call from
/// several threads.
class SweepWriter {
 public:
  explicit SweepWriter(const std::string& path) : path_(path) {
    const bool fresh = !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
    file_ = std::fopen(path.c_str(), "ab");
    if (!file_) throw ParameterError("out", "cannot open '" + path + "' for writing");
    if (fresh) write_line(csv_header());
  }
  SweepWriter(const SweepWriter&) = delete;
  SweepWriter& operator=(const SweepWriter&) = delete;
  ~SweepWriter() {
    if (file_) std::fclose(file_);
  }

  void append(const std::string& row) {
    const std::lock_guard lock(mutex_);
    write_line(row);
  }

 private:
  void write_line(const std::string& line) {
    const std::string whole = line + "\n";
    if (std::fwrite(whole.data(), 1, whole.size(), file_) != whole.size() || std::fflush(file_) != 0 ||
        ::fsync(::fileno(file_)) != 0) {
      throw RuntimeError("cannot write to '" + path_ + "' (disk full?)");
    }
  }

  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};

/// The keys of the points a table holds.
inline std::set<std::string> done_keys(const SweepTable& table) {
  std::set<std::string> keys;
  for (const auto& row : table.rows) keys.insert(row_key(row));
  return keys;
}

/// The keys of the points the sweep file `path` already holds: none if it is missing or empty.
/// With `repair`, a last line cut short is removed from the file (see read_sweep_file).
inline std::set<std::string> done_keys(const std::string& path, bool repair, std::FILE* log) {
  if (path.empty() || !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0) return {};
  return done_keys(read_sweep_file(path, repair, log));
}

}  // namespace granlayer::programs

#pragma once
/// \file
/// Minimal readers of the trajectory formats granlayer writes, so the tests can read frames back
/// and compare them bit for bit. They read what io::TrajectoryWriter writes and refuse (throw
/// std::runtime_error) anything else they meet; they are not general parsers of either format.

#include <array>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/io/trajectory_frame.hpp"

namespace granlayer::testing {

/// One frame as read from a file, fields under the names the frame had when written.
struct ReadFrame {
  double time = 0;
  std::int64_t step = 0;
  Vec3<double> lengths = Vec3<double>::Zero();
  Vec3<double> origin = Vec3<double>::Zero();
  std::array<bool, 3> periodic{false, false, false};
  Matrix3X<double> positions{};
  std::vector<std::string> field_names{};  ///< In column order.
  std::map<std::string, io::RealColumns> reals{};
  std::map<std::string, io::IntegerColumns> integers{};
  io::TrajectoryMetadata metadata{};
  std::string columns_line{};  ///< The Properties entry or the ITEM: ATOMS line, verbatim.
};

namespace detail {

inline void fail(const std::string& what) { throw std::runtime_error("trajectory_read: " + what); }

inline double parse_real(std::string_view text) {
  double value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size())
    fail("not a real number: '" + std::string(text) + "'");
  return value;
}

inline std::int64_t parse_integer(std::string_view text) {
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size())
    fail("not an integer: '" + std::string(text) + "'");
  return value;
}

inline std::vector<std::string> split(std::string_view text, char separator = ' ') {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(separator, begin), text.size());
    if (end > begin || separator != ' ') parts.emplace_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return parts;
}

inline bool get_line(std::istream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

/// A column set read from the file, to be filled row by row.
struct Column {
  std::string field;  ///< Field name as written ("" for id, type, species, positions).
  Index component = 0;
  bool integer = false;
};

inline void allocate(ReadFrame& frame, const std::vector<Column>& columns, Index n) {
  std::map<std::string, Index> components;
  for (const Column& column : columns)
    if (!column.field.empty())
      components[column.field] = std::max(components[column.field], column.component + 1);
  for (const Column& column : columns) {
    if (column.field.empty() || frame.reals.count(column.field) ||
        frame.integers.count(column.field))
      continue;
    frame.field_names.push_back(column.field);
    if (column.integer)
      frame.integers[column.field] = io::IntegerColumns(components[column.field], n);
    else
      frame.reals[column.field] = io::RealColumns(components[column.field], n);
  }
  frame.positions.resize(3, n);
}

inline void store(ReadFrame& frame, const Column& column, Index i, std::string_view token) {
  if (column.integer)
    frame.integers.at(column.field)(column.component, i) = parse_integer(token);
  else
    frame.reals.at(column.field)(column.component, i) = parse_real(token);
}

/// Header entries of an extended XYZ comment line: key=value or key="value with spaces".
inline std::vector<std::pair<std::string, std::string>> header_entries(std::string_view line) {
  std::vector<std::pair<std::string, std::string>> entries;
  std::size_t at = 0;
  while (at < line.size()) {
    if (line[at] == ' ') {
      ++at;
      continue;
    }
    const std::size_t equals = line.find('=', at);
    if (equals == std::string_view::npos) fail("header entry without '=': " + std::string(line));
    std::string key(line.substr(at, equals - at));
    std::size_t end = 0;
    std::string value;
    if (equals + 1 < line.size() && line[equals + 1] == '"') {
      end = line.find('"', equals + 2);
      if (end == std::string_view::npos) fail("unclosed quote in header: " + std::string(line));
      value = line.substr(equals + 2, end - equals - 2);
      ++end;
    } else {
      end = std::min(line.find(' ', equals + 1), line.size());
      value = line.substr(equals + 1, end - equals - 1);
    }
    entries.emplace_back(std::move(key), std::move(value));
    at = end;
  }
  return entries;
}

}  // namespace detail

/// Every frame of the extended XYZ file at `path`. Properties `velo` and `omega` are read back
/// under the frame's names "velocity" and "angular_velocity".
inline std::vector<ReadFrame> read_extended_xyz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::fail("cannot open " + path);
  std::vector<ReadFrame> frames;
  std::string line;
  while (detail::get_line(in, line)) {
    ReadFrame frame;
    const Index n = detail::parse_integer(line);
    if (!detail::get_line(in, line)) detail::fail("frame without header line");
    std::vector<detail::Column> columns;
    bool have_lattice = false;
    for (const auto& [key, value] : detail::header_entries(line)) {
      if (key == "Lattice") {
        const auto numbers = detail::split(value);
        if (numbers.size() != 9) detail::fail("Lattice needs 9 numbers");
        for (Index a = 0; a < 3; ++a)
          for (Index b = 0; b < 3; ++b) {
            const double v = detail::parse_real(numbers[std::size_t(3 * a + b)]);
            if (a == b)
              frame.lengths[a] = v;
            else if (v != 0.0)
              detail::fail("Lattice is not diagonal");
          }
        have_lattice = true;
      } else if (key == "Origin") {
        const auto numbers = detail::split(value);
        if (numbers.size() != 3) detail::fail("Origin needs 3 numbers");
        for (Index a = 0; a < 3; ++a) frame.origin[a] = detail::parse_real(numbers[std::size_t(a)]);
      } else if (key == "pbc") {
        const auto flags = detail::split(value);
        if (flags.size() != 3) detail::fail("pbc needs 3 flags");
        for (std::size_t a = 0; a < 3; ++a) {
          if (flags[a] != "T" && flags[a] != "F") detail::fail("pbc flag is not T or F");
          frame.periodic[a] = flags[a] == "T";
        }
      } else if (key == "Time") {
        frame.time = detail::parse_real(value);
      } else if (key == "Timestep") {
        frame.step = detail::parse_integer(value);
      } else if (key == "Properties") {
        frame.columns_line = "Properties=" + value;
        const auto parts = detail::split(value, ':');
        if (parts.size() % 3 != 0) detail::fail("Properties is not name:type:count triplets");
        for (std::size_t p = 0; p < parts.size(); p += 3) {
          std::string name = parts[p];
          const std::string& type = parts[p + 1];
          const Index count = detail::parse_integer(parts[p + 2]);
          if (p == 0 && (name != "species" || type != "S" || count != 1))
            detail::fail("first property is not species:S:1");
          if (p == 3 && (name != "pos" || type != "R" || count != 3))
            detail::fail("second property is not pos:R:3");
          if (type != "R" && type != "I" && p > 0) detail::fail("property type " + type);
          if (p < 6) name.clear();
          if (name == "velo") name = "velocity";
          if (name == "omega") name = "angular_velocity";
          for (Index c = 0; c < count; ++c) columns.push_back({name, c, type == "I"});
        }
      } else {
        frame.metadata.emplace_back(key, value);
      }
    }
    if (!have_lattice || columns.size() < 4) detail::fail("header lacks Lattice or Properties");
    detail::allocate(frame, columns, n);
    for (Index i = 0; i < n; ++i) {
      if (!detail::get_line(in, line)) detail::fail("frame ends early");
      const auto tokens = detail::split(line);
      if (tokens.size() != columns.size()) detail::fail("row has the wrong number of columns");
      if (tokens[0] != "X") detail::fail("species is not X");
      for (Index a = 0; a < 3; ++a)
        frame.positions(a, i) = detail::parse_real(tokens[std::size_t(1 + a)]);
      for (std::size_t c = 4; c < columns.size(); ++c)
        detail::store(frame, columns[c], i, tokens[c]);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

/// Every frame of the LAMMPS dump at `path`. A dump does not say which columns are integers:
/// the fields named in `integer_fields` are read as integers, all others as reals. Columns vx vy
/// vz, omegax omegay omegaz, fx fy fz and name_x name_y name_z are read back as the 3-vector
/// fields "velocity", "angular_velocity", "force" and `name`.
inline std::vector<ReadFrame> read_lammps_dump(const std::string& path,
                                               const std::set<std::string>& integer_fields = {}) {
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::fail("cannot open " + path);
  std::vector<ReadFrame> frames;
  ReadFrame frame;
  Index n = -1;
  std::string line;
  bool have_line = detail::get_line(in, line);
  while (have_line) {
    if (line == "ITEM: TIME") {
      if (!detail::get_line(in, line)) detail::fail("TIME without value");
      frame.time = detail::parse_real(line);
    } else if (line == "ITEM: TIMESTEP") {
      if (!detail::get_line(in, line)) detail::fail("TIMESTEP without value");
      frame.step = detail::parse_integer(line);
    } else if (line == "ITEM: NUMBER OF ATOMS") {
      if (!detail::get_line(in, line)) detail::fail("NUMBER OF ATOMS without value");
      n = detail::parse_integer(line);
    } else if (line.rfind("ITEM: BOX BOUNDS ", 0) == 0) {
      const auto flags = detail::split(std::string_view(line).substr(17));
      if (flags.size() != 3) detail::fail("BOX BOUNDS needs 3 flags");
      for (std::size_t a = 0; a < 3; ++a) {
        if (flags[a] != "pp" && flags[a] != "ff") detail::fail("box flag " + flags[a]);
        frame.periodic[a] = flags[a] == "pp";
      }
      for (Index a = 0; a < 3; ++a) {
        if (!detail::get_line(in, line)) detail::fail("BOX BOUNDS ends early");
        const auto bounds = detail::split(line);
        if (bounds.size() != 2) detail::fail("box bounds need lo and hi");
        frame.origin[a] = detail::parse_real(bounds[0]);
        frame.lengths[a] = detail::parse_real(bounds[1]) - frame.origin[a];
      }
    } else if (line == "ITEM: METADATA") {
      while ((have_line = detail::get_line(in, line)) && line.rfind("ITEM:", 0) != 0) {
        const auto equals = line.find('=');
        if (equals == std::string::npos) detail::fail("metadata line without '='");
        frame.metadata.emplace_back(line.substr(0, equals), line.substr(equals + 1));
      }
      continue;  // `line` is the next ITEM already
    } else if (line.rfind("ITEM: ATOMS ", 0) == 0) {
      if (n < 0) detail::fail("ATOMS before NUMBER OF ATOMS");
      frame.columns_line = line;
      const auto names = detail::split(std::string_view(line).substr(12));
      if (names.size() < 5 || names[0] != "id" || names[1] != "type" || names[2] != "x" ||
          names[3] != "y" || names[4] != "z")
        detail::fail("ATOMS does not start with id type x y z");
      std::vector<detail::Column> columns(5);
      static const std::map<std::string, std::pair<std::string, Index>> known{
          {"vx", {"velocity", 0}},
          {"vy", {"velocity", 1}},
          {"vz", {"velocity", 2}},
          {"omegax", {"angular_velocity", 0}},
          {"omegay", {"angular_velocity", 1}},
          {"omegaz", {"angular_velocity", 2}},
          {"fx", {"force", 0}},
          {"fy", {"force", 1}},
          {"fz", {"force", 2}}};
      for (std::size_t c = 5; c < names.size(); ++c) {
        std::string field = names[c];
        Index component = 0;
        if (const auto it = known.find(field); it != known.end()) {
          std::tie(field, component) = it->second;
        } else if (field.size() > 2 && field[field.size() - 2] == '_' &&
                   (field.back() == 'x' || field.back() == 'y' || field.back() == 'z')) {
          component = field.back() - 'x';
          field.resize(field.size() - 2);
        }
        columns.push_back({field, component, integer_fields.count(field) > 0});
      }
      detail::allocate(frame, columns, n);
      for (Index i = 0; i < n; ++i) {
        if (!detail::get_line(in, line)) detail::fail("frame ends early");
        const auto tokens = detail::split(line);
        if (tokens.size() != columns.size()) detail::fail("row has the wrong number of columns");
        if (detail::parse_integer(tokens[0]) != i + 1) detail::fail("ids are not 1 ... N in order");
        if (tokens[1] != "1") detail::fail("type is not 1");
        for (Index a = 0; a < 3; ++a)
          frame.positions(a, i) = detail::parse_real(tokens[std::size_t(2 + a)]);
        for (std::size_t c = 5; c < columns.size(); ++c)
          detail::store(frame, columns[c], i, tokens[c]);
      }
      frames.push_back(std::move(frame));
      frame = ReadFrame{};
      n = -1;
    } else {
      detail::fail("unexpected line: '" + line + "'");
    }
    have_line = detail::get_line(in, line);
  }
  if (n >= 0) detail::fail("last frame has no ATOMS section");
  return frames;
}

}  // namespace granlayer::testing

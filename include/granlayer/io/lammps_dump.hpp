#pragma once
/// \file
/// Frames as a LAMMPS text dump (the layout of `dump custom` with `dump_modify time yes`), as
/// OVITO, ASE and VMD read it.
///
///     ITEM: TIME
///     12.5
///     ITEM: TIMESTEP
///     4000
///     ITEM: NUMBER OF ATOMS
///     2
///     ITEM: BOX BOUNDS pp pp ff
///     0 40
///     0 40
///     0 1.75
///     ITEM: METADATA
///     seed=42
///     ITEM: ATOMS id type x y z vx vy vz psi8 cell
///     1 1 1.25 3.5 0.5 0.1 -0.2 0.3 0.71 17
///     ...
///
/// - `BOX BOUNDS` gives lo and hi per axis, flagged `pp` when the axis wraps and `ff` (fixed
///   walls, the plates) when it does not; OVITO takes `pp` as periodic and anything else as not.
/// - `TIME` comes before `TIMESTEP`, where LAMMPS puts it; OVITO reads it as the attribute Time.
///   The step must be >= 0: readers parse it as unsigned.
/// - Metadata has no place in the LAMMPS format. It goes into an `ITEM: METADATA` section of
///   key=value lines (only when there is metadata): OVITO skips ITEM sections it does not know
///   (up to the next `ITEM:` line) and ASE's reader skips lines it does not recognise. Readers
///   that expect the sections in fixed order (MDAnalysis) need a writer without metadata; the
///   extended XYZ header holds the same entries.
/// - Columns: `id` (1 … N, in the order of the positions) and `type` (1), then x y z, then the
///   fields in order. A real 3-vector "velocity" is vx vy vz, "angular_velocity" is omegax omegay
///   omegaz, "force" is fx fy fz (the names OVITO maps to Velocity, Angular Velocity, Force);
///   any other 3-vector `name` is name_x name_y name_z, a scalar keeps its name ("radius" and
///   "diameter" set OVITO's Radius).
/// - Numbers are written in their shortest form that reads back to the same double.

#include <algorithm>
#include <istream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/io/detail/number_text.hpp"
#include "granlayer/io/trajectory_frame.hpp"

namespace granlayer::io {

/// The dump columns `field` is written in (see the file comment).
inline std::vector<std::string> lammps_dump_columns(const TrajectoryField& field) {
  if (field.components() == 1) return {field.name};
  if (!field.is_integer()) {
    if (field.name == "velocity") return {"vx", "vy", "vz"};
    if (field.name == "angular_velocity") return {"omegax", "omegay", "omegaz"};
    if (field.name == "force") return {"fx", "fy", "fz"};
  }
  return {field.name + "_x", field.name + "_y", field.name + "_z"};
}

/// The `ITEM: ATOMS ...` line of `frame`, without the line break. Throws ParameterError
/// ("field") when two columns would get the same name, ignoring case as OVITO does.
inline std::string lammps_dump_atoms_line(const TrajectoryFrame& frame) {
  std::string line = "ITEM: ATOMS id type x y z";
  std::vector<std::string> taken{"id", "type", "x", "y", "z"};
  for (const TrajectoryField& field : frame.fields) {
    for (const std::string& column : lammps_dump_columns(field)) {
      const std::string lower = detail::lowercase(column);
      if (std::find(taken.begin(), taken.end(), lower) != taken.end()) {
        throw ParameterError("field", "granlayer: trajectory field '" + field.name +
                                          "' would be written as LAMMPS dump column '" + column +
                                          "', which another column already has");
      }
      taken.push_back(lower);
      line += ' ';
      line += column;
    }
  }
  return line;
}

/// Appends `frame` as one dump frame to `out`, with `run_metadata` and then the frame's own
/// metadata in its METADATA section. Throws ParameterError if the frame does not validate or a
/// metadata key appears in both lists.
inline void append_lammps_dump_frame(std::string& out, const TrajectoryFrame& frame,
                                     const TrajectoryMetadata& run_metadata = {}) {
  frame.validate();
  const std::string atoms_line = lammps_dump_atoms_line(frame);
  out += "ITEM: TIME\n";
  detail::append_number(out, frame.time);
  out += "\nITEM: TIMESTEP\n";
  detail::append_number(out, frame.step);
  out += "\nITEM: NUMBER OF ATOMS\n";
  detail::append_number(out, frame.particle_count());
  out += "\nITEM: BOX BOUNDS";
  for (std::size_t a = 0; a < 3; ++a) out += frame.periodic[a] ? " pp" : " ff";
  out += '\n';
  for (Index a = 0; a < 3; ++a) {
    detail::append_number(out, frame.origin[a]);
    out += ' ';
    detail::append_number(out, frame.origin[a] + frame.lengths[a]);
    out += '\n';
  }
  detail::require_run_metadata(run_metadata, frame);
  if (!run_metadata.empty() || !frame.metadata.empty()) {
    out += "ITEM: METADATA\n";
    for (const TrajectoryMetadata* list : {&run_metadata, &frame.metadata})
      for (const auto& [key, value] : *list) {
        out += key;
        out += '=';
        out += value;
        out += '\n';
      }
  }
  out += atoms_line;
  out += '\n';
  for (Index i = 0; i < frame.particle_count(); ++i) {
    detail::append_number(out, i + 1);
    out += " 1";
    detail::append_particle_columns(out, frame, i);
    out += '\n';
  }
}

/// What every frame of one file must share: the particle count and the ATOMS line.
inline std::string lammps_dump_layout(const TrajectoryFrame& frame) {
  return detail::number_text(frame.particle_count()) + ' ' + lammps_dump_atoms_line(frame);
}

/// The layout of the first frame in `in`, in the form `lammps_dump_layout` gives, or "" when
/// `in` holds no complete frame header.
inline std::string lammps_dump_layout_of(std::istream& in) {
  std::string line;
  std::string count;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      if (!std::getline(in, count)) return "";
      const auto first = count.find_first_not_of(" \t");
      const auto last = count.find_last_not_of(" \t\r");
      if (first == std::string::npos) return "";
      count = count.substr(first, last - first + 1);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      if (count.empty()) return "";
      const auto last = line.find_last_not_of(" \t\r");
      return count + ' ' + line.substr(0, last + 1);
    }
  }
  return "";
}

}  // namespace granlayer::io

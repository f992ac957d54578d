#pragma once
/// \file
/// Frames as extended XYZ, the text format OVITO and ASE (`ase.io.read(path, index=":")`) read.
///
/// One frame is: the particle count; one header line of key=value pairs; one line per particle.
///
///     2
///     Lattice="40 0 0 0 40 0 0 0 1.75" Properties=species:S:1:pos:R:3:velo:R:3:psi8:R:1:cell:I:1 Time=12.5 Timestep=4000 pbc="T T F" seed=42
///     X 1.25 3.5 0.5 0.1 -0.2 0.3 0.71 17
///     X ...
///
/// - `Lattice` holds the three cell vectors one after the other (Fortran order of the 3×3 matrix
///   whose columns are the vectors): here a diagonal box. A nonzero origin is written as
///   `Origin="ox oy oz"` (OVITO reads it; ASE keeps it in `atoms.info`).
/// - `pbc` gives the periodic axes as T/F; without it both readers would take all three periodic.
/// - `Properties` lists name:type:columns, type R (real), I (integer) or S (string). Every
///   particle has species `X`, ASE's dummy element (ASE needs a known symbol; OVITO gives type X
///   radius 0.5 unless the frame has a "radius" field).
/// - Field names are written as given, except that a real 3-vector "velocity" becomes `velo`
///   and "angular_velocity" becomes `omega`: the names OVITO maps to its Velocity and Angular
///   Velocity properties. (OVITO also maps `radius`, `force`, `spin` (a scalar), `id`, `mass`.)
///   ASE 3.22 keeps every extra column in `atoms.arrays[name]` (`atoms.arrays["velo"]`);
///   `atoms.get_velocities()` reads momenta, which we do not write, and gives zeros.
/// - `Time` and `Timestep` are the frame's time and step (OVITO's attribute names, the same as
///   its LAMMPS reader gives), then the metadata. Values that are not plain words or numbers are
///   quoted; ASE turns numeric values into numbers and T/F into booleans.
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

/// The name `field` gets in the Properties list (see the file comment).
inline std::string extended_xyz_property_name(const TrajectoryField& field) {
  if (!field.is_integer() && field.components() == 3) {
    if (field.name == "velocity") return "velo";
    if (field.name == "angular_velocity") return "omega";
  }
  return field.name;
}

namespace detail {

/// A header value as it must appear: bare if it is a plain word or number, else in double quotes
/// (ASE also splits bare values on ',' and treats brackets and quotes as delimiters).
inline void append_header_value(std::string& out, std::string_view value) {
  const bool plain = !value.empty() && std::all_of(value.begin(), value.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '+' || c == '-';
  });
  if (plain) {
    out += value;
  } else {
    out += '"';
    out += value;
    out += '"';
  }
}

}  // namespace detail

/// The `Properties=...` entry of `frame`'s header. Throws ParameterError ("field") when two
/// columns would get the same name, ignoring case as OVITO does ("pos" and "species" are taken).
inline std::string extended_xyz_properties(const TrajectoryFrame& frame) {
  std::string properties = "Properties=species:S:1:pos:R:3";
  std::vector<std::string> taken{"species", "pos"};
  for (const TrajectoryField& field : frame.fields) {
    const std::string name = extended_xyz_property_name(field);
    const std::string lower = detail::lowercase(name);
    if (std::find(taken.begin(), taken.end(), lower) != taken.end()) {
      throw ParameterError("field", "granlayer: trajectory field '" + field.name +
                                        "' would be written as extended XYZ property '" + name +
                                        "', which another column already has");
    }
    taken.push_back(lower);
    properties += ':';
    properties += name;
    properties += field.is_integer() ? ":I:" : ":R:";
    detail::append_number(properties, field.components());
  }
  return properties;
}

/// Appends `frame` as one extended XYZ frame to `out`, with `run_metadata` and then the frame's
/// own metadata in the header. Throws ParameterError if the frame does not validate or a
/// metadata key appears in both lists.
inline void append_extended_xyz_frame(std::string& out, const TrajectoryFrame& frame,
                                      const TrajectoryMetadata& run_metadata = {}) {
  frame.validate();
  const std::string properties = extended_xyz_properties(frame);
  detail::append_number(out, frame.particle_count());
  out += "\nLattice=\"";
  for (Index a = 0; a < 3; ++a)
    for (Index b = 0; b < 3; ++b) {
      if (a + b > 0) out += ' ';
      detail::append_number(out, a == b ? frame.lengths[a] : 0.0);
    }
  out += '"';
  if (!frame.origin.isZero(0.0)) {
    out += " Origin=\"";
    for (Index a = 0; a < 3; ++a) {
      if (a > 0) out += ' ';
      detail::append_number(out, frame.origin[a]);
    }
    out += '"';
  }
  out += ' ';
  out += properties;
  out += " Time=";
  detail::append_number(out, frame.time);
  out += " Timestep=";
  detail::append_number(out, frame.step);
  out += " pbc=\"";
  for (std::size_t a = 0; a < 3; ++a) {
    if (a > 0) out += ' ';
    out += frame.periodic[a] ? 'T' : 'F';
  }
  out += '"';
  detail::require_run_metadata(run_metadata, frame);
  for (const TrajectoryMetadata* list : {&run_metadata, &frame.metadata})
    for (const auto& [key, value] : *list) {
      out += ' ';
      out += key;
      out += '=';
      detail::append_header_value(out, value);
    }
  out += '\n';
  for (Index i = 0; i < frame.particle_count(); ++i) {
    out += 'X';
    detail::append_particle_columns(out, frame, i);
    out += '\n';
  }
}

/// What every frame of one file must share: the particle count and the Properties entry.
inline std::string extended_xyz_layout(const TrajectoryFrame& frame) {
  return detail::number_text(frame.particle_count()) + ' ' + extended_xyz_properties(frame);
}

/// The layout of the first frame in `in`, in the form `extended_xyz_layout` gives, or "" when
/// `in` holds no frame header.
inline std::string extended_xyz_layout_of(std::istream& in) {
  std::string count;
  std::string header;
  if (!std::getline(in, count) || !std::getline(in, header)) return "";
  const auto begin = header.find("Properties=");
  if (begin == std::string::npos) return "";
  const auto end = header.find_first_of(" \t", begin);
  const auto first = count.find_first_not_of(" \t");
  const auto last = count.find_last_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return count.substr(first, last - first + 1) + ' ' +
         header.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

}  // namespace granlayer::io

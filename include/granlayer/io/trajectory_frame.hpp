#pragma once
/// \file
/// One frame of a trajectory: the box, the sphere centres and any per-particle fields, ready for
/// a writer (extended XYZ or LAMMPS dump) to put on disk.
///
/// Box convention. The box is the orthogonal cell [origin, origin + lengths], origin (0, 0, 0)
/// unless set: `Slab::lengths()` is (lx, ly, height) with the plates at z = 0 and z = height, and
/// `PeriodicBox::lengths()` is (lx, ly, lz) with every axis wrapping over [0, l). Positions are
/// written as given, not folded into the box.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/io/detail/number_text.hpp"

namespace granlayer::io {

/// Real per-particle values: one row per component (1 or 3), one column per particle.
using RealColumns = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;

/// Integer per-particle values (cell or slot indices, periodic images): rows and columns as
/// RealColumns.
using IntegerColumns = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>;

/// Ordered key/value strings written into every frame's header (scene parameters, seed,
/// library version, per-frame measurements).
using TrajectoryMetadata = std::vector<std::pair<std::string, std::string>>;

/// One named per-particle quantity: a scalar (1 component) or a 3-vector per particle.
struct TrajectoryField {
  std::string name{};                                  ///< Column name: letters, digits, '_'.
  std::variant<RealColumns, IntegerColumns> values{};  ///< components × particles.

  [[nodiscard]] bool is_integer() const { return std::holds_alternative<IntegerColumns>(values); }
  [[nodiscard]] Index components() const {
    return std::visit([](const auto& v) { return Index(v.rows()); }, values);
  }
  [[nodiscard]] Index particle_count() const {
    return std::visit([](const auto& v) { return Index(v.cols()); }, values);
  }
};

namespace detail {

inline bool is_column_name(std::string_view name) {
  if (name.empty() || (name.front() >= '0' && name.front() <= '9')) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

inline std::string lowercase(std::string_view text) {
  std::string lower(text);
  for (char& c : lower)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return lower;
}

/// Throws ParameterError, naming `parameter`, unless `name` is a column name every reader
/// accepts: ASE and OVITO split the header on ':' '=' and white space, LAMMPS dumps on white
/// space, so only letters, digits and underscores are safe.
inline void require_column_name(std::string_view parameter, std::string_view name) {
  if (!is_column_name(name)) {
    throw ParameterError(parameter, "granlayer: trajectory " + std::string(parameter) + " name '" +
                                        std::string(name) +
                                        "' is not a valid column name; allowed: letters, digits "
                                        "and underscores, not starting with a digit");
  }
}

/// Header keys the formats give a meaning of their own; OVITO matches them in any case.
inline bool is_reserved_key(std::string_view key) {
  static constexpr std::array<std::string_view, 7> reserved{
      "lattice", "properties", "pbc", "origin", "cell_origin", "time", "timestep"};
  const std::string lower = lowercase(key);
  return std::find(reserved.begin(), reserved.end(), lower) != reserved.end();
}

/// Throws ParameterError unless `key` is a column name, not reserved, and `value` fits on one
/// header line: no line break, and no '"' or '\\', which OVITO's extended XYZ parser cannot escape.
inline void require_metadata_entry(std::string_view key, std::string_view value) {
  require_column_name("metadata", key);
  if (is_reserved_key(key)) {
    throw ParameterError("metadata", "granlayer: trajectory metadata key '" + std::string(key) +
                                         "' is reserved (Lattice, Properties, pbc, Origin, "
                                         "cell_origin, Time, Timestep are written by the format)");
  }
  if (value.find_first_of("\n\r\"\\") != std::string_view::npos) {
    throw ParameterError("metadata", "granlayer: trajectory metadata value of '" +
                                         std::string(key) +
                                         "' holds a line break, '\"' or '\\'; none is allowed");
  }
}

}  // namespace detail

/// One frame: simulated time, step count, box, positions, named per-particle fields and
/// metadata. An aggregate: `TrajectoryFrame{.time = t, .step = n, .positions = r}`, then
/// `set_box(geometry)` and the `add_*` calls.
struct TrajectoryFrame {
  double time = 0;                                  ///< Simulated time (time units), finite.
  std::int64_t step = 0;                            ///< Events or time steps so far, >= 0.
  Vec3<double> lengths = Vec3<double>::Zero();      ///< Box sides (length units), > 0.
  Vec3<double> origin = Vec3<double>::Zero();       ///< Lowest corner of the box.
  std::array<bool, 3> periodic{true, true, false};  ///< Which axes wrap (a slab by default).
  Matrix3X<double> positions{};                     ///< Sphere centres, 3 × N.
  std::vector<TrajectoryField> fields{};            ///< Per-particle columns, in file order.
  TrajectoryMetadata metadata{};                    ///< Per-frame header entries.

  /// Number of particles N.
  [[nodiscard]] Index particle_count() const { return positions.cols(); }

  /// Takes lengths and periodic axes from `geometry` (origin 0: see the file comment).
  template <Geometry G>
  TrajectoryFrame& set_box(const G& geometry) {
    lengths = geometry.lengths().template cast<double>();
    origin.setZero();
    periodic = G::periodic;
    return *this;
  }

  /// Adds a real scalar per particle (any Eigen vector or array of N values, e.g. `|ψ8_i|`).
  template <class D>
  TrajectoryFrame& add_scalar(std::string name, const Eigen::DenseBase<D>& values) {
    return add_columns<RealColumns>(std::move(name), values, 1);
  }
  TrajectoryFrame& add_scalar(std::string name, const std::vector<double>& values) {
    return add_scalar(std::move(name),
                      Eigen::Map<const ArrayX<double>>(values.data(), Index(values.size())));
  }

  /// Adds a real 3-vector per particle (3 × N, e.g. "velocity", "angular_velocity").
  template <class D>
  TrajectoryFrame& add_vector(std::string name, const Eigen::DenseBase<D>& values) {
    return add_columns<RealColumns>(std::move(name), values, 3);
  }

  /// Adds an integer scalar per particle (N values of any integer type, e.g. a cell index).
  template <class D>
  TrajectoryFrame& add_integer(std::string name, const Eigen::DenseBase<D>& values) {
    return add_columns<IntegerColumns>(std::move(name), values, 1);
  }
  template <std::integral I>
  TrajectoryFrame& add_integer(std::string name, const std::vector<I>& values) {
    return add_integer(std::move(name), Eigen::Map<const Eigen::Array<I, 1, Eigen::Dynamic>>(
                                            values.data(), Index(values.size())));
  }

  /// Adds an integer 3-vector per particle (3 × N, e.g. periodic image counts).
  template <class D>
  TrajectoryFrame& add_integer_vector(std::string name, const Eigen::DenseBase<D>& values) {
    return add_columns<IntegerColumns>(std::move(name), values, 3);
  }

  /// Adds a per-frame header entry; numbers are written so that they read back exactly, and
  /// booleans as T or F (extended XYZ's spelling, which ASE reads as a bool).
  TrajectoryFrame& add_metadata(std::string key, std::string value) {
    detail::require_metadata_entry(key, value);
    metadata.emplace_back(std::move(key), std::move(value));
    return *this;
  }
  template <class T>
  requires std::is_arithmetic_v<T> TrajectoryFrame& add_metadata(std::string key, T value) {
    if constexpr (std::is_same_v<T, bool>)
      return add_metadata(std::move(key), std::string(value ? "T" : "F"));
    else
      return add_metadata(std::move(key), detail::number_text(value));
  }

  /// The field called `name`, or nullptr.
  [[nodiscard]] const TrajectoryField* find(std::string_view name) const {
    for (const TrajectoryField& field : fields)
      if (field.name == name) return &field;
    return nullptr;
  }

  /// Throws ParameterError naming what is wrong: a box side not positive and finite, a time not
  /// finite, a negative step, a field whose particle count differs from the positions', two
  /// fields or two metadata keys of the same name (OVITO does not tell case apart), a bad key.
  void validate() const {
    static constexpr std::array<std::string_view, 3> sides{"lx", "ly", "lz"};
    for (std::size_t a = 0; a < 3; ++a) {
      require_positive(sides[a], lengths[Index(a)]);
      if (!std::isfinite(origin[Index(a)]))
        throw ParameterError("origin", "granlayer: trajectory box origin is not finite");
    }
    if (!std::isfinite(time))
      throw ParameterError("time", "granlayer: trajectory frame time is not finite");
    if (step < 0) {
      throw ParameterError("step", "granlayer: trajectory frame step = " + std::to_string(step) +
                                       " is negative; allowed: >= 0");
    }
    std::vector<std::string> names;
    for (const TrajectoryField& field : fields) {
      detail::require_column_name("field", field.name);
      if (field.particle_count() != particle_count()) {
        throw ParameterError("field", "granlayer: trajectory field '" + field.name + "' has " +
                                          std::to_string(field.particle_count()) +
                                          " values, the frame has " +
                                          std::to_string(particle_count()) + " particles");
      }
      if (field.components() != 1 && field.components() != 3) {
        throw ParameterError("field", "granlayer: trajectory field '" + field.name + "' has " +
                                          std::to_string(field.components()) +
                                          " components; allowed: 1 or 3");
      }
      names.push_back(detail::lowercase(field.name));
    }
    require_unique(names, "field");
    names.clear();
    for (const auto& [key, value] : metadata) {
      detail::require_metadata_entry(key, value);
      names.push_back(detail::lowercase(key));
    }
    require_unique(names, "metadata");
  }

 private:
  template <class Target, class D>
  TrajectoryFrame& add_columns(std::string name, const Eigen::DenseBase<D>& values,
                               Index components) {
    using Scalar = typename D::Scalar;
    if constexpr (std::is_same_v<Target, IntegerColumns>) {
      static_assert(std::is_integral_v<Scalar>, "add_integer takes integer values");
    } else {
      static_assert(std::is_arithmetic_v<Scalar>, "add_scalar and add_vector take real values");
    }
    detail::require_column_name("field", name);
    const bool scalar_shape = values.rows() == 1 || values.cols() == 1;
    if (components == 1 ? !scalar_shape : values.rows() != 3) {
      throw ParameterError("field", "granlayer: trajectory field '" + name + "' is " +
                                        std::to_string(values.rows()) + " × " +
                                        std::to_string(values.cols()) + "; expected " +
                                        (components == 1 ? "N values" : "3 × N"));
    }
    const Index n = components == 1 ? Index(values.size()) : Index(values.cols());
    Target columns(components, n);
    // Element by element: takes Eigen arrays, matrices and expressions of any storage order.
    for (Index i = 0; i < n; ++i)
      for (Index c = 0; c < components; ++c) {
        const Scalar v = components == 3      ? values.derived().coeff(c, i)
                         : values.rows() == 1 ? values.derived().coeff(0, i)
                                              : values.derived().coeff(i, 0);
        columns(c, i) = static_cast<typename Target::Scalar>(v);
      }
    fields.push_back({std::move(name), std::move(columns)});
    return *this;
  }

  static void require_unique(std::vector<std::string> names, std::string_view what) {
    std::sort(names.begin(), names.end());
    const auto twin = std::adjacent_find(names.begin(), names.end());
    if (twin != names.end()) {
      throw ParameterError(what, "granlayer: trajectory " + std::string(what) + " name '" + *twin +
                                     "' appears twice (names are compared ignoring case)");
    }
  }
};

namespace detail {

/// Throws ParameterError unless every entry of `run_metadata` is valid and none shares its key
/// with an entry of `frame`'s own metadata.
inline void require_run_metadata(const TrajectoryMetadata& run_metadata,
                                 const TrajectoryFrame& frame) {
  for (const auto& [key, value] : run_metadata) {
    require_metadata_entry(key, value);
    for (const auto& entry : frame.metadata) {
      if (lowercase(entry.first) == lowercase(key)) {
        throw ParameterError("metadata", "granlayer: trajectory metadata key '" + key +
                                             "' is given both for the run and for the frame");
      }
    }
  }
}

// Particle i's row after its leading columns: the position, then every field, each value
// after a space, in the fields' order (both formats lay their rows out so).
inline void append_particle_columns(std::string& out, const TrajectoryFrame& frame, Index i) {
  for (Index a = 0; a < 3; ++a) {
    out += ' ';
    append_number(out, frame.positions(a, i));
  }
  for (const TrajectoryField& field : frame.fields) {
    std::visit(
        [&](const auto& values) {
          for (Index c = 0; c < values.rows(); ++c) {
            out += ' ';
            append_number(out, values(c, i));
          }
        },
        field.values);
  }
}

}  // namespace detail

}  // namespace granlayer::io

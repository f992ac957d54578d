#pragma once
/// \file
/// A trajectory file: frames written one after another in extended XYZ or LAMMPS dump format,
/// the format chosen from the file name, with checks that a reader will not trip on the result.
///
///     io::TrajectoryWriter out("run.xyz", {.append = resumed, .metadata = {{"seed", "42"}}});
///     io::TrajectoryFrame frame{.time = t, .step = events, .positions = engine.positions()};
///     frame.set_box(slab).add_vector("velocity", engine.velocities());
///     out.write(frame);

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "granlayer/core/error.hpp"
#include "granlayer/io/extended_xyz.hpp"
#include "granlayer/io/lammps_dump.hpp"
#include "granlayer/io/trajectory_frame.hpp"

namespace granlayer::io {

/// The file formats a TrajectoryWriter writes.
enum class TrajectoryFormat {
  extended_xyz,  ///< Extended XYZ (OVITO, ASE): extended_xyz.hpp.
  lammps_dump,   ///< LAMMPS text dump (OVITO, ASE, VMD): lammps_dump.hpp.
};

/// The format's name, for messages.
[[nodiscard]] inline std::string_view format_name(TrajectoryFormat format) {
  return format == TrajectoryFormat::extended_xyz ? "extended XYZ" : "LAMMPS dump";
}

/// The format a file name asks for, by its extension (in any case): `.xyz` and `.extxyz` are
/// extended XYZ, `.dump` and `.lammpstrj` a LAMMPS dump. Throws ParameterError naming
/// "trajectory" for any other extension.
[[nodiscard]] inline TrajectoryFormat format_from_path(const std::filesystem::path& path) {
  const std::string extension = detail::lowercase(path.extension().string());
  if (extension == ".xyz" || extension == ".extxyz") return TrajectoryFormat::extended_xyz;
  if (extension == ".dump" || extension == ".lammpstrj") return TrajectoryFormat::lammps_dump;
  throw ParameterError("trajectory", "granlayer: parameter 'trajectory' = '" + path.string() +
                                         "' has no known extension; allowed: .xyz or .extxyz "
                                         "(extended XYZ), .dump or .lammpstrj (LAMMPS dump)");
}

/// How a TrajectoryWriter opens its file.
struct TrajectoryOptions {
  std::optional<TrajectoryFormat> format{};  ///< Default: format_from_path(path).
  bool append = false;            ///< Continue the frames already in the file (a resumed run);
                                  ///< otherwise the file is emptied first.
  TrajectoryMetadata metadata{};  ///< Written into every frame's header, before the frame's own.
};

/// Writes frames to one file. Every frame must have the particle count and fields (names,
/// kinds, order) of the first, and when appending, of the first frame already in the file:
/// readers take the layout from the first frame. Errors throw at the call that meets them, a
/// full disk included; the destructor closes the file without reporting, so call `close()` (or
/// `flush()`) to learn that the last frames reached the disk.
class TrajectoryWriter {
 public:
  /// Opens `path`. Throws ParameterError naming "trajectory" (and the path) for an unknown
  /// extension without `options.format`, or a file that cannot be opened, and "metadata" for a
  /// bad or repeated metadata key. When appending to a file that is not empty, throws
  /// RuntimeError if its first frame header cannot be read or its last line is cut short (a
  /// run stopped mid-frame: cut the file back to its last complete frame first).
  explicit TrajectoryWriter(std::filesystem::path path, TrajectoryOptions options = {})
      : path_(std::move(path)),
        format_(options.format ? *options.format : format_from_path(path_)),
        metadata_(std::move(options.metadata)) {
    // The run's metadata obeys the rules of a frame's: valid keys and values, no key twice.
    const TrajectoryFrame empty{.lengths = Vec3<double>::Ones(), .metadata = metadata_};
    empty.validate();
    if (options.append) read_existing_layout();
    errno = 0;
    out_.open(path_, options.append ? std::ios::binary | std::ios::app
                                    : std::ios::binary | std::ios::trunc);
    if (!out_) {
      throw ParameterError("trajectory", "granlayer: cannot open trajectory file '" +
                                             path_.string() + "' for writing: " + system_error());
    }
  }

  /// Appends `frame`. Throws ParameterError if the frame is invalid (see
  /// TrajectoryFrame::validate) or its layout differs from the first frame's, RuntimeError if
  /// the write fails; nothing of a refused frame is written.
  void write(const TrajectoryFrame& frame) {
    frame.validate();
    const std::string layout = format_ == TrajectoryFormat::extended_xyz
                                   ? extended_xyz_layout(frame)
                                   : lammps_dump_layout(frame);
    if (layout_.empty()) {
      layout_ = layout;
    } else if (layout != layout_) {
      throw ParameterError("frame", "granlayer: trajectory frame for '" + path_.string() +
                                        "' has particle count and columns '" + layout +
                                        "', the file's first frame '" + layout_ +
                                        "'; every frame must match the first");
    }
    text_.clear();
    if (format_ == TrajectoryFormat::extended_xyz)
      append_extended_xyz_frame(text_, frame, metadata_);
    else
      append_lammps_dump_frame(text_, frame, metadata_);
    errno = 0;
    out_.write(text_.data(), std::streamsize(text_.size()));
    require_good("writing");
    ++frames_written_;
  }

  /// Hands everything written so far to the operating system. Throws RuntimeError on failure.
  void flush() {
    errno = 0;
    out_.flush();
    require_good("flushing");
  }

  /// Flushes and closes the file. Throws RuntimeError on failure. Nothing may be written after.
  void close() {
    flush();
    out_.close();
    require_good("closing");
  }

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] TrajectoryFormat format() const { return format_; }
  /// Frames written by this writer (not counting those already in an appended file).
  [[nodiscard]] long long frames_written() const { return frames_written_; }

 private:
  static std::string system_error() {
    return errno != 0 ? std::error_code(errno, std::generic_category()).message()
                      : std::string("unknown error");
  }

  void require_good(std::string_view doing) {
    if (!out_) {
      throw RuntimeError("granlayer: " + std::string(doing) + " trajectory file '" +
                         path_.string() + "' failed: " + system_error());
    }
  }

  /// Takes the layout of the frames already in the file, so the appended ones must match them.
  void read_existing_layout() {
    std::error_code error;
    const auto size = std::filesystem::file_size(path_, error);
    if (error || size == 0) return;  // nothing to continue: the first frame sets the layout
    std::ifstream in(path_, std::ios::binary);
    if (!in) {
      throw ParameterError("trajectory", "granlayer: cannot read trajectory file '" +
                                             path_.string() + "' to append to it");
    }
    layout_ = format_ == TrajectoryFormat::extended_xyz ? extended_xyz_layout_of(in)
                                                        : lammps_dump_layout_of(in);
    if (layout_.empty()) {
      throw RuntimeError("granlayer: trajectory file '" + path_.string() +
                         "' does not start with a " + std::string(format_name(format_)) +
                         " frame; cannot append to it");
    }
    in.clear();
    in.seekg(-1, std::ios::end);
    char last = 0;
    if (!in.get(last) || last != '\n') {
      throw RuntimeError("granlayer: trajectory file '" + path_.string() +
                         "' ends inside a line (a run stopped while writing); cut it back to "
                         "its last complete frame before appending");
    }
  }

  std::filesystem::path path_;
  TrajectoryFormat format_;
  TrajectoryMetadata metadata_;
  std::ofstream out_;
  std::string layout_;  ///< Particle count and columns every frame must have; "" until known.
  std::string text_;    ///< One frame's text, reused between frames.
  long long frames_written_ = 0;
};

}  // namespace granlayer::io

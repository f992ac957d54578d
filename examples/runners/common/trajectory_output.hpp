#pragma once
// --trajectory FILE --every N: frames of a run for OVITO, ASE or ParaView, in the format the
// file's extension names (.xyz/.extxyz: extended XYZ; .dump/.lammpstrj: LAMMPS dump), one
// every N sphere-sphere collisions (granlayer-hard) or time steps (granlayer-soft).
//
// Checkpoints keep when the next frame is due and how long the file was: a resumed run cuts the
// file back to that length (frames a killed run wrote after its last checkpoint) and appends,
// so the file ends as the uninterrupted run's would.
#include <algorithm>
#include <complex>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <granlayer/core/error.hpp>
#include <granlayer/io/trajectory.hpp>

namespace granlayer::programs {

/// |ψ8_i| of every sphere, from Psi8Meter::per_particle(): a frame's "psi8" column. A mean
/// of unit phases, at most 1; rounding could put it an ulp above, which no reader should see.
inline std::vector<double> magnitudes(const std::vector<std::complex<double>>& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (const auto& value : values) out.push_back(std::min(1.0, std::abs(value)));
  return out;
}

/// What a checkpoint keeps of the trajectory.
struct TrajectoryProgress {
  std::int64_t next_frame = 0;  // the count at which the next frame is due
  std::uint64_t file_bytes = 0;  // the file's length when the checkpoint was written
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(next_frame, file_bytes);
  }
};

class TrajectoryOutput {
 public:
  /// `every`: the count between frames, >= 1. `resumed`: the stored progress of a resumed run
  /// (the file is cut back and continued), or nothing for a new file.
  TrajectoryOutput(const std::string& path, std::int64_t every, io::TrajectoryMetadata metadata,
                   const std::optional<TrajectoryProgress>& resumed)
      : every_(every) {
    if (every < 1) {
      throw ParameterError("every", "--every: value " + std::to_string(every) +
                                        " is outside [1, 2^63): frames come every N counts");
    }
    bool append = false;
    if (resumed && resumed->file_bytes > 0 && std::filesystem::exists(path)) {
      if (std::filesystem::file_size(path) < resumed->file_bytes) {
        throw RuntimeError("--trajectory: " + path + " is shorter than when the checkpoint was "
                           "written; resume with another --trajectory file");
      }
      std::filesystem::resize_file(path, resumed->file_bytes);
      append = true;
    }
    progress_.next_frame = resumed ? resumed->next_frame : 0;
    writer_.emplace(path, io::TrajectoryOptions{.append = append, .metadata = std::move(metadata)});
  }

  [[nodiscard]] std::int64_t next_frame() const { return progress_.next_frame; }
  [[nodiscard]] bool due(std::int64_t count) const { return count >= progress_.next_frame; }

  /// Writes `frame` (at `count`) and schedules the next one.
  void write(const io::TrajectoryFrame& frame, std::int64_t count) {
    writer_->write(frame);
    progress_.next_frame = count + every_;
  }

  /// Everything on disk and the state to keep, for a checkpoint about to be written.
  [[nodiscard]] TrajectoryProgress progress() {
    writer_->flush();
    progress_.file_bytes = std::filesystem::file_size(writer_->path());
    return progress_;
  }

  void close() { writer_->close(); }

 private:
  std::int64_t every_;
  TrajectoryProgress progress_;
  std::optional<io::TrajectoryWriter> writer_;
};

}  // namespace granlayer::programs

#pragma once
// A runner's checkpoint file: its scene, the engine's whole state, then what the runner keeps
// beside it (its averages and progress), in that order. granlayer-hard and granlayer-soft
// write, read and check theirs through these functions.
#include <optional>
#include <string>

#include <granlayer/core/error.hpp>
#include <granlayer/core/types.hpp>

#include <granlayer/checkpoint/checkpoint_file.hpp>
#include <granlayer/checkpoint/state_archive.hpp>
#include <granlayer/core/version.hpp>

namespace granlayer::programs {

/// Writes `scene`, `engine` and `kept` to `path` as a checkpoint of `kind`, with `description`
/// (the scene as TOML) in its header.
template <class Scene, class Engine, class Kept>
void write_run_checkpoint(const std::string& path, const std::string& kind,
                          const std::string& description, Scene& scene, const Engine& engine,
                          Kept& kept) {
  StateWriter writer;
  writer(scene);
  engine.save(writer);
  writer(kept);
  write_checkpoint_file(path, {.version = version_string(), .kind = kind,
                               .description = description, .state = writer.bytes()});
}

/// Restores `engine` and `kept` from `resumed` (read from `path`), refused unless it is a
/// checkpoint of `kind`. The stored scene is passed over: the caller read it already, to pick
/// the engine type.
template <class Scene, class Engine, class Kept>
void read_run_checkpoint(const CheckpointContents& resumed, const std::string& kind,
                         const std::string& path, std::optional<Engine>& engine, Kept& kept) {
  require_checkpoint_kind(resumed, kind, path);
  StateReader reader(resumed.state);
  Scene stored;
  reader(stored);
  engine.emplace(Engine::restore(reader));
  reader(kept);
  reader.expect_end();
}

/// Throws RuntimeError naming the checkpoint `path` unless the restored state holds the
/// `n` spheres its scene says (`spheres`): an edited file summed again passes the checksum.
inline void require_state_size(const std::string& path, Index n, Index spheres) {
  if (spheres != n) {
    throw RuntimeError("checkpoint " + path + " refused: its scene has n = " + std::to_string(n) +
                       ", its state " + std::to_string(spheres) + " spheres");
  }
}

}  // namespace granlayer::programs

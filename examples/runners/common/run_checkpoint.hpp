#pragma once
// A runner's checkpoint file: its scene, the engine's whole state, then what the runner keeps
// beside it (its averages and progress), in that order. granlayer-hard and granlayer-soft
// write and read theirs through these two functions.
#include <optional>
#include <string>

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

}  // namespace granlayer::programs

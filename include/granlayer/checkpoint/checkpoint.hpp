#pragma once
/// \file
/// Checkpoint and restart of an engine in two calls:
///
///     granlayer::save_checkpoint("run.ckpt", engine);
///     auto resumed = granlayer::load_checkpoint<decltype(engine)>("run.ckpt");
///
/// The resumed engine continues bit for bit as the saved one would have: a run of 2T and a run
/// of T, checkpoint, restart and T end in the same state. The file holds no wall-clock data, so
/// equal states give identical files. A file of another engine type (other policies), another
/// library version or a damaged file is refused with a RuntimeError (checkpoint_file.hpp).
/// Programs that keep state of their own next to the engine's (running averages, counters)
/// archive it after the engine's with StateWriter and write_checkpoint_file directly.

#include <filesystem>
#include <string>

#include "granlayer/checkpoint/checkpoint_file.hpp"
#include "granlayer/checkpoint/state_archive.hpp"

namespace granlayer {

/// Writes `engine`'s whole state to `path`, atomically; `description` is free text kept with it
/// (a scene, a note).
template <class Engine>
void save_checkpoint(const std::filesystem::path& path, const Engine& engine,
                     const std::string& description = {}) {
  StateWriter writer;
  engine.save(writer);
  write_checkpoint_file(path, {.version = version_string(),
                               .kind = state_kind<Engine>(),
                               .description = description,
                               .state = writer.bytes()});
}

/// The engine saved in `path`. Throws RuntimeError if the file is not a checkpoint of `Engine`.
template <class Engine>
[[nodiscard]] Engine load_checkpoint(const std::filesystem::path& path) {
  const CheckpointContents contents = read_checkpoint_file(path);
  require_checkpoint_kind(contents, state_kind<Engine>(), path);
  StateReader reader(contents.state);
  Engine engine = Engine::restore(reader);
  reader.expect_end();
  return engine;
}

}  // namespace granlayer

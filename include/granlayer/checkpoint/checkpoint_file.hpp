#pragma once
/// \file
/// Checkpoint files: a state (see state_archive.hpp) with a header that says what wrote it, and a
/// checksum, written atomically.
///
/// Layout: the text line `granlayer checkpoint <format>` (so `head -1` tells what the file is),
/// then, as archived values: the library version, a probe of the number format, the kind of
/// state (the engine's type, policies included), a free description (a runner puts its scene
/// there), the state's bytes, and last a 64-bit FNV-1a checksum of everything before it.
///
/// Reading checks all of it before anything is used: a file that is damaged, truncated, written by
/// another library version or by another kind of engine is refused with a RuntimeError that says
/// which, and nothing is half-loaded. Writing goes to a temporary file in the same directory,
/// flushed to disk, then renamed over the target: a crash leaves either the old checkpoint or
/// the new one, never a partial file (io/whole_file.hpp, which also says how links, devices and
/// FIFOs are written).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

#include "granlayer/checkpoint/state_archive.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/version.hpp"
#include "granlayer/io/whole_file.hpp"

namespace granlayer {

/// What a checkpoint file holds.
struct CheckpointContents {
  std::string version;      ///< library version that wrote it
  std::string kind;         ///< what the state is (state_kind<Engine>())
  std::string description;  ///< free text, e.g. the scene
  std::string state;        ///< the archived state (read it with StateReader)
};

namespace detail {

inline constexpr std::string_view checkpoint_magic = "granlayer checkpoint 1\n";

inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash;
}

// Fixed values whose bytes differ between byte orders and floating-point formats.
struct NumberFormatProbe {
  std::uint64_t integer = 0x0102030405060708ULL;
  double real = -1.0 / 3.0;
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(integer, real);
  }
  friend bool operator==(const NumberFormatProbe&, const NumberFormatProbe&) = default;
};

// The compiler's spelling of T, which includes every template argument: engines with other
// policies get other names.
template <class T>
constexpr std::string_view type_name() {
#if defined(__clang__) || defined(__GNUC__)
  constexpr std::string_view text = __PRETTY_FUNCTION__;
  constexpr std::string_view key = "T = ";
  const std::size_t start = text.find(key) + key.size();
  const std::size_t end = text.find_first_of(";]", start);
  return text.substr(start, end - start);
#else
  return __FUNCSIG__;
#endif
}

}  // namespace detail

/// The kind a checkpoint of `Engine` is stored under: the engine's type with its policies, so a
/// checkpoint is only read back by the same composition.
template <class Engine>
[[nodiscard]] std::string state_kind() {
  return std::string(detail::type_name<Engine>());
}

/// Writes a checkpoint file atomically (see the file comment). Throws RuntimeError naming the
/// path if it cannot be written; an existing file at `path` is then left as it was.
inline void write_checkpoint_file(const std::filesystem::path& path, const CheckpointContents& contents) {
  StateWriter writer;
  detail::NumberFormatProbe probe;
  writer(version_string(), probe, contents.kind, contents.description, contents.state);
  std::string bytes(detail::checkpoint_magic);
  bytes += writer.bytes();
  const std::uint64_t checksum = detail::fnv1a(bytes);
  bytes.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);

  try {
    write_whole_file(path, bytes, /*sync=*/true);
  } catch (const RuntimeError& error) {
    throw RuntimeError(std::string("granlayer: the checkpoint ") + error.what());
  }
}

/// Reads and checks a checkpoint file. Throws RuntimeError if it is missing, damaged, or written
/// by another library version or on a machine with another number format.
[[nodiscard]] inline CheckpointContents read_checkpoint_file(const std::filesystem::path& path) {
  auto refuse = [&](const std::string& why) {
    return RuntimeError("granlayer: checkpoint " + path.string() + " refused: " + why);
  };
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw refuse("it cannot be opened");
  std::string bytes;
  char buffer[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, file)) > 0) bytes.append(buffer, got);
  const bool read_error = std::ferror(file) != 0;
  std::fclose(file);
  if (read_error) throw refuse("reading failed");
  if (bytes.compare(0, detail::checkpoint_magic.size(), detail::checkpoint_magic) != 0) {
    throw refuse("it is not a granlayer checkpoint (format 1)");
  }
  std::uint64_t stored = 0;
  if (bytes.size() < detail::checkpoint_magic.size() + sizeof stored) throw refuse("it is truncated");
  const std::size_t body = bytes.size() - sizeof stored;
  std::memcpy(&stored, bytes.data() + body, sizeof stored);
  if (stored != detail::fnv1a(std::string_view(bytes).substr(0, body))) {
    throw refuse("its checksum does not match: the file is damaged or truncated");
  }
  CheckpointContents contents;
  detail::NumberFormatProbe probe;
  const std::size_t start = detail::checkpoint_magic.size();
  StateReader reader(std::string_view(bytes).substr(start, body - start));
  reader(contents.version);
  if (contents.version != version_string()) {
    throw refuse("it was written by granlayer " + contents.version + ", this is " +
                 version_string());
  }
  reader(probe);
  if (!(probe == detail::NumberFormatProbe{})) {
    throw refuse("it was written on a machine with another byte order or number format");
  }
  reader(contents.kind, contents.description, contents.state);
  reader.expect_end();
  return contents;
}

/// Checks that `contents` holds a state of `kind`; throws RuntimeError naming both otherwise.
inline void require_checkpoint_kind(const CheckpointContents& contents, std::string_view kind,
                                    const std::filesystem::path& path = {}) {
  if (contents.kind != kind) {
    throw RuntimeError("granlayer: checkpoint " + path.string() + " holds a state of\n  " +
                       contents.kind + "\nnot of\n  " + std::string(kind) +
                       "\n(another engine or other policies)");
  }
}

}  // namespace granlayer

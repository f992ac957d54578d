#pragma once
/// \file
/// A file written whole: a reader sees the old contents or the new, never half of them. The
/// bytes go to `PATH.partial` beside the target, are flushed (and with `sync`, put on disk),
/// then renamed over it. A stale `.partial` left by a killed write is overwritten, not trusted.
///
/// The rename replaces whatever the path names, so what is not a regular file is treated apart,
/// deliberately: a symbolic link is followed (its target is written whole, the link stays), and
/// a device or a FIFO (`/dev/null`, `/dev/stdout`, a pipe) is written to directly, since it
/// cannot be replaced and holds no old contents to keep. A directory is refused.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Writes `bytes` to `path` as the file comment says; with `sync`, on disk before the rename
/// (so a power cut cannot leave a renamed empty file). Throws RuntimeError saying why, the
/// target then left as it was.
inline void write_whole_file(const std::filesystem::path& path, std::string_view bytes,
                             bool sync = false) {
  namespace fs = std::filesystem;
  std::error_code error;
  // Follow a link (chains included) to what it names: that is the file to write.
  fs::path target = path;
  if (fs::is_symlink(fs::symlink_status(path, error))) {
    target = fs::weakly_canonical(path, error);
    if (error) throw RuntimeError("cannot follow the link " + path.string() + ": " + error.message());
  }
  const fs::file_status status = fs::status(target, error);
  if (fs::is_directory(status)) throw RuntimeError(path.string() + " is a directory");
  const bool replaceable = !fs::exists(status) || fs::is_regular_file(status);

  const fs::path written = replaceable ? fs::path(target.string() + ".partial") : target;
  auto failed = [&](const std::string& what) {
    std::error_code ignored;
    if (replaceable) fs::remove(written, ignored);
    return RuntimeError("cannot write " + path.string() + ": " + what);
  };
  std::FILE* file = std::fopen(written.c_str(), "wb");
  if (file == nullptr) throw failed("cannot open " + written.string() + ": " + std::strerror(errno));
  errno = 0;
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() &&
            std::fflush(file) == 0;
  const int write_errno = errno;
#if defined(__unix__) || defined(__APPLE__)
  if (ok && sync && replaceable) ok = ::fsync(::fileno(file)) == 0;
#endif
  ok = std::fclose(file) == 0 && ok;
  if (!ok) throw failed(write_errno != 0 ? std::strerror(write_errno) : "writing failed (disk full?)");
  if (replaceable) {
    fs::rename(written, target, error);
    if (error) throw failed(error.message());
  }
}

}  // namespace granlayer

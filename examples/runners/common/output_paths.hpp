#pragma once
// The files a run will write, checked together before it starts: a path given empty or naming a
// directory is refused (it would fail only after the run, or with a bare system message), and
// two outputs naming the same file are refused (one would overwrite the other, or a trajectory
// would be renamed over by a checkpoint).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <granlayer/core/error.hpp>

namespace granlayer::programs {

/// `outputs`: (flag without dashes, path) of each output option; a path not given is empty.
inline void check_output_paths(const CLI::App& app,
                               const std::vector<std::pair<std::string, std::string>>& outputs) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, fs::path>> named;
  for (const auto& [flag, path] : outputs) {
    const CLI::Option* option = app.get_option_no_throw("--" + flag);
    if (path.empty()) {
      if (option != nullptr && option->count() > 0) {
        throw ParameterError(flag, "--" + flag + ": the path is empty; give a file name");
      }
      continue;
    }
    std::error_code error;
    if (fs::is_directory(path, error)) {
      throw ParameterError(flag, "--" + flag + ": " + path + " is a directory; give a file name");
    }
    // The same file by another spelling (./x, a link to x) is the same file.
    fs::path file = fs::weakly_canonical(fs::absolute(path, error), error);
    if (error) file = fs::absolute(path, error).lexically_normal();
    for (const auto& [other, other_file] : named) {
      if (other_file == file) {
        throw ParameterError(flag, "--" + other + " and --" + flag + " name the same file " +
                                       path + "; give each output a file of its own");
      }
    }
    named.emplace_back(flag, file);
  }
}

}  // namespace granlayer::programs

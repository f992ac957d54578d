#pragma once
// A resumed run's scene comes from its checkpoint. The checksum there guards against damage, not
// against a file edited and summed again, so the stored scene is held to the checks of a scene
// given on the command line: each value goes through its flag's own validators (ranges, whole
// numbers, names), before anything is sized from it.

#include <CLI/CLI.hpp>

#include <string>
#include <utility>
#include <vector>

#include <granlayer/core/error.hpp>

#include "common/command_line.hpp"
#include "common/run_control.hpp"

namespace granlayer::programs {

/// Throws RuntimeError naming the checkpoint `path`, the flag and the reason unless every value
/// passes the validators of its flag in `app`.
inline void check_stored_scene(CLI::App& app, const StoredValues& values, const std::string& path) {
  for (const auto& [flag, value] : values) {
    CLI::Option* option = app.get_option_no_throw("--" + flag);
    if (option == nullptr) {
      throw RuntimeError("checkpoint " + path + " refused: its scene has a value for --" + flag +
                         ", which the program does not have");
    }
    // A list ("[1, 1.4]", a flag that takes several values) is checked value by value.
    std::vector<std::string> items{value};
    if (value.size() >= 2 && value.front() == '[' && value.back() == ']') {
      items.clear();
      std::string item;
      for (const char c : value.substr(1, value.size() - 2) + ",") {
        if (c == ',') {
          items.push_back(item);
          item.clear();
        } else if (c != ' ') {
          item += c;
        }
      }
    }
    for (std::string text : items) {
      for (int k = 0;; ++k) {
        CLI::Validator* validator = nullptr;
        try {
          validator = option->get_validator(k);
        } catch (const CLI::OptionNotFound&) {
          break;
        }
        // Transforms (whole numbers) come first and rewrite the text, as on the command line.
        if (const std::string refusal = (*validator)(text); !refusal.empty()) {
          throw RuntimeError(with_long_words_cut("checkpoint " + path + " refused: its scene's --" +
                                                 flag + ": " + refusal));
        }
      }
    }
  }
}

}  // namespace granlayer::programs

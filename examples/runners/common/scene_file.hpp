#pragma once
// Scene files: a runner's flags kept in a TOML file, read with --scene FILE and written with
// --write-scene FILE, and the record of a run's effective scene that its outputs carry.
//
// A scene file is flat: one `key = value` line per flag, the key being the long flag without its
// dashes (`density = 0.75`, `e-wall = 0.9`; `e_wall` is the same key, as the JSON outputs spell
// it). Values are TOML numbers, strings or booleans (`json = true` for a flag), or arrays for a
// flag that takes several values. The file is read through CLI11's config mechanism, so each
// value passes the same checks as on the command line, and a flag on the command line overrides
// the file: the same key, and also any key its flag excludes (--l on the command line drops the
// file's `n`). Unknown keys, tables and TOML syntax errors are refused with the file and the
// line named.
//
// The effective scene is every flag the run used, given or defaulted, except the outputs (where
// results go, not what the run is): read back with --scene, it runs the same scene again.
#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <istream>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <granlayer/core/version.hpp>

#include "common/table_file.hpp"

namespace granlayer::programs {

namespace scene_detail {

/// `text` in double quotes, escaped so that both TOML (basic string) and JSON read it back.
inline std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto code = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (code < 0x20 || code == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(code));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// The shortest text that reads back as `value` (so 0.7 stays "0.7").
inline std::string shortest(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

/// One value of `option` as TOML. Numbers of number flags are bare, a real in its shortest form:
/// read back (as shortest() renders a TOML float) it is the same text, so a scene written from a
/// scene file is that file again. Everything else is quoted, which always reads back as the same
/// text: a path "1.0" must not become the number 1, nor ".5" (a number to the flag, not to TOML)
/// a syntax error.
inline std::string toml_value(const CLI::Option& option, const std::string& text) {
  static const std::regex integer(R"([+-]?(0|[1-9][0-9]*))");
  static const std::regex real(R"([+-]?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
  const std::string type_name = option.get_type_name();
  const std::string type = type_name.substr(0, type_name.find(':'));
  if (option.get_expected_min() == 0 && (text == "true" || text == "false")) return text;  // a flag
  if ((type == "INT" || type == "UINT") && std::regex_match(text, integer)) return text;
  if (type == "FLOAT" && std::regex_match(text, real)) {
    double value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc() && end == text.data() + text.size()) return shortest(value);
  }
  return quoted(text);
}

}  // namespace scene_detail

/// CLI11's config formatter for TOML scene files (parsed by toml++). It checks each key against
/// the app's options itself, so that a refusal can name the file and the line.
class SceneFileFormat : public CLI::Config {
 public:
  /// `outputs`: the flags (as "--json") accepted in a scene file but left out of the effective
  /// scene. `app` must outlive the formatter (the app holds it).
  SceneFileFormat(const CLI::App& app, std::vector<std::string> outputs)
      : app_(&app), outputs_(std::move(outputs)) {}

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    const std::string path = scene_path();
    toml::table table;
    try {
      table = toml::parse(input, path);
    } catch (const toml::parse_error& error) {
      throw CLI::ConfigError("--scene " + path + where(error.source()) + ": " +
                             std::string(error.description()));
    }
    std::vector<CLI::ConfigItem> scene;
    std::set<std::string> seen;
    for (auto&& [key, node] : table) {
      const std::string at = "--scene " + path + where(key.source()) + ": ";
      if (node.is_table()) {
        throw CLI::ConfigError(at + "[" + std::string(key.str()) + "] is a table: a scene file "
                                    "is flat, one 'key = value' line per flag");
      }
      std::string name(key.str());
      std::replace(name.begin(), name.end(), '_', '-');
      const CLI::Option* option = app_->get_option_no_throw("--" + name);
      if (option == nullptr || !option->get_configurable()) {
        throw CLI::ConfigError(at + (option == nullptr ? "unknown key '" : "the key '") +
                               std::string(key.str()) +
                               (option == nullptr ? "' (the keys are the long flags without "
                                                    "their dashes: see --help)"
                                                  : "' cannot be set in a scene file"));
      }
      // A scene file describes a scene; a checkpoint brings its own, and --resume excludes
      // --scene: the key would otherwise be dropped without a word.
      if (name == "resume") {
        throw CLI::ConfigError(at + "the key 'resume' cannot be set in a scene file: a "
                                    "checkpoint carries its own scene; give --resume FILE on "
                                    "the command line, without --scene");
      }
      if (!seen.insert(name).second) {
        throw CLI::ConfigError(at + "'" + std::string(key.str()) + "' sets --" + name +
                               " a second time");
      }
      std::vector<std::string> inputs = values_of(node, at + std::string(key.str()));
      if (inputs.size() > 1 && option->get_items_expected_max() <= 1) {
        throw CLI::ConfigError(at + "'" + std::string(key.str()) + "' takes one value, not an array");
      }
      // The file is read after the command line: the options given so far came from there.
      if (excluded_by_given(*option)) continue;
      scene.push_back({.parents = {}, .name = name, .inputs = std::move(inputs)});
    }
    return scene;
  }

  /// The effective scene as TOML lines, in the order of the app's options: the values given
  /// (on the command line or in a scene file) and, with `default_also`, the defaults of the
  /// others, except where a given flag excludes them.
  std::string to_config(const CLI::App* app, bool default_also, bool /*write_description*/,
                        std::string /*prefix*/) const override {
    std::string text;
    for (const CLI::Option* option : app->get_options()) {
      if (!option->get_configurable() || is_output(*option)) continue;
      std::vector<std::string> values;
      if (option->count() > 0) {
        values = option->reduced_results();
      } else if (default_also && !option->get_default_str().empty() && !excluded_by_given(*option)) {
        values = {option->get_default_str()};
      }
      if (values.empty()) continue;
      std::string value;
      for (const std::string& v : values) {
        if (!value.empty()) value += ", ";
        value += scene_detail::toml_value(*option, v);
      }
      if (values.size() > 1) value = "[" + value + "]";
      text += option->get_single_name() + " = " + value + "\n";
    }
    return text;
  }

 private:
  std::string scene_path() const {
    const CLI::Option* scene = app_->get_config_ptr();
    if (scene == nullptr || scene->results().size() != 1) {
      throw CLI::ConfigError("--scene: give one scene file");
    }
    return scene->results().front();
  }

  static std::string where(const toml::source_region& region) {
    std::string text = ", line " + std::to_string(region.begin.line);
    if (region.begin.column > 0) text += ", column " + std::to_string(region.begin.column);
    return text;
  }

  // A value as the flag would read it on the command line; arrays give one value per element.
  static std::vector<std::string> values_of(const toml::node& node, const std::string& key) {
    if (const auto* array = node.as_array()) {
      std::vector<std::string> values;
      for (const toml::node& element : *array) {
        if (element.is_array()) throw CLI::ConfigError(key + ": arrays of arrays are not scene values");
        values.push_back(values_of(element, key).front());
      }
      return values;
    }
    if (const auto* text = node.as_string()) return {text->get()};
    if (const auto* integer = node.as_integer()) return {std::to_string(integer->get())};
    if (const auto* real = node.as_floating_point()) return {scene_detail::shortest(real->get())};
    if (const auto* boolean = node.as_boolean()) return {boolean->get() ? "true" : "false"};
    throw CLI::ConfigError(key + ": a scene value is a number, a string, a boolean or an array "
                                 "of them");
  }

  bool is_output(const CLI::Option& option) const {
    return std::find(outputs_.begin(), outputs_.end(), "--" + option.get_single_name()) !=
           outputs_.end();
  }

  static bool excluded_by_given(const CLI::Option& option) {
    const std::set<CLI::Option*> excludes = option.get_excludes();
    return std::any_of(excludes.begin(), excludes.end(),
                       [](const CLI::Option* other) { return other->count() > 0; });
  }

  const CLI::App* app_;
  std::vector<std::string> outputs_;
};

/// Adds `--scene FILE` (read a TOML scene file; flags on the command line override it) and
/// `--write-scene FILE` (its path goes to `write_path`; write_scene_file writes it) to `app`.
/// `outputs` names the flags that say where results go (as "--json"): a scene file may set them,
/// the effective scene leaves them out.
inline void accept_scene_file(CLI::App& app, std::string& write_path,
                              std::vector<std::string> outputs) {
  app.set_config("--scene", "", "TOML scene file; flags given on the command line override it")
      ->type_name("FILE");
  app.config_formatter(std::make_shared<SceneFileFormat>(app, std::move(outputs)));
  app.allow_config_extras(false);  // SceneFileFormat refuses unknown keys first, naming the file
  app.add_option("--write-scene", write_path,
                 "write the effective scene (flags given and defaults) to this TOML file, "
                 "which --scene reads back")
      ->type_name("FILE")
      ->configurable(false);
}

/// The app's effective scene, as TOML lines (see SceneFileFormat::to_config).
inline std::string effective_scene(const CLI::App& app) { return app.config_to_str(true, false); }

/// The effective scene as a scene file, after a comment naming the program and the library
/// version. Written whole (FILE.tmp renamed), so that a run stopped early leaves no half file.
inline void write_scene_file(const CLI::App& app, const std::string& path) {
  const std::string program = std::filesystem::path(app.get_name()).filename().string();
  write_file_whole("write-scene", path,
                   "# " + program + " scene, granlayer " + version_string() +
                       "; run it again with --scene " + std::filesystem::path(path).filename().string() +
                       "\n" + effective_scene(app));
}

/// `"version": "...", "scene": "..."` for a runner's JSON object: the library version and the
/// effective scene as one JSON string.
inline std::string scene_json_fields(const std::string& scene_toml) {
  return "\"version\": " + scene_detail::quoted(version_string()) +
         ", \"scene\": " + scene_detail::quoted(scene_toml);
}
inline std::string scene_json_fields(const CLI::App& app) { return scene_json_fields(effective_scene(app)); }

}  // namespace granlayer::programs

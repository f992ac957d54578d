#pragma once
// The flags granlayer-hard and granlayer-soft both take with one meaning, each declared once
// here, so that name, range and description cannot drift apart between the two. (The run-control
// flags are in run_control_options.hpp, --scene and --write-scene in scene_file.hpp.)
//
// The plates' flags come in two forms. granlayer-soft always has its plates and holds plain
// values: CLI11 shows the default, and the effective scene records it. granlayer-hard has them
// only with --forcing vibrated and holds optional values, empty unless given (given without that
// forcing, they are refused): the description names the default, and `only_with` ("vibrated: ")
// says when the flag applies.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include <granlayer/core/error.hpp>

#include "common/cli_checks.hpp"
#include "common/paper_layer.hpp"

namespace granlayer::programs {

namespace shared_flag_detail {

template <class T>
inline constexpr bool is_optional = false;
template <class T>
inline constexpr bool is_optional<std::optional<T>> = true;

template <class T>
CLI::Option* add_plate_option(CLI::App& app, const std::string& name, T& target,
                              const std::string& only_with, const std::string& meaning,
                              double default_value, const CLI::Validator& range) {
  if constexpr (is_optional<T>) {
    return app
        .add_option(name, target,
                    only_with + meaning + "; default " + detail::format_value(default_value))
        ->check(range);
  } else {
    return app.add_option(name, target, only_with + meaning)->capture_default_str()->check(range);
  }
}

}  // namespace shared_flag_detail

/// --diameter: σ in metres, (0, 1]. Both runners take their lengths in σ and their plates and
/// gravity in SI; σ is what converts one into the other. The cap is a grain's size, not a
/// numerical limit: a metre is already a boulder.
template <class T>
CLI::Option* add_diameter_option(CLI::App& app, T& diameter, const std::string& only_with = "") {
  return shared_flag_detail::add_plate_option(
      app, "--diameter", diameter, only_with,
      "sphere diameter sigma (m): the lengths in sigma are multiples of it", default_diameter,
      above_zero_up_to(1));
}

/// --frequency: the plates' ν (Hz), (0, 1e6].
template <class T>
CLI::Option* add_frequency_option(CLI::App& app, T& frequency, const std::string& only_with = "") {
  return shared_flag_detail::add_plate_option(app, "--frequency", frequency, only_with,
                                              "plate frequency nu (Hz)", default_frequency,
                                              above_zero_up_to(1e6));
}

/// --gamma-accel: the plates' peak acceleration Γ in units of g, [0, 1e3].
template <class T>
CLI::Option* add_gamma_accel_option(CLI::App& app, T& gamma_accel,
                                    const std::string& only_with = "") {
  return shared_flag_detail::add_plate_option(
      app, "--gamma-accel", gamma_accel, only_with,
      "peak plate acceleration in units of g, Gamma = A (2 pi nu)^2 / g", default_gamma_accel,
      within(0, 1e3));
}

/// --fields FILE: the x-y maps of the vibrated layer, the same columns from both runners.
template <class T>
CLI::Option* add_fields_option(CLI::App& app, T& path, const std::string& only_with = "") {
  return app.add_option("--fields", path,
                        only_with +
                            "CSV of the binned maps: x, y (m), number_density (1/m^2), "
                            "temperature_horizontal (m^2/s^2), psi8, power_in (W/m^2, both "
                            "plates)");
}

/// --seed: the random seed, a whole number in [0, 2^64).
inline CLI::Option* add_seed_option(CLI::App& app, std::uint64_t& seed) {
  return app.add_option("--seed", seed, "random seed, a whole number in [0, 2^64)")
      ->capture_default_str()
      ->transform(whole_number<std::uint64_t>());
}

/// --json: one JSON object on stdout instead of the summary.
inline CLI::Option* add_json_flag(CLI::App& app, bool& json) {
  return app.add_flag("--json", json, "print one JSON object");
}

}  // namespace granlayer::programs

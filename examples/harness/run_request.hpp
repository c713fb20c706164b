// From what a command line asks for to the run config: the environment's defaults, then a
// preset for the method, then a config file, then single settings.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gofresh/core/config.hpp>

#include "files.hpp"
#include "methods.hpp"
#include "presets.hpp"
#include "run_config.hpp"

namespace gofresh::examples {

/// What a run asks for.
struct RunRequest {
  /// A preset of the program's own presets, or a presets file (its default preset); empty: the
  /// program's default preset.
  std::string preset;
  /// A run config (JSON, any subset of the settings) or a results.json (the config it ran
  /// with); empty: none.
  std::string config_file;
  /// NAME=VALUE settings, applied in order (a later one wins).
  std::vector<std::string> sets;
};

/// Splits NAME=VALUE.
/// @throws std::invalid_argument when there is no '='.
inline std::pair<std::string, std::string> split_setting(const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument(cat("--set ", s,
                                    ": expected NAME=VALUE, such as "
                                    "policy.gofresh.rnet_weight=10"));
  return {s.substr(0, eq), s.substr(eq + 1)};
}

/// The config of a config file: the file itself, or the "config" of a results.json.
/// @throws IoError naming a file that cannot be read or parsed.
inline nlohmann::json config_file_json(const std::filesystem::path& file) {
  const nlohmann::json j = read_json(file);
  if (j.is_object() && j.contains("config") && j.contains("policy") && j["config"].is_object())
    return j["config"];
  return j;
}

/// The run config that `r` asks for, over an environment's `defaults` and `presets`.
/// The method (policy.method: the last --set of it, else the config file's, else gofresh)
/// chooses the preset's family values and what the method fixes (apply_method), before the
/// config file and the settings, which override both.
/// @throws std::invalid_argument naming a preset, file or setting at fault; IoError for a file
/// that cannot be read.
inline RunConfig resolve_config(const RunConfig& defaults, const Presets& presets,
                                const RunRequest& r) {
  std::optional<nlohmann::json> file;
  if (!r.config_file.empty()) file = config_file_json(r.config_file);
  std::string method = "gofresh";
  if (file && file->is_object() && file->contains("policy") && (*file)["policy"].is_object() &&
      (*file)["policy"].contains("method") && (*file)["policy"]["method"].is_string())
    method = (*file)["policy"]["method"].get<std::string>();
  for (const auto& s : r.sets)
    if (const auto [name, value] = split_setting(s); name == "policy.method") method = value;
  const Method m = parse_method(method);

  RunConfig c = defaults;
  if (r.preset.empty() || presets.contains(r.preset)) {
    presets.apply(c, r.preset.empty() ? presets.default_name() : r.preset, m);
  } else if (std::filesystem::is_regular_file(r.preset)) {
    const Presets own = Presets::read(r.preset);
    own.apply(c, own.default_name(), m);
  } else {
    std::string names;
    for (const auto& n : presets.names()) names += cat(names.empty() ? "" : ", ", n);
    throw std::invalid_argument(
        cat("--preset ", r.preset, ": neither a preset (", names, ") nor a presets file"));
  }
  apply_method(c, m);
  if (file) apply_json(c, *file, r.config_file);
  for (const auto& s : r.sets) {
    const auto [name, value] = split_setting(s);
    set_setting(c, name, value);
  }
  validate(c, method_names());
  return c;
}

}  // namespace gofresh::examples

// Presets as data: a JSON file of named presets for one environment (examples/presets/<env>.json),
// each a partial run config over the environment's defaults, with the values of each method
// family (and of single methods) beside it.
//
//   {"default": "small",
//    "presets": {
//      "paper": {"about": "...", "config": {...}, "methods": {"ours": {...}, "baseline": {...}}},
//      "small": {"about": "...", "inherits": "paper", "config": {...}, "methods": {...}}}}
//
// A preset applies the presets it inherits from first; each one applies its "config", then
// the block of the method's family ("ours" or "baseline"), then the block of the method itself
// ("her", ...), so a later preset's config overrides an earlier one's family values.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/config.hpp>

#include "methods.hpp"
#include "run_config.hpp"

namespace gofresh::examples {

/// The presets of one environment.
class Presets {
 public:
  /// Reads presets from JSON text; `where` names the source in messages.
  /// @throws std::invalid_argument naming the source and the entry at fault.
  static Presets parse(const std::string& text, const std::string& where) {
    Presets p;
    p.where_ = where;
    try {
      p.j_ = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(cat(where, ": not valid JSON (", e.what(), ")"));
    }
    if (!p.j_.is_object() || !p.j_.contains("presets") || !p.j_["presets"].is_object() ||
        p.j_["presets"].empty())
      throw std::invalid_argument(cat(where, ": no 'presets' object"));
    if (!p.j_.contains("default") || !p.j_["default"].is_string() ||
        !p.j_["presets"].contains(p.j_["default"].get<std::string>()))
      throw std::invalid_argument(cat(where, ": 'default' must name one of its presets"));
    for (const auto& [name, preset] : p.j_["presets"].items()) {
      if (!preset.is_object())
        throw std::invalid_argument(cat(where, ": presets.", name, " must be an object"));
      for (const auto& [key, v] : preset.items())
        if (key != "about" && key != "inherits" && key != "config" && key != "methods")
          throw std::invalid_argument(cat(where, ": presets.", name, ".", key,
                                          " is not one of about, inherits, config, methods"));
      (void)p.chain(name);  // checks what it inherits from
    }
    return p;
  }

  /// Reads a presets file.
  /// @throws IoError naming a file that cannot be read; std::invalid_argument as parse().
  static Presets read(const std::filesystem::path& file) {
    return parse(read_file(file), file.string());
  }

  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [name, v] : j_["presets"].items()) out.push_back(name);
    return out;
  }
  [[nodiscard]] std::string default_name() const { return j_["default"].get<std::string>(); }
  [[nodiscard]] bool contains(const std::string& name) const {
    return j_["presets"].contains(name);
  }
  [[nodiscard]] std::string about(const std::string& name) const {
    return j_["presets"].at(name).value("about", std::string());
  }
  [[nodiscard]] const std::string& source() const noexcept { return where_; }

  /// Applies preset `name` for `method` to `c`.
  /// @throws std::invalid_argument naming an unknown preset or a setting it cannot apply.
  void apply(RunConfig& c, const std::string& name, Method method) const {
    for (const std::string& level : chain(name)) {
      const nlohmann::json& p = j_["presets"][level];
      const std::string at = cat(where_, ": presets.", level);
      if (p.contains("config")) apply_json(c, p["config"], at + ".config");
      if (!p.contains("methods")) continue;
      const nlohmann::json& m = p["methods"];
      if (!m.is_object()) throw std::invalid_argument(at + ".methods must be an object");
      for (const auto& [key, v] : m.items())
        if (key != "ours" && key != "baseline" && !is_method(key))
          throw std::invalid_argument(cat(
              at, ".methods.", key, " is neither a method family (ours, baseline) nor a method"));
      for (const std::string& key : {method_family(method), method_name(method)})
        if (m.contains(key)) apply_json(c, m[key], cat(at, ".methods.", key));
    }
  }

 private:
  static bool is_method(const std::string& name) {
    for (const auto& m : method_names())
      if (m == name) return true;
    return false;
  }

  // The presets `name` inherits from, the first ancestor first, then `name`.
  [[nodiscard]] std::vector<std::string> chain(const std::string& name) const {
    std::vector<std::string> out;
    std::string at = name;
    while (true) {
      if (!j_["presets"].contains(at)) {
        std::string known;
        for (const auto& n : names()) known += cat(known.empty() ? "" : ", ", n);
        throw std::invalid_argument(cat(where_, ": no preset '", at, "' (it has ", known, ")"));
      }
      for (const auto& seen : out)
        if (seen == at)
          throw std::invalid_argument(cat(where_, ": presets.", name, " inherits from itself"));
      out.insert(out.begin(), at);
      const nlohmann::json& p = j_["presets"][at];
      if (!p.contains("inherits")) break;
      if (!p["inherits"].is_string())
        throw std::invalid_argument(cat(where_, ": presets.", at, ".inherits must be a name"));
      at = p["inherits"].get<std::string>();
    }
    return out;
  }

  nlohmann::json j_;
  std::string where_;
};

}  // namespace gofresh::examples

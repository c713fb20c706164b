// The cache of the pipeline's stages in the output directory: what each stage is made from (its
// key, built from the run config's sections), and whether a file on disk was made for it.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include <gofresh/core/config.hpp>

#include "files.hpp"
#include "methods.hpp"
#include "run_config.hpp"

namespace gofresh::examples {

/// What each stage of a run is made from. A stage's key holds the keys of the stages it reads,
/// so a change to a section changes its own stage's key and every key below it, never one
/// above; evaluation settings enter no training key.
struct StageKeys {
  nlohmann::json data;    ///< the dataset: generated (data section and seed) or loaded (content)
  nlohmann::json rnet;    ///< data + seed + rnet section
  nlohmann::json graph;   ///< rnet + graph section
  nlohmann::json policy;  ///< graph (methods on the RNet) or data + seed, + the policy section
  nlohmann::json eval;    ///< policy + eval section, the goals by content, the memory planned on
};

/// The stage keys of `c` in `environment`. `data_content` is the digest of a loaded dataset
/// (none for generated data); `goals_digest` the digest of the goal file (none for the
/// environment's own goals), `num_goals` the size of the goal set.
inline StageKeys stage_keys(const RunConfig& c, const std::string& environment,
                            const std::optional<std::string>& data_content,
                            const std::optional<std::string>& goals_digest, Index num_goals) {
  using nlohmann::json;
  const Method method = parse_method(c.policy.method);
  StageKeys k;
  // Generated data is its configuration; loaded data its content (new files at the same path
  // are new data).
  if (c.data.dir.empty()) {
    // The layout and collection only where an environment has them, so that the keys of the
    // others are what they were before these settings existed.
    json generated = to_json(c.data);
    for (const char* name : {"layout", "collection"})
      if (generated[name] == "") generated.erase(name);
    k.data = {{"environment", environment}, {"generated", generated}, {"seed", c.seed}};
  } else {
    k.data = {
        {"environment", environment}, {"dir", c.data.dir}, {"content", data_content.value_or("")}};
    // Loaded data are the same data in any layout, but what is made of them is not (the
    // oracle's reward, the evaluation).
    if (!c.data.layout.empty()) k.data["layout"] = c.data.layout;
  }
  k.rnet = {{"data", k.data}, {"seed", c.seed}, {"rnet", to_json(c.rnet)}};
  // How the memory holds its paths, and the rule of its joins, enter the key only where
  // they are not the default, so that the keys of earlier runs are what they were before these
  // settings existed.
  json graph = to_json(c.graph);
  const GraphBuilderConfig defaults;
  if (c.graph.paths == defaults.paths) graph.erase("paths");
  if (c.graph.cached_targets == defaults.cached_targets) graph.erase("cached_targets");
  if (c.graph.connect_candidates == defaults.connect_candidates) graph.erase("connect_candidates");
  if (c.graph.connect_reversed == defaults.connect_reversed) graph.erase("connect_reversed");
  k.graph = {{"rnet", k.rnet}, {"graph", graph}};
  // The policy section without the relabelers of the other method families.
  json policy = to_json(c.policy);
  if (uses_rnet(method)) {
    policy.erase("hindsight");
    policy.erase("oracle_scale");
    k.policy = {{"graph", k.graph}, {"policy", policy}};
  } else {
    policy.erase("gofresh");
    if (method == Method::kOracle)
      policy.erase("hindsight");
    else
      policy.erase("oracle_scale");
    k.policy = {{"data", k.data}, {"seed", c.seed}, {"policy", policy}};
  }
  json eval = to_json(c.eval);
  eval.erase("goals");  // by content below: a moved file is the same goals
  k.eval = {{"policy", k.policy},
            {"eval", eval},
            {"goals", goals_digest ? json(*goals_digest) : json("environment")},
            {"num_goals", num_goals}};
  if (c.eval.mode != "none") k.eval["memory"] = k.graph;
  return k;
}

/// A short, stable name of a key (two CRC-32 halves as hex): the id of a trained policy.
inline std::string key_id(const nlohmann::json& key) {
  const std::string text = key.dump();
  const std::uint32_t a = crc32(text);
  const std::uint32_t b = crc32(text, a ^ 0x9e3779b9U);
  char id[17];
  std::snprintf(id, sizeof id, "%08x%08x", a, b);
  return id;
}

/// Whether the artifact at `path` was written for `key` (its label); a damaged or foreign
/// file is reported and treated as missing. With `read_only` (an evaluation, which never
/// writes a training artifact) a missing or other artifact is an error instead, naming the
/// settings it differs in.
inline bool made_for(const std::string& program, const std::filesystem::path& path,
                     const nlohmann::json& key,
                     const std::function<std::string(const std::filesystem::path&)>& label,
                     bool read_only) {
  auto refuse = [&](const std::string& why) {
    throw IoError(cat(path.string(), ": ", why,
                      "; --eval-only evaluates a trained run, so give the settings (seed, data, "
                      "budgets) it was trained with"));
  };
  if (!std::filesystem::exists(path)) {
    if (read_only) refuse("missing");
    return false;
  }
  try {
    const std::string recorded = label(path);
    if (recorded == key.dump()) return true;
    if (read_only) {
      const std::string which =
          differences_text(nlohmann::json::parse(recorded, nullptr, false), key);
      refuse(cat("made from other inputs", which.empty() ? "" : " (they differ in ", which,
                 which.empty() ? "" : ")"));
    }
    std::fprintf(stderr, "%s: %s was made from other inputs; making it again\n", program.c_str(),
                 path.c_str());
  } catch (const IoError& e) {
    if (read_only) throw;
    std::fprintf(stderr, "%s: %s; making it again\n", program.c_str(), e.what());
  }
  return false;
}

/// Where the stages of a run write, and whether they may: an evaluation (no lock) writes no
/// stage file, and a missing or other stage file is an error.
struct StageContext {
  std::string program;
  std::filesystem::path out;
  /// A cache shared between runs (--cache): stage files are named by their key
  /// (rnet-<key id>.bin), so runs of any settings share it; empty: `out`, one file per stage.
  std::filesystem::path cache;
  std::optional<StageLock> lock;

  [[nodiscard]] bool read_only() const noexcept { return !lock.has_value(); }
  /// The file of `stage` ("rnet", "graph") made for `key`, with `suffix` when not in a cache.
  [[nodiscard]] std::filesystem::path file(const std::string& stage, const nlohmann::json& key,
                                           const std::string& suffix,
                                           const std::string& ext) const {
    if (!cache.empty()) return cache / (stage + "-" + key_id(key) + ext);
    return out / (stage + suffix + ext);
  }
  /// Before replacing a shared stage file.
  /// @pre !read_only()
  void will_write() { lock->will_write(); }
};

}  // namespace gofresh::examples

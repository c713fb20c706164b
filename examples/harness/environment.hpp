// What differs between the environments of the example pipelines: a program gives its
// environment's defaults, presets, dataset generator, evaluation environment and pictures.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <gofresh/data/episode_dataset.hpp>
#include <gofresh/graph/planner.hpp>
#include <gofresh/graph/reachability_graph.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/rl/concepts.hpp>

#include "methods.hpp"
#include "policy_stage.hpp"
#include "run_config.hpp"

namespace gofresh::examples {

/// One environment of the pipeline.
template <GoalEnvironment E>
struct EnvironmentSpec {
  std::string program;      ///< name in messages ("umaze")
  std::string groups_key;   ///< results.json key of the per-group results ("rooms")
  std::string group_label;  ///< label of a group in tables ("room")
  /// The environment's own settings under every preset: the RNet's architecture, tau_reach,
  /// the planner's patience.
  RunConfig defaults;
  /// The presets (the JSON of examples/presets/<program>.json, built into the program).
  std::string presets;
  /// The values data.layout and data.collection may take (empty lists: they must be empty).
  std::vector<std::string> layouts = {};
  std::vector<std::string> collections = {};
  /// Generates a dataset (data.episodes x data.length) from the seed.
  std::function<EpisodeDataset(const DataConfig&, std::uint64_t seed)> generate;
  /// The evaluation environment on the goals of eval.goals (empty: the environment's own).
  std::function<E(const RunConfig&)> make_env;
  /// Optional: checks a dataset (its file or directory, "" when generated) before any stage
  /// runs, for what this environment's graph quality, oracle or pictures read of it.
  std::function<void(const EpisodeDataset&, const std::string& source, Method)> check_data;
  /// Optional: the ground-truth distance between two dataset states (--method oracle).
  std::function<double(const EpisodeDataset&, Index s, Index g)> oracle_distance;
  /// Optional: how well the memory follows the environment (results.json graph.quality; it
  /// prints its own line).
  std::function<nlohmann::json(const ReachabilityGraph&, const EpisodeDataset&)> graph_quality;
  /// Optional: pictures of episodes of the trained policy with and without the planner
  /// (method dir, planner, policy, results).
  std::function<void(const std::filesystem::path&, const GraphPlanner<FoldedRNet<float>>&,
                     const BatchPolicy&, nlohmann::json&)>
      planner_pictures;
  /// Optional: pictures of the graph stage (out dir, memory, model, results).
  std::function<void(const std::filesystem::path&, const ReachabilityGraph&,
                     const FoldedRNet<float>&, nlohmann::json&)>
      pictures;
  /// Optional: extra lines to print after the table (from results.json).
  std::function<void(const nlohmann::json&)> report;
  /// Optional: fits a copy of this spec to one run's config before the run, for environments
  /// whose oracle, graph quality or pictures depend on a setting (pointmaze: data.layout).
  std::function<void(EnvironmentSpec&, const RunConfig&)> bind_config = {};
};

}  // namespace gofresh::examples

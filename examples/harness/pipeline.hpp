// The RNet and graph stages shared by the example pipelines, cached in the output directory:
// a stage is reused when its key (what it was made from) matches the one recorded beside it.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include <CLI/CLI.hpp>

#include <charconv>
#include <functional>
#include <gofresh/core/archive.hpp>
#include <gofresh/core/parallel.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/graph/planner.hpp>
#include <gofresh/graph/quality.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <gofresh/reachability/pair_sampler.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>
#include <limits>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "cli.hpp"
#include "compare.hpp"
#include "policy_stage.hpp"

namespace gofresh::examples {

namespace fs = std::filesystem;
using nlohmann::json;

using gofresh::seconds_since;

/// Whether the artifact at `path` was written for `key` (its label); a damaged or foreign
/// file is reported and treated as missing. With `read_only` (an evaluation, which never
/// writes a training artifact) a missing or other artifact is an error instead, naming the
/// settings it differs in.
inline bool made_for(const std::string& program, const fs::path& path, const json& key,
                     const std::function<std::string(const fs::path&)>& label,
                     bool read_only = false) {
  auto refuse = [&](const std::string& why) {
    throw IoError(cat(path.string(), ": ", why,
                      "; --eval-only evaluates a trained run, so give the settings (seed, data, "
                      "budgets) it was trained with"));
  };
  if (!fs::exists(path)) {
    if (read_only) refuse("missing");
    return false;
  }
  try {
    const std::string recorded = label(path);
    if (recorded == key.dump()) return true;
    if (read_only) {
      std::vector<std::string> differ;
      json_differences(json::parse(recorded, nullptr, false), key, "", differ);
      std::string which;
      for (const auto& d : differ) which += (which.empty() ? "" : ", ") + d;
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

/// A trained (or reloaded) RNet and the key of what it was made from.
struct RNetStage {
  SiameseRNet<float> rnet;
  json key;
};

/// Trains the RNet on `data`, or reloads DIR/rnet<suffix>.bin when it was made from the same
/// inputs (the key it carries as its label). Writes results["rnet"] (per-epoch losses and
/// accuracy, also kept in DIR/rnet<suffix>.json).
inline RNetStage run_rnet_stage(const std::string& program, const fs::path& out,
                                const EpisodeDataset& data, const json& data_key,
                                std::uint64_t seed, const RNetConfig& model,
                                const PairSamplerConfig& sampler_config, RNetTrainerConfig trainer,
                                const std::string& suffix, StageLock* lock, json& results) {
  const auto start = std::chrono::steady_clock::now();
  trainer.seed = seed;
  RNetStage stage;
  stage.key = {{"data", data_key},
               {"model", config_json(model)},
               {"sampler", config_json(sampler_config)},
               {"trainer", config_json(trainer)}};
  const fs::path path = out / ("rnet" + suffix + ".bin");
  const fs::path meta = out / ("rnet" + suffix + ".json");
  json info;
  if (made_for(program, path, stage.key, rnet_label, lock == nullptr)) {
    stage.rnet = load_rnet<float>(path);
    if (fs::exists(meta)) info = read_json(meta);
    if (info.value("key", json()) != stage.key) info = json::object();
    info["cached"] = true;
    std::fprintf(stderr, "%s: reusing %s\n", program.c_str(), path.c_str());
  } else {
    lock->will_write();
    Rng rng(seed);
    stage.rnet = SiameseRNet<float>(model, rng);
    const PairSampler sampler(data, sampler_config);
    json epochs = json::array();
    train_rnet(stage.rnet, data, sampler, trainer, [&](const RNetEpoch& m) {
      epochs.push_back({{"epoch", m.epoch},
                        {"train_loss", m.train_loss},
                        {"val_loss", m.val_loss},
                        {"val_accuracy", m.val_accuracy},
                        {"seconds", m.seconds}});
      std::fprintf(
          stderr, "%s: rnet epoch %lld/%lld  train loss %.4f  val loss %.4f  val acc %.4f\n",
          program.c_str(), static_cast<long long>(m.epoch + 1),
          static_cast<long long>(trainer.epochs), m.train_loss, m.val_loss, m.val_accuracy);
    });
    save_rnet(path, stage.rnet, stage.key.dump());
    info = {{"key", stage.key}, {"epochs", epochs}, {"seconds", seconds_since(start)}};
    write_json(meta, info);
    info["cached"] = false;
  }
  info.erase("key");
  info["model"] = path.string();
  results["rnet"] = info;
  return stage;
}

/// The generic part of graph.quality in results.json.
inline json graph_quality_json(const GraphQuality& q, double far_distance) {
  return {{"rank_correlation", q.rank_correlation},
          {"pairs", q.pairs},
          {"edges", q.edges},
          {"far_distance", far_distance},
          {"far_edges", q.far_edges},
          {"far_edge_share", q.far_edge_share},
          {"max_edge_distance", q.max_edge_distance}};
}

/// One line of the graph's quality for the log: the generic measures, then `extra`.
inline void print_graph_quality(const std::string& program, const json& q,
                                const std::string& extra = {}) {
  std::fprintf(stderr,
               "%s: graph quality: hops vs oracle rank correlation %.3f; %lld of %lld edges "
               "longer than %.3g%s\n",
               program.c_str(), q["rank_correlation"].get<double>(),
               q["far_edges"].get<long long>(), q["edges"].get<long long>(),
               q["far_distance"].get<double>(), extra.c_str());
}

/// The graph memory of a run, and whether this run built it (rather than reloading it).
struct GraphStage {
  ReachabilityGraph graph;
  bool built = false;
};

/// Builds the graph memory, or reloads DIR/graph<suffix>.bin when it was made from the same
/// inputs (its label); a built graph is also exported as DIR/graph<suffix>.npz. Without a
/// `lock` (an evaluation) nothing is written and a missing graph is an error. Writes
/// results["graph"] (sizes, stage timings and, with `quality`, how well it follows the
/// environment).
inline GraphStage run_graph_stage(
    const std::string& program, const fs::path& out, const FoldedRNet<float>& folded,
    const EpisodeDataset& data, GraphBuilderConfig config, const json& rnet_key, std::uint64_t seed,
    const std::string& suffix,
    const std::function<json(const ReachabilityGraph&, const EpisodeDataset&)>& quality,
    StageLock* lock, json& results) {
  const auto start = std::chrono::steady_clock::now();
  config.seed = seed;
  const json key = {{"rnet", rnet_key}, {"builder", config_json(config)}};
  const fs::path path = out / ("graph" + suffix + ".bin");
  const fs::path meta = out / ("graph" + suffix + ".json");
  GraphStage stage;
  ReachabilityGraph& graph = stage.graph;
  const fs::path npz = out / ("graph" + suffix + ".npz");
  if (made_for(program, path, key, graph_label, lock == nullptr)) {
    graph = load_graph(path);
    std::fprintf(stderr, "%s: reusing %s\n", program.c_str(), path.c_str());
  } else {
    lock->will_write();
    graph = build_graph(folded, data, config, [&](const std::string& line) {
      std::fprintf(stderr, "%s: graph: %s\n", program.c_str(), line.c_str());
    });
    save_graph(path, graph, key.dump());
    write_json(meta, {{"key", key}});
    stage.built = true;
  }
  if (lock != nullptr && (stage.built || !fs::exists(npz))) {
    lock->will_write();
    export_graph_npz(npz, graph);
  }
  const bool cached = !stage.built;
  const auto& st = graph.stats;
  results["graph"] = {{"num_nodes", graph.num_nodes()},
                      {"num_edges", graph.graph.num_edges()},
                      {"directed", config.directed},
                      {"nearest_candidates", config.nearest_candidates},
                      {"trajectory_consistent", config.trajectory_consistent},
                      {"states_scanned", st.states_scanned},
                      {"states_reassigned", st.states_reassigned},
                      {"nodes_replaced", st.nodes_replaced},
                      {"transitions_used", st.transitions_used},
                      {"components_before_connection", st.components_before_connection},
                      {"connecting_edges", st.connecting_edges},
                      {"seconds", st.seconds_total()},
                      {"seconds_embed", st.seconds_embed},
                      {"seconds_nodes", st.seconds_nodes},
                      {"seconds_nearest", st.seconds_nearest},
                      {"seconds_edges", st.seconds_edges},
                      {"seconds_connect", st.seconds_connect},
                      {"seconds_paths", st.seconds_paths},
                      {"cached", cached},
                      {"file", path.string()}};
  std::fprintf(stderr, "%s: graph of %d nodes, %lld edges (%.1f s)\n", program.c_str(),
               graph.num_nodes(), static_cast<long long>(graph.graph.num_edges()),
               seconds_since(start));
  if (quality) results["graph"]["quality"] = quality(graph, data);
  return stage;
}

/// Budgets of one environment's pipeline.
struct Preset {
  Index episodes;
  Index length;
  RNetTrainerConfig rnet;
  GraphBuilderConfig graph;
  OfflineTrainerConfig trainer;
  Index buffer_capacity;
  Index eval_episodes;
  /// SAC's learning rate (critic and policy) for every method, when the budget calls for
  /// another than the reference's.
  std::optional<double> sac_lr = std::nullopt;
  /// The temperature T of GO-FRESH's RNet reward term sigmoid(logit / T), when the budget calls
  /// for another than the reference's 1.
  std::optional<double> reward_temperature = std::nullopt;
  /// SAC's entropy weight alpha for every method, when the budget calls for another.
  std::optional<double> sac_alpha = std::nullopt;
  /// Whether the policy networks read standardised observations (the reference: raw).
  bool normalize_observations = false;
  /// Leading goal entries the policy networks read as offsets from the observation (the
  /// reference: 0, absolute goals).
  Index relative_goal_dims = 0;
  /// The weight w of GO-FRESH's RNet reward term, when the budget calls for another than the
  /// reference's (1 for the maze and the walker, 100 for the pusher).
  std::optional<double> rnet_weight = std::nullopt;
  /// GO-FRESH's sub-goal and edge augmentations (GoFreshConfig::subgoals / edges), when an
  /// ablation turns one off (the reference: both on).
  std::optional<bool> subgoals = std::nullopt;
  std::optional<bool> edges = std::nullopt;
};

/// The reference's per-environment hyper-parameters of its "ours" and "baseline" configs.
struct MethodHyperParameters {
  SACConfig ours_sac;
  GoFreshConfig ours;
  SACConfig baseline_sac;
  HindsightConfig baseline;
};

/// The policy settings of `method` under a preset: GO-FRESH and its ablations take the "ours"
/// values (RNet-only rewards without the graph, sub-goals or edges), the HER family the
/// "baseline" ones, the oracle bound GO-FRESH's SAC settings and reward scale.
inline PolicySettings policy_settings_for(Method method, const Preset& p,
                                          const MethodHyperParameters& h) {
  PolicySettings s;
  s.trainer = p.trainer;
  s.buffer_capacity = p.buffer_capacity;
  s.eval = {.episodes = p.eval_episodes};
  if (uses_rnet(method)) {
    s.sac = h.ours_sac;
    s.gofresh = h.ours;
    if (method == Method::kRNetOnly) {
      s.gofresh.reward = GoFreshReward::kRNetOnly;
      s.gofresh.subgoals = false;
      s.gofresh.edges = false;
    }
  } else if (method == Method::kOracle) {
    s.sac = h.ours_sac;
    s.oracle_scale = h.ours.reward_scale;
  } else {
    s.sac = h.baseline_sac;
    s.hindsight = h.baseline;
  }
  if (p.sac_lr) s.sac.lr = *p.sac_lr;
  if (p.reward_temperature && uses_rnet(method)) s.gofresh.temperature = *p.reward_temperature;
  if (p.rnet_weight && uses_rnet(method)) s.gofresh.rnet_weight = *p.rnet_weight;
  if (p.subgoals && uses_rnet(method)) s.gofresh.subgoals = *p.subgoals;
  if (p.edges && uses_rnet(method)) s.gofresh.edges = *p.edges;
  if (p.sac_alpha) s.sac.alpha = *p.sac_alpha;
  s.normalize_observations = p.normalize_observations;
  s.relative_goal_dims = p.relative_goal_dims;
  return s;
}

/// The command line shared by the pipeline programs.
struct PipelineOptions {
  std::string preset = "small";
  std::string method = "gofresh";
  std::string data_dir;
  std::string eval_goals;
  std::optional<Index> episodes, length, rnet_epochs, policy_epochs, nearest_candidates;
  std::optional<Index> batch_size, updates_per_epoch;
  std::optional<double> sac_lr;
  std::optional<double> reward_temperature;
  std::optional<double> rnet_weight;
  std::optional<bool> subgoals, edge_augmentation;
  std::optional<double> sac_alpha;
  std::optional<bool> normalize_observations;
  std::optional<Index> relative_goal_dims;
  std::optional<bool> trajectory_consistent;
  std::uint64_t seed = 0;
  int threads = num_threads();
  std::string out;
  std::string stop_after = "policy";
  std::string planner = "both";
  Index planner_lookahead = 1;
  double planner_reach_logit = 0.0;
  std::optional<Index> planner_patience;  ///< default: twice the environment's tau_reach
  Index planner_direct_hops = GraphPlannerConfig{}.direct_hops;
  std::string planner_on_stall = "goal";
  bool eval_only = false;
  bool eval_trace = false;
  bool overwrite = false;
  CLI::App* compare = nullptr;
  std::vector<std::string> compare_files;
  std::string picture;
};

/// A CLI11 check for a setting the float networks read: a positive number that a float holds
/// as a normal number (a smaller one would be read as 0, a larger one as infinity).
inline std::string positive_float(const std::string& v) {
  double value = 0;
  const char* end = v.data() + v.size();
  const auto [stop, ec] = std::from_chars(v.data(), end, value);
  if (v.empty() || stop != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
    return cat("'", v, "' is not a number");
  constexpr double low = std::numeric_limits<float>::min(),
                   high = std::numeric_limits<float>::max();
  if (ec == std::errc::result_out_of_range || !(value >= low && value <= high))
    return cat(v, " is outside (0, 3.4e38]: it must be a positive number that a float holds (",
               "at least ", low, ")");
  return {};
}

/// Adds the pipeline's options and its `compare` subcommand to `app`.
inline void add_pipeline_options(CLI::App& app, PipelineOptions& o, const std::string& goals_help) {
  app.add_option("--method", o.method, "policy learning method")
      ->check(CLI::IsMember(method_names()));
  app.add_option("--preset", o.preset, "budget")->check(CLI::IsMember({"tiny", "small", "paper"}));
  app.add_option("--data", o.data_dir, "load this dataset instead of generating one");
  app.add_option("--episodes", o.episodes, "episodes to generate")->check(CLI::PositiveNumber);
  app.add_option("--length", o.length, "steps per generated episode")->check(CLI::PositiveNumber);
  app.add_option("--rnet-epochs", o.rnet_epochs, "override the preset's RNet epochs")
      ->check(CLI::PositiveNumber);
  app.add_option("--epochs", o.policy_epochs, "override the preset's policy epochs")
      ->check(CLI::PositiveNumber);
  app.add_option("--updates-per-epoch", o.updates_per_epoch,
                 "override the preset's SAC updates per epoch")
      ->check(CLI::PositiveNumber);
  app.add_option("--batch-size", o.batch_size, "override the preset's SAC batch size")
      ->check(CLI::Range(Index{2}, Index{1} << 20));
  app.add_option("--sac-lr", o.sac_lr, "override SAC's learning rate (critic and policy)")
      ->check(positive_float);
  app.add_option("--sac-alpha", o.sac_alpha, "override SAC's entropy weight alpha")
      ->check(positive_float);
  app.add_option("--normalize-observations", o.normalize_observations,
                 "policy networks read observations standardised by the dataset's mean and "
                 "standard deviation (default false: raw, as the reference)");
  app.add_option("--relative-goal-dims", o.relative_goal_dims,
                 "policy networks read the first K goal entries as offsets from the "
                 "observation's (default 0: absolute goals, as the reference)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--reward-temperature", o.reward_temperature,
                 "override the temperature T of GO-FRESH's RNet reward sigmoid(logit / T) "
                 "(the reference's is 1)")
      ->check(positive_float);
  app.add_option("--rnet-weight", o.rnet_weight,
                 "override the weight w of GO-FRESH's RNet reward term "
                 "w (sigmoid(logit / T) - 1) (the reference's is 1, 100 for the pusher)")
      ->check(positive_float);
  app.add_option("--subgoals", o.subgoals,
                 "GO-FRESH's sub-goal augmentation: goals along the graph path, rewarded "
                 "(default true, as the paper; false for the ablation)");
  app.add_option("--edge-augmentation", o.edge_augmentation,
                 "GO-FRESH's edge augmentation: dataset transitions of the path's edges "
                 "(default true, as the paper; false for the ablation)");
  app.add_option("--nearest-candidates", o.nearest_candidates,
                 cat("graph: NN_out/NN_in over the K nodes nearest in embedding space (default ",
                     kDefaultNearestCandidates, "; 0: all nodes, the paper's rule)"))
      ->check(CLI::NonNegativeNumber);
  app.add_option("--trajectory-consistent", o.trajectory_consistent,
                 "graph: move nearest nodes that disagree with their trajectories (default "
                 "true; false: the paper's rule)");
  app.add_option("--eval-goals", o.eval_goals, goals_help);
  app.add_option("--seed", o.seed, "random seed")->check(check_seed, "seed");
  app.add_option("--threads", o.threads, "worker threads")->check(CLI::PositiveNumber);
  app.add_option("--out", o.out, "output directory");
  app.add_option("--planner", o.planner,
                 "evaluation: condition the policy on the goal itself (none), on waypoints of "
                 "the graph memory (graph), or both: the goal itself, and the final evaluation "
                 "also with waypoints (default both)")
      ->check(CLI::IsMember({"none", "graph", "both"}));
  app.add_option("--planner-lookahead", o.planner_lookahead,
                 "evaluation with --planner graph: hops along the path to the waypoint (default "
                 "1, the next node)")
      ->check(CLI::PositiveNumber);
  app.add_option("--planner-reach-logit", o.planner_reach_logit,
                 "evaluation with --planner graph: a waypoint is reached when the RNet's logit "
                 "from the state to it exceeds this (default 0, sigmoid 0.5)");
  app.add_option("--planner-patience", o.planner_patience,
                 "evaluation with the planner: steps a waypoint is held without being reached "
                 "before the planner gives it up (--planner-on-stall; default twice tau_reach, "
                 "0: until reached)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--planner-direct-hops", o.planner_direct_hops,
                 cat("evaluation with the planner: the goal itself once its node is at most this "
                     "many hops away (default ",
                     GraphPlannerConfig{}.direct_hops, "; 0: the lookahead)"))
      ->check(CLI::NonNegativeNumber);
  app.add_option("--planner-on-stall", o.planner_on_stall,
                 "evaluation with the planner: what a waypoint not reached within the patience "
                 "gives way to: the goal itself for the rest of the episode (goal), or the next "
                 "waypoint (next)")
      ->check(CLI::IsMember({"goal", "next"}));
  app.add_flag("--eval-only", o.eval_only,
               "evaluate the method's trained policy (its checkpoint) without training, on "
               "the run's goals or those of --eval-goals; writes "
               "OUT/<method>/eval-<planner>[-<goal file's stem>].json");
  app.add_flag("--eval-trace", o.eval_trace,
               "with --eval-only: write every episode's observations and waypoints to "
               "OUT/<method>/trace-<planner>.jsonl");
  app.add_flag("--overwrite", o.overwrite,
               "replace the results of other settings in OUT/<method> (by default they are "
               "kept and the run is refused)");
  app.add_option("--stop-after", o.stop_after, "last stage to run")
      ->check(CLI::IsMember({"rnet", "graph", "policy"}));
  o.compare = app.add_subcommand("compare", "tabulate and draw result files of several runs");
  o.compare->add_option("results", o.compare_files, "results.json files")->required();
  o.compare->add_option("--picture", o.picture, "write a bar chart of success per group (SVG)");
}

/// What differs between the environments of the pipeline.
template <GoalEnvironment E>
struct EnvironmentSpec {
  std::string program;      ///< name in messages ("umaze")
  std::string groups_key;   ///< results.json key of the per-group results ("rooms")
  std::string group_label;  ///< label of a group in tables ("room")
  RNetConfig rnet;
  Index tau_reach;
  /// The preset's budgets.
  std::function<Preset(const std::string&)> preset;
  /// The reference's hyper-parameters.
  MethodHyperParameters hyper;
  /// Generates the preset's dataset.
  std::function<EpisodeDataset(const Preset&, std::uint64_t seed)> generate;
  /// Optional: checks a dataset (its file or directory, "" when generated) before any stage
  /// runs, for what this environment's graph quality, oracle or pictures read of it.
  std::function<void(const EpisodeDataset&, const std::string& source, Method)> check_data;
  /// Optional: the ground-truth distance between two dataset states (--method oracle).
  std::function<double(const EpisodeDataset&, Index s, Index g)> oracle_distance;
  /// Optional: how well the graph follows the environment (results.json graph.quality; it
  /// prints its own line).
  std::function<json(const ReachabilityGraph&, const EpisodeDataset&)> graph_quality;
  /// Optional: pictures of episodes of the trained policy with and without the planner
  /// (method dir, planner, policy, results).
  std::function<void(const fs::path&, const GraphPlanner<FoldedRNet<float>>&, const BatchPolicy&,
                     json&)>
      planner_pictures;
  /// Optional: pictures of the graph stage (out dir, graph, model, results).
  std::function<void(const fs::path&, const ReachabilityGraph&, const FoldedRNet<float>&, json&)>
      pictures;
  /// Optional: extra lines to print after the table (from results.json).
  std::function<void(const json&)> report;
};

/// Prints the table of `files` and draws it when asked (the `compare` subcommand).
template <GoalEnvironment E>
int run_compare(const EnvironmentSpec<E>& spec, const PipelineOptions& o) {
  const auto summaries = summarize_results(o.compare_files, spec.groups_key);
  std::printf("%s", results_table(summaries, spec.group_label).c_str());
  if (!o.picture.empty()) {
    draw_comparison_svg(o.picture, summaries, spec.group_label);
    std::fprintf(stderr, "%s: wrote %s\n", spec.program.c_str(), o.picture.c_str());
  }
  return 0;
}

/// The planner the options ask for in an environment of `tau_reach` (it finds nodes by the rule
/// the memory records).
inline GraphPlannerConfig planner_config(const PipelineOptions& o, Index tau_reach) {
  return {
      .reach_logit = o.planner_reach_logit,
      .lookahead = o.planner_lookahead,
      .direct_hops = o.planner_direct_hops,
      .patience = o.planner_patience.value_or(2 * tau_reach),
      .on_stall = o.planner_on_stall == "next" ? PlannerStall::kNextWaypoint : PlannerStall::kGoal};
}

/// The name of an evaluation-only result file: eval-<planner>[-<goal file's stem>].json, the
/// planner "none-and-graph..." when both ways are evaluated.
inline std::string eval_only_file_name(const PipelineOptions& o, Index tau_reach) {
  const std::string planned = planner_label(planner_config(o, tau_reach));
  const std::string label = o.planner == "none"    ? planner_label(0)
                            : o.planner == "graph" ? planned
                                                   : "none-and-" + planned;
  return "eval-" + label + goals_label(o.eval_goals) + ".json";
}

/// Refuses to replace a result file of another trained policy or other settings: the earlier
/// result is kept unless the run was asked to --overwrite.
/// @throws std::invalid_argument naming the file and what differs.
inline void check_replacement(const fs::path& path, const json& config, const std::string& id,
                              bool overwrite) {
  if (overwrite || !fs::exists(path)) return;
  json previous;
  try {
    previous = read_json(path);
  } catch (const IoError&) {
    return;  // not a result: nothing to keep
  }
  if (!previous.is_object()) return;
  json before = previous.value("config", json());
  json now = config;
  for (json* c : {&before, &now})
    if (c->is_object()) c->erase("threads");
  const json* policy = previous.contains("policy") ? &previous["policy"] : nullptr;
  const bool same_policy =
      policy == nullptr || !policy->is_object() || !policy->contains("id") ||
      ((*policy)["id"].is_string() && (*policy)["id"].get<std::string>() == id);
  if (before == now && same_policy) return;
  std::vector<std::string> differ;
  json_differences(before, now, "config", differ);
  if (differ.empty()) differ.push_back("the trained policy (policy.id)");
  std::string which;
  for (const auto& d : differ) which += (which.empty() ? "" : ", ") + d;
  throw std::invalid_argument(cat(path.string(), " holds the results of other settings (", which,
                                  "); choose another --out, or add --overwrite to replace them"));
}

/// The whole pipeline: dataset, RNet, graph (for the methods that use them), offline SAC and
/// evaluation in `env`. Results go to OUT/<method>/results.json (OUT/results.json when it
/// stops before the policy; OUT/<method>/eval-....json for --eval-only, which writes nothing
/// else); the table of the run is printed at the end.
/// @throws std::invalid_argument for contradictory options, IoError for files at fault.
template <GoalEnvironment E>
int run_pipeline(const EnvironmentSpec<E>& spec, const PipelineOptions& o, const E& env) {
  if (o.eval_only && o.stop_after != "policy")
    throw std::invalid_argument(cat("--eval-only evaluates a trained policy, --stop-after ",
                                    o.stop_after, " stops before it: give one of the two"));
  if (o.out.empty()) throw std::invalid_argument("--out: the output directory is empty");
  if (o.eval_trace && !o.eval_only)
    throw std::invalid_argument("--eval-trace traces an evaluation: give it with --eval-only");
  set_num_threads(o.threads);
  const Method method = parse_method(o.method);
  Preset p = spec.preset(o.preset);
  if (o.episodes) p.episodes = *o.episodes;
  if (o.length) p.length = *o.length;
  if (o.rnet_epochs) p.rnet.epochs = *o.rnet_epochs;
  if (o.policy_epochs) p.trainer.epochs = *o.policy_epochs;
  if (o.updates_per_epoch) p.trainer.updates_per_epoch = *o.updates_per_epoch;
  if (o.batch_size) p.trainer.batch_size = *o.batch_size;
  if (o.sac_lr) p.sac_lr = *o.sac_lr;
  if (o.reward_temperature) p.reward_temperature = *o.reward_temperature;
  if (o.rnet_weight) p.rnet_weight = *o.rnet_weight;
  if (o.subgoals) p.subgoals = *o.subgoals;
  if (o.edge_augmentation) p.edges = *o.edge_augmentation;
  if (o.sac_alpha) p.sac_alpha = *o.sac_alpha;
  if (o.normalize_observations) p.normalize_observations = *o.normalize_observations;
  if (o.relative_goal_dims) p.relative_goal_dims = *o.relative_goal_dims;
  // Checked here, before minutes of RNet and graph, not when the networks are made.
  if (p.relative_goal_dims > env.obs_dim())
    throw std::invalid_argument(cat("--relative-goal-dims ", p.relative_goal_dims, ": ",
                                    spec.program, "'s observations have ", env.obs_dim(),
                                    " entries"));
  check_utf8("--out", o.out);
  check_utf8("--data", o.data_dir);
  check_utf8("--eval-goals", o.eval_goals);
  const fs::path out = o.out;
  const fs::path method_dir = out / o.method;
  const bool policy_stage = o.stop_after == "policy";
  // An evaluation writes its result file alone; a training run its directories.
  fs::create_directories(policy_stage ? method_dir : out);
  if (!o.eval_only) remove_stale_temporaries(out);
  json results;
  results["config"] = {{"preset", o.preset}, {"method", o.method},
                       {"seed", o.seed},     {"threads", o.threads},
                       {"data", o.data_dir}, {"episodes", p.episodes},
                       {"length", p.length}, {"eval_goals", o.eval_goals}};
  if (o.nearest_candidates) p.graph.nearest_candidates = *o.nearest_candidates;
  if (o.trajectory_consistent) p.graph.trajectory_consistent = *o.trajectory_consistent;
  // The policy depends on the graph's rule.
  results["config"]["nearest_candidates"] = p.graph.nearest_candidates;
  results["config"]["trajectory_consistent"] = p.graph.trajectory_consistent;
  // Budget overrides name the run too, so that compare does not average it with the preset's.
  // Those of the policy stage alone are kept out of the RNet's key below.
  if (o.rnet_epochs) results["config"]["rnet_epochs"] = *o.rnet_epochs;
  json policy_overrides = json::object();
  if (o.policy_epochs) policy_overrides["epochs"] = *o.policy_epochs;
  if (o.updates_per_epoch) policy_overrides["updates_per_epoch"] = *o.updates_per_epoch;
  if (o.batch_size) policy_overrides["batch_size"] = *o.batch_size;
  if (o.sac_lr) policy_overrides["sac_lr"] = *o.sac_lr;
  if (o.reward_temperature) policy_overrides["reward_temperature"] = *o.reward_temperature;
  if (o.rnet_weight) policy_overrides["rnet_weight"] = *o.rnet_weight;
  if (o.subgoals) policy_overrides["subgoals"] = *o.subgoals;
  if (o.edge_augmentation) policy_overrides["edge_augmentation"] = *o.edge_augmentation;
  if (o.sac_alpha) policy_overrides["sac_alpha"] = *o.sac_alpha;
  if (o.normalize_observations)
    policy_overrides["normalize_observations"] = *o.normalize_observations;
  if (o.relative_goal_dims) policy_overrides["relative_goal_dims"] = *o.relative_goal_dims;
  results["config"].update(policy_overrides);
  const fs::path results_path = !policy_stage ? out / "results.json"
                                : o.eval_only ? method_dir / eval_only_file_name(o, spec.tau_reach)
                                              : method_dir / "results.json";
  const bool plan = o.planner != "none";
  // One run at a time writes a directory of results; the RNet and graph files it shares with
  // runs of other methods are locked apart (StageLock).
  const fs::path lock_dir = policy_stage ? method_dir : out;
  const DirectoryLock lock(lock_dir);
  if (!o.eval_only) remove_stale_temporaries(lock_dir);
  std::optional<StageLock> stage_lock;
  if (!o.eval_only) stage_lock.emplace(out, spec.program);
  StageLock* const stages = stage_lock ? &*stage_lock : nullptr;
  auto finish = [&] {
    if (stage_lock) stage_lock->done_writing();
    if (!policy_stage && fs::exists(results_path)) {
      json previous;
      try {
        previous = read_json(results_path);
      } catch (const IoError&) {
      }
      if (previous.is_object() && previous.value("config", json()) != results["config"])
        std::fprintf(stderr, "%s: warning: replacing %s, the results of other settings\n",
                     spec.program.c_str(), results_path.c_str());
    }
    write_json(results_path, results);
    std::fprintf(stderr, "%s: wrote %s\n", spec.program.c_str(), results_path.c_str());
    if (policy_stage) {
      std::printf("%s", results_table(summarize_results({results_path.string()}, spec.groups_key),
                                      spec.group_label)
                            .c_str());
      if (spec.report) spec.report(results);
    }
    return 0;
  };

  // Stage 1: the dataset.
  auto start = std::chrono::steady_clock::now();
  const EpisodeDataset data =
      o.data_dir.empty() ? spec.generate(p, o.seed) : io::load_dataset(o.data_dir);
  if (data.obs_dim() != env.obs_dim() || data.act_dim() != env.act_dim())
    throw IoError(cat(o.data_dir, ": observations have ", data.obs_dim(),
                      " dimensions and actions ", data.act_dim(), ", the environment has ",
                      env.obs_dim(), " and ", env.act_dim()));
  if (spec.check_data) spec.check_data(data, o.data_dir, method);
  if (const double largest =
          data.empty() ? 0.0 : static_cast<double>(data.observations().cwiseAbs().maxCoeff());
      largest > 1e6)
    std::fprintf(stderr,
                 "%s: warning: observations reach %.3g in magnitude; float networks train "
                 "poorly on such values (rescale the data)\n",
                 spec.program.c_str(), largest);
  results["dataset"] = {{"episodes", data.num_episodes()},
                        {"transitions", data.num_transitions()},
                        {"seconds", seconds_since(start)}};
  std::fprintf(stderr, "%s: dataset of %lld episodes, %lld transitions (%.1f s)\n",
               spec.program.c_str(), static_cast<long long>(data.num_episodes()),
               static_cast<long long>(data.num_transitions()), seconds_since(start));

  PolicySettings settings = policy_settings_for(method, p, spec.hyper);
  if (method == Method::kOracle && spec.oracle_distance)
    settings.oracle_distance = [&](Index s, Index g) { return spec.oracle_distance(data, s, g); };
  json run_config = results["config"];
  run_config.erase("threads");  // results do not depend on it
  json policy_key = {{"config", run_config},
                     {"settings", settings_json(settings)},
                     {"eval_goals_count", env.num_goals()}};
  // The goals by their content: a goal file edited in place is another evaluation.
  if (!o.eval_goals.empty()) policy_key["eval_goals_digest"] = file_digest(o.eval_goals);
  if (!o.data_dir.empty()) policy_key["data_content"] = cat(std::hex, data.content_digest());
  // Before training (an evaluation writes nothing but its file, and checks it after the
  // stages, so that a wrong seed or setting is named by the stage it changes).
  auto check_results_file = [&] {
    if (policy_stage)
      check_replacement(results_path, results["config"], policy_id(policy_key), o.overwrite);
  };
  if (!o.eval_only) check_results_file();
  PolicyRun run{.dir = method_dir,
                .method = method,
                .settings = settings,
                .groups_key = spec.groups_key,
                .key = policy_key,
                .seed = o.seed,
                .eval_only = o.eval_only,
                .plan_both = o.planner == "both",
                .trace = o.eval_only && o.eval_trace,
                .with_policy = {}};
  if (!uses_rnet(method) && !plan) {
    if (o.eval_only) check_results_file();
    if (policy_stage)
      results.update(run_policy_stage<E, FoldedRNet<float>>(spec.program, run, data, env, nullptr,
                                                            nullptr, nullptr, nullptr));
    return finish();
  }

  // Stage 2: the RNet (the undirected ablation trains an undirected one; the planner of the
  // other methods uses GO-FRESH's).
  const bool directed = method != Method::kUndirected;
  // Generated data is its configuration; loaded data its content (new files at the same path
  // are new data).
  json data_key = o.data_dir.empty() ? json(run_config)
                                     : json{{"path", o.data_dir},
                                            {"content", cat(std::hex, data.content_digest())}};
  if (data_key.is_object()) {
    for (const char* k : {"method", "eval_goals", "nearest_candidates", "trajectory_consistent"})
      data_key.erase(k);
    for (const auto& [k, v] : policy_overrides.items()) data_key.erase(k);
  }
  const auto stage = run_rnet_stage(spec.program, out, data, data_key, o.seed, spec.rnet,
                                    {.tau_reach = spec.tau_reach, .directed = directed}, p.rnet,
                                    directed ? "" : "-undirected", stages, results);
  if (o.stop_after == "rnet") return finish();

  // Stage 3: the graph memory.
  const FoldedRNet<float> folded = stage.rnet.fold();
  p.graph.directed = directed;
  const GraphStage graph_stage =
      run_graph_stage(spec.program, out, folded, data, p.graph, stage.key, o.seed,
                      directed ? "" : "-undirected", spec.graph_quality, stages, results);
  const ReachabilityGraph& graph = graph_stage.graph;
  if (directed && spec.pictures && stages != nullptr &&
      (graph_stage.built || !fs::exists(out / "graph.svg"))) {
    stages->will_write();
    spec.pictures(out, graph, folded, results);
  }
  if (stage_lock) stage_lock->done_writing();
  if (o.stop_after == "graph") return finish();

  // Stage 4: offline SAC on relabeled data, then evaluation.
  if (o.eval_only) check_results_file();
  const Matrix<float> embeddings = uses_rnet(method) ? embed_states(folded, data) : Matrix<float>();
  const GraphPlanner<FoldedRNet<float>> planner(graph, folded, planner_config(o, spec.tau_reach));
  if (plan && spec.planner_pictures && !o.eval_only)
    run.with_policy = [&](const BatchPolicy& policy) {
      spec.planner_pictures(method_dir, planner, policy, results);
    };
  results.update(run_policy_stage(spec.program, run, data, env, &graph, &folded,
                                  uses_rnet(method) ? &embeddings : nullptr,
                                  plan ? &planner : nullptr));
  return finish();
}

/// The main of a pipeline program: parses the shared options (output in out/<program> by
/// default), then runs `compare` or the whole pipeline in the environment `make_env(options)`
/// returns. Errors, from the command line on, are printed and give exit code 1.
template <GoalEnvironment E, class MakeEnv>
int pipeline_main(int argc, char** argv, const std::string& title, const std::string& goals_help,
                  const EnvironmentSpec<E>& spec, MakeEnv make_env) {
  return run_main(spec.program.c_str(), [&] {
    CLI::App app{title};
    PipelineOptions o;
    o.out = "out/" + spec.program;
    add_pipeline_options(app, o, goals_help);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    if (o.compare->parsed()) return run_compare(spec, o);
    const E env = make_env(o);
    return run_pipeline(spec, o, env);
  });
}

}  // namespace gofresh::examples

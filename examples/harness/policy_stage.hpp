// The policy stage shared by the example pipelines: pick the relabeler of a method, train SAC
// offline with checkpoints and per-epoch metrics, evaluate, and summarise the results as JSON.
#pragma once

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/memory.hpp>
#include <gofresh/data/observation_normalizer.hpp>
#include <gofresh/graph/planner.hpp>
#include <gofresh/graph/reachability_graph.hpp>
#include <gofresh/relabel/actionable_models.hpp>
#include <gofresh/relabel/graph_reward.hpp>
#include <gofresh/relabel/hindsight.hpp>
#include <gofresh/relabel/oracle.hpp>
#include <gofresh/rl/evaluation.hpp>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/offline_trainer.hpp>
#include <gofresh/rl/sac.hpp>

#include "cli.hpp"
#include "compare.hpp"
#include "files.hpp"
#include "methods.hpp"
#include "run_config.hpp"
#include "stage_cache.hpp"
#include "stages.hpp"

namespace gofresh::examples {

namespace fs = std::filesystem;
using nlohmann::json;

/// The evaluation's planner as results name it: "none" (lookahead 0: no planner), "graph"
/// (waypoints one hop ahead), or "graph-L<k>" for a lookahead of k hops; "-R<logit>" follows
/// when waypoints count as reached at another logit than 0.
inline std::string planner_label(Index lookahead, double reach_logit = 0.0) {
  if (lookahead <= 0) return "none";
  std::string label = lookahead == 1 ? std::string("graph") : cat("graph-L", lookahead);
  if (reach_logit != 0.0) label += cat("-R", reach_logit);
  return label;
}

/// The label of a planner's settings: planner_label, then what departs from the library's
/// defaults (GraphPlannerConfig): "-D<hops>" for other direct hops, "-P<patience>" for another
/// patience, for another on_stall "-g" (the goal), "-n" (the next waypoint) or "-b" (back off),
/// "-K" when the goal is kept, "-X<steps>" for detours after that many steps without progress
/// and "-x<edges>" for another max_detours, "-J<hops>" for joins weighed otherwise.
inline std::string planner_label(const GraphPlannerConfig& c) {
  const GraphPlannerConfig defaults;
  std::string label = planner_label(c.lookahead, c.reach_logit);
  if (std::max(c.direct_hops, c.lookahead) != std::max(defaults.direct_hops, c.lookahead))
    label += cat("-D", c.direct_hops);
  if (c.patience != defaults.patience) label += cat("-P", c.patience);
  if (c.on_stall != defaults.on_stall)
    label += c.on_stall == PlannerStall::kGoal           ? "-g"
             : c.on_stall == PlannerStall::kNextWaypoint ? "-n"
                                                         : "-b";
  if (c.keep_goal) label += "-K";
  if (c.detour_patience > 0) {
    label += cat("-X", c.detour_patience);
    if (c.max_detours != defaults.max_detours) label += cat("-x", c.max_detours);
  }
  if (c.join_hops != defaults.join_hops) label += cat("-J", c.join_hops);
  return label;
}

/// The label of a goal gain in result file names: "" when it is off, else "-gain<g>-r<radius>".
inline std::string goal_gain_label(const GoalGainConfig& c) {
  return c.active() ? cat("-gain", c.gain, "-r", c.radius) : "";
}

/// The suffix an evaluation on a goal file adds to its result file's name: "" for the built-in
/// goals, else "-" and the file's stem, characters other than letters, digits, '-' and '_' as
/// '_'.
inline std::string goals_label(const std::string& goals_file) {
  if (goals_file.empty()) return "";
  std::string stem = fs::path(goals_file).stem().string();
  for (char& ch : stem)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  return "-" + stem;
}

using Agent = SAC<GaussianActor<float>, TwinCritic<float>>;

/// The memory a run plans and relabels with: the graph, the reachability model, and the planner
/// on them (GraphPlanner keeps references to both).
template <class Model>
struct MemoryView {
  const ReachabilityGraph& memory;
  const Model& model;
  const GraphPlanner<Model>& planner;
};

/// The ground-truth distance between dataset states s and g (--method oracle).
using OracleDistance = std::function<double(Index, Index)>;

/// Calls body(relabeler) with the relabeler of `method`. Methods on the RNet need the graph,
/// the reachability model and the dataset's embeddings; Actionable Models reads the agent's
/// current critic and samples its current policy (noise from the agent's own stream, so a
/// resumed run stays exact).
template <class Model, class Body>
void with_relabeler(Method method, const EpisodeDataset& data,
                    const std::optional<MemoryView<Model>>& memory, const Matrix<float>& embeddings,
                    const PolicyConfig& policy, const OracleDistance& oracle_distance, Agent& agent,
                    Body&& body) {
  switch (method) {
    case Method::kGoFresh:
    case Method::kRNetOnly:
    case Method::kUndirected: {
      GOFRESH_EXPECTS(memory.has_value() && embeddings.cols() == data.num_states(),
                      cat(method_name(method), " needs the memory, the RNet and the embeddings"));
      GoFreshRelabeler<Model> r(data, memory->memory, memory->model, embeddings, policy.gofresh);
      body(r);
      return;
    }
    case Method::kOracle: {
      GOFRESH_EXPECTS(static_cast<bool>(oracle_distance),
                      "oracle: this environment has no oracle distance");
      OracleRelabeler r(data, oracle_distance, OracleReward::kDense, 0.0, policy.oracle_scale);
      body(r);
      return;
    }
    case Method::kHER: {
      HERRelabeler r(data, policy.hindsight);
      body(r);
      return;
    }
    case Method::kHERU: {
      HERURelabeler r(data, policy.hindsight);
      body(r);
      return;
    }
    case Method::kAM: {
      auto critic = [&agent](const Matrix<float>& obs, const Matrix<float>& act,
                             const Matrix<float>& goal, RowVector<float>& q) {
        q = agent.critic().forward(obs, act, goal).row(0);
      };
      auto sample = [&agent](const Matrix<float>& obs, const Matrix<float>& goal,
                             Matrix<float>& actions) {
        Matrix<float> noise(agent.actor().act_dim(), obs.cols());
        fill_normal(agent.rng(), noise);
        agent.actor().sample(obs, goal, noise);
        actions = agent.actor().action();
      };
      auto r = make_actionable_models(data, policy.hindsight, critic, sample);
      body(r);
      return;
    }
  }
}

/// The evaluation summary as JSON: final.{success, distance, median_distance}, anytime.success,
/// episodes, and the same per goal group under `groups_key`.
inline json evaluation_json(const EvaluationResult& r, const std::string& groups_key) {
  auto one = [](const EvaluationSummary& s) {
    json j{{"final",
            {{"success", s.final_success},
             {"distance", s.final_distance},
             {"median_distance", s.median_final_distance}}},
           {"anytime", {{"success", s.anytime_success}}},
           {"episodes", s.episodes}};
    for (const auto& [name, v] : s.metrics) j["final"][name] = v;
    return j;
  };
  json j = one(r.overall);
  j[groups_key] = json::object();
  for (const auto& [name, s] : r.groups) j[groups_key][name] = one(s);
  j["seconds"] = r.seconds;
  return j;
}

inline std::string format_duration(double seconds) {
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return cat(s / 3600, "h", (s % 3600) / 60, "m");
  if (s >= 60) return cat(s / 60, "m", s % 60, "s");
  return cat(s, "s");
}

/// A goal-conditioned policy on batches: obs_dim x n observations and goals to act_dim x n
/// actions.
using BatchPolicy = std::function<Matrix<float>(const Matrix<float>&, const Matrix<float>&)>;

/// What the policy stage of a run writes and reads besides its config.
struct PolicyRun {
  std::filesystem::path dir;  ///< metrics.jsonl, checkpoint.bin, checkpoint.json
  std::string groups_key;     ///< results.json key of the per-group results
  /// What the policy is trained from (StageKeys::policy) and evaluated on (StageKeys::eval):
  /// a checkpoint of another policy key is not resumed, its evaluations are kept only under the
  /// same evaluation key.
  nlohmann::json key;
  nlohmann::json eval_key;
  bool eval_only = false;  ///< evaluate the checkpoint's policy once, no training
  /// Evaluations only: write every episode's steps (observation, waypoint) to
  /// dir/trace-<planner>.jsonl.
  bool trace = false;
  /// Optional: called with the trained policy (deterministic actions) at the end.
  std::function<void(const BatchPolicy&)> with_policy;
  /// The oracle's distance (Method::kOracle only).
  OracleDistance oracle_distance;
};

/// Trains the policy of `c.policy` and evaluates it in `env` as `c.eval` says, in `run.dir`:
/// metrics per epoch in dir/metrics.jsonl, checkpoints in dir/checkpoint.bin (resumed when its
/// label holds the same policy key), progress with an ETA on stderr. With a planner (`memory`
/// and eval.mode graph or both), evaluations condition the policy on its waypoints (with
/// "both", the periodic ones do not, and the final one runs both ways). A checkpoint evaluated
/// under another evaluation key is resumed without its evaluations, and a finished one is
/// evaluated afresh. With `eval_only` the checkpoint's policy is evaluated once (an unfinished
/// one with a warning, marked "complete": false). Returns {"policy": ..., "eval": ...,
/// "eval_planned": ..., "eval_history": [...]} for results.json.
/// @throws IoError for eval_only without a checkpoint of this key; std::invalid_argument when
/// the networks' dimensions do not match the data.
template <GoalEnvironment E, class Model>
nlohmann::json run_policy_stage(const std::string& program, const RunConfig& c,
                                const PolicyRun& run, const EpisodeDataset& data, const E& env,
                                const std::optional<MemoryView<Model>>& memory) {
  using nlohmann::json;
  const fs::path& dir = run.dir;
  const Method method = parse_method(c.policy.method);
  const PolicyConfig& settings = c.policy;
  const std::string& groups_key = run.groups_key;
  const json& key = run.key;
  const std::uint64_t seed = stage_seed(c.policy.trainer.seed, c.seed);
  const GraphPlanner<Model>* planner = memory && c.eval.mode != "none" ? &memory->planner : nullptr;
  make_directories(dir);
  const auto start = std::chrono::steady_clock::now();
  Rng init(seed ^ 0x5ac);
  GoalNetworkConfig net = settings.networks;
  for (auto [field, value, of_data] : {std::tuple{"obs_dim", &net.obs_dim, data.obs_dim()},
                                       std::tuple{"act_dim", &net.act_dim, data.act_dim()}}) {
    if (*value != 0 && *value != of_data)
      throw std::invalid_argument(cat("policy.networks.", field, " is ", *value, ", the data's is ",
                                      of_data, " (0 takes the data's)"));
    *value = of_data;
  }
  {
    // About: the batch and the activations and gradients of the five networks' passes of an
    // update, per sample; the replay buffer's slots; the standardised copy of the data.
    const double per_sample =
        4.0 * (8.0 * static_cast<double>(3 * net.head_layers * net.head_hidden +
                                         net.trunk_layers * net.hidden) +
               static_cast<double>(4 * net.obs_dim + net.act_dim));
    const double data_bytes =
        4.0 * static_cast<double>(data.num_states() * (data.obs_dim() + data.sim_dim()) +
                                  data.num_transitions() * data.act_dim());
    check_memory(per_sample * static_cast<double>(settings.trainer.batch_size) +
                     static_cast<double>(settings.buffer_capacity) *
                         (32.0 + 4.0 * static_cast<double>(net.act_dim)) +
                     (settings.normalize_observations ? data_bytes : 0.0),
                 cat("SAC at batch ", settings.trainer.batch_size, " with a replay buffer of ",
                     settings.buffer_capacity));
  }
  GaussianActor<float> actor(net, init);
  TwinCritic<float> critic(net, init);
  SACConfig sac_config = settings.sac;
  sac_config.seed = stage_seed(sac_config.seed, c.seed);
  Agent agent(std::move(actor), std::move(critic), sac_config);
  // With normalized observations the buffer and the relabelers read a standardised copy of the
  // dataset (the same indices, so the graph, the embeddings and oracle distances on indices
  // carry over); the policy sees standardised states and goals at evaluation too.
  const ObservationNormalizer normalizer = settings.normalize_observations
                                               ? ObservationNormalizer::fit(data)
                                               : ObservationNormalizer::identity(data.obs_dim());
  const EpisodeDataset normalized_data =
      settings.normalize_observations ? normalizer.normalized(data) : EpisodeDataset();
  // The dataset as the policy sees it.
  const EpisodeDataset& pdata = settings.normalize_observations ? normalized_data : data;
  const auto agent_act = [&](Agent& a, const Matrix<float>& obs, const Matrix<float>& goal) {
    if (!settings.normalize_observations) return Matrix<float>(a.act(obs, goal));
    return Matrix<float>(a.act(normalizer(obs), normalizer(goal)));
  };
  ReplayBuffer buffer(pdata, settings.buffer_capacity);
  OfflineTrainerConfig trainer_config = settings.trainer;
  trainer_config.seed = seed;
  const EvaluationConfig eval_config{
      .episodes = c.eval.episodes, .seed = c.seed, .max_steps = c.eval.max_steps};

  json out;
  json history = json::array();
  json final_planned;  // the final evaluation with the planner, when it runs both ways
  std::vector<std::string> metric_lines;
  const bool both = planner != nullptr && c.eval.mode == "both";
  // The dataset's embeddings, for the relabelers on the RNet.
  const Matrix<float> embeddings =
      memory && uses_rnet(method) ? embed_states(memory->model, data) : Matrix<float>();
  with_relabeler(
      method, pdata, memory, embeddings, settings, run.oracle_distance, agent,
      [&](auto& relabeler) {
        OfflineTrainer trainer(agent, relabeler, buffer, trainer_config);
        // The checkpoint carries its key and the evaluations so far as its label, so a
        // checkpoint of another run (or a half-finished pair of files) is never resumed.
        const fs::path checkpoint = dir / "checkpoint.bin";
        const fs::path checkpoint_meta = dir / "checkpoint.json";
        json checkpoint_key;  // the key of a checkpoint not resumed, to say how it differs
        bool same_evaluation = false;
        if (fs::exists(checkpoint)) {
          json meta;
          try {
            meta = json::parse(trainer.label(checkpoint));
          } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: %s: not resuming from %s (%s)\n", program.c_str(),
                         method_name(method).c_str(), checkpoint.c_str(), e.what());
          }
          // The policy is the same when its key is; its evaluations so far are of this run's
          // evaluation only when the evaluation key is too.
          const json meta_key = meta.is_object() ? meta.value("key", json()) : json();
          if (meta.is_object() && meta_key == key) {
            trainer.load(checkpoint);
            same_evaluation = meta.value("eval_key", json()) == run.eval_key;
            if (same_evaluation) {
              history = meta.value("eval_history", json::array());
              final_planned = meta.value("final_planned", json());
            } else if (!run.eval_only) {
              std::fprintf(
                  stderr,
                  "%s: %s: the evaluation settings (eval.*, the goals) changed since %s was "
                  "written; its earlier evaluations are not kept\n",
                  program.c_str(), method_name(method).c_str(), checkpoint.c_str());
            }
            metric_lines = read_metric_lines(dir / "metrics.jsonl", trainer.epoch());
            std::fprintf(stderr, "%s: %s: resuming from %s at epoch %lld\n", program.c_str(),
                         method_name(method).c_str(), checkpoint.c_str(),
                         static_cast<long long>(trainer.epoch()));
          } else if (meta.is_object()) {
            checkpoint_key = meta_key;
          }
        }
        const Index first_epoch = trainer.epoch();
        const auto loop_start = std::chrono::steady_clock::now();
        auto evaluate_agent = [&](Agent& a, bool planned) {
          // The gain under the planner, so that waypoints get it too.
          GoalGainPolicy act(c.eval.goal_gain,
                             [&](const Matrix<float>& obs, const Matrix<float>& goal) {
                               return agent_act(a, obs, goal);
                             });
          if (!run.trace) {
            if (!planned) return evaluate(env, act, eval_config);
            PlannedPolicy planned_policy(*planner, act);
            return evaluate(env, planned_policy, eval_config);
          }
          // Every step's observation and, with the planner, the waypoint it gave (-1: the goal).
          std::vector<json> steps;
          std::optional<PlannedPolicy<Model, CSRGraph, decltype(act)>> planned_policy;
          if (planned) planned_policy.emplace(*planner, act);
          auto traced = [&](const Matrix<float>& obs, const Matrix<float>& goal) {
            Matrix<float> actions = planned ? (*planned_policy)(obs, goal) : act(obs, goal);
            steps.resize(static_cast<std::size_t>(obs.cols()), json::array());
            for (Index k = 0; k < obs.cols(); ++k) {
              json step = json::array();
              for (Index i = 0; i < obs.rows(); ++i) step.push_back(obs(i, k));
              step.push_back(
                  planned ? planned_policy->episodes()[static_cast<std::size_t>(k)].waypoint : -1);
              steps[static_cast<std::size_t>(k)].push_back(std::move(step));
            }
            return actions;
          };
          EvaluationResult r = evaluate(env, traced, eval_config);
          std::string lines;
          for (std::size_t k = 0; k < r.episodes.size(); ++k) {
            const auto& e = r.episodes[k];
            lines += json{{"episode", k},
                          {"goal", e.goal},
                          {"group", e.group},
                          {"final_success", e.final_success},
                          {"final_distance", e.final_distance},
                          {"steps", steps[k]}}
                         .dump() +
                     "\n";
          }
          const fs::path path =
              dir / cat("trace-", planned ? planner_label(planner->config()) : planner_label(0),
                        goal_gain_label(c.eval.goal_gain), ".jsonl");
          write_file_atomic(path, lines);
          std::fprintf(stderr, "%s: wrote %s\n", program.c_str(), path.c_str());
          return r;
        };
        const std::string planned_label =
            planner != nullptr ? planner_label(planner->config()) : planner_label(0);
        // One evaluation as results.json records it, after `epochs` epochs of training.
        auto evaluation_record = [&](const EvaluationResult& r, bool planned, Index epochs) {
          json e = evaluation_json(r, groups_key);
          e["epoch"] = epochs - 1;
          e["planner"] = planned ? planned_label : planner_label(0);
          return e;
        };
        auto print_evaluation = [&](const char* what, const EvaluationResult& r) {
          std::string groups;
          for (const auto& [name, g] : r.groups) {
            char success[16];
            std::snprintf(success, sizeof success, "%.3f", g.final_success);
            groups += cat(groups.empty() ? "" : " ", name, ":", success);
          }
          std::fprintf(stderr, "%s: %s %s: final success %.3f  distance %.3g  anytime %.3f  [%s]\n",
                       program.c_str(), method_name(method).c_str(), what, r.overall.final_success,
                       r.overall.final_distance, r.overall.anytime_success, groups.c_str());
        };
        // The planned half of a final evaluation that runs both ways.
        auto evaluate_planned_final = [&](Agent& a) {
          const EvaluationResult r = evaluate_agent(a, true);
          print_evaluation(cat("eval with the planner (", planned_label, ")").c_str(), r);
          final_planned = evaluation_record(r, true, trainer.epoch());
        };
        if (run.eval_only) {
          final_planned = json();  // this evaluation's own, if any
          if (trainer.epoch() == 0) {
            const std::string which =
                checkpoint_key.is_null() ? std::string() : differences_text(checkpoint_key, key);
            throw IoError(cat(checkpoint, ": no trained ", method_name(method),
                              " policy of these settings to evaluate (train it first)",
                              which.empty() ? "" : "; the checkpoint's settings differ in ",
                              which));
          }
          const bool complete = trainer.done();
          if (!complete)
            std::fprintf(stderr,
                         "%s: %s: warning: %s holds an unfinished policy (%lld of %lld epochs); "
                         "evaluating it as it is (\"complete\": false in the results)\n",
                         program.c_str(), method_name(method).c_str(), checkpoint.c_str(),
                         static_cast<long long>(trainer.epoch()),
                         static_cast<long long>(trainer_config.epochs));
          const EvaluationResult r = evaluate_agent(agent, planner != nullptr && !both);
          out["eval"] = evaluation_record(r, planner != nullptr && !both, trainer.epoch());
          print_evaluation(cat("eval after ", trainer.epoch(), " epochs").c_str(), r);
          if (both) evaluate_planned_final(agent);
          for (json* e : {&out["eval"], &final_planned})
            if (!e->is_null()) {
              (*e)["epochs_trained"] = trainer.epoch();
              (*e)["complete"] = complete;
            }
          if (run.with_policy)
            run.with_policy([&](const Matrix<float>& obs, const Matrix<float>& goal) {
              return agent_act(agent, obs, goal);
            });
          if (!final_planned.is_null()) out["eval_planned"] = final_planned;
          return;
        }
        auto save_checkpoint = [&] {
          json meta = {{"key", key}, {"eval_key", run.eval_key}, {"eval_history", history}};
          if (!final_planned.is_null()) meta["final_planned"] = final_planned;
          trainer.save(checkpoint, meta.dump());
          write_json(checkpoint_meta, meta);  // for people; the label is what counts
        };
        while (!trainer.done()) {
          const bool last = trainer.epoch() + 1 == trainer_config.epochs;
          EpochReport r;
          try {
            r = trainer.run_epoch(
                [&](Agent& a) { return evaluate_agent(a, planner != nullptr && !both); });
          } catch (const TrainingDiverged& e) {
            throw std::runtime_error(cat(
                e.what(), ". Likely causes: SAC's learning rate (policy.sac.lr ", settings.sac.lr,
                "), its entropy weight (policy.sac.alpha ", settings.sac.alpha, ")",
                uses_rnet(method) ? cat(" or the reward's RNet weight (policy.gofresh.rnet_weight ",
                                        settings.gofresh.rnet_weight, ")")
                                  : std::string(),
                "; ", checkpoint.string(),
                fs::exists(checkpoint) ? " keeps the last good epochs" : " was not written"));
          }
          json line = {{"epoch", r.epoch},
                       {"critic_loss", r.mean.critic_loss},
                       {"actor_loss", r.mean.actor_loss},
                       {"q_mean", r.mean.q_mean},
                       {"target_mean", r.mean.target_mean},
                       {"log_prob", r.mean.log_prob},
                       {"alpha", r.mean.alpha},
                       {"seconds_fill", r.seconds_fill},
                       {"seconds_updates", r.seconds_updates}};
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
          const double per_epoch = elapsed / static_cast<double>(r.epoch + 1 - first_epoch);
          const double eta = per_epoch * static_cast<double>(trainer_config.epochs - r.epoch - 1);
          std::fprintf(
              stderr,
              "%s: %s epoch %lld/%lld  critic %.4g  actor %.4g  Q %.4g  (fill %.2f s, "
              "updates %.1f s)  ETA %s\n",
              program.c_str(), method_name(method).c_str(), static_cast<long long>(r.epoch + 1),
              static_cast<long long>(trainer_config.epochs), r.mean.critic_loss, r.mean.actor_loss,
              r.mean.q_mean, r.seconds_fill, r.seconds_updates, format_duration(eta).c_str());
          if (r.eval) {
            json e = evaluation_record(*r.eval, planner != nullptr && !both, r.epoch + 1);
            line["eval"] = e;
            history.push_back(e);
            print_evaluation("eval", *r.eval);
          }
          if (last && both) evaluate_planned_final(agent);
          metric_lines.push_back(line.dump());
          std::string all;
          for (const auto& l : metric_lines) all += l + "\n";
          write_file_atomic(dir / "metrics.jsonl", all);
          // Asked to stop (SIGUSR1, before a SLURM job's time limit): the checkpoint of this
          // epoch, from which the requeued run resumes.
          if (r.eval || trainer.done() || stop_requested()) save_checkpoint();
          if (stop_requested() && !trainer.done())
            throw Preempted(cat(method_name(method), ": stopped on request after epoch ",
                                trainer.epoch(), "; ", checkpoint.string(), " resumes it"));
        }
        // A finished policy whose evaluations were of other goals (or of no planner) is evaluated
        // again, so that the results are always of this run's settings.
        if (history.empty() || (both && final_planned.is_null())) {
          if (history.empty()) {
            const EvaluationResult r = evaluate_agent(agent, planner != nullptr && !both);
            print_evaluation("eval", r);
            history.push_back(evaluation_record(r, planner != nullptr && !both, trainer.epoch()));
          }
          if (both && final_planned.is_null()) evaluate_planned_final(agent);
          save_checkpoint();
        }
        out["eval"] = history.back();
        if (both) out["eval_planned"] = final_planned;
        if (run.with_policy)
          run.with_policy([&](const Matrix<float>& obs, const Matrix<float>& goal) {
            return agent_act(agent, obs, goal);
          });
      });
  out["policy"] = {
      {"method", method_name(method)},
      {"id", key_id(key)},
      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
      {"checkpoint", (dir / "checkpoint.bin").string()},
      {"metrics", (dir / "metrics.jsonl").string()}};
  out["eval_history"] = history;
  return out;
}

}  // namespace gofresh::examples

/// @file
/// Online evaluation of a goal-conditioned policy: parallel rollouts on a goal set, with the
/// paper's final-step metrics and OGBench's success at any step, per goal group.
#pragma once

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh {

/// Evaluation settings; defaults are the reference's protocol.
struct EvaluationConfig {
  Index episodes = 500;    ///< each toward a goal of the environment's set (GoalsInOrder)
  std::uint64_t seed = 0;  ///< goals and start noise; the same seed gives the same episodes
  Index max_steps = 0;     ///< policy steps per episode; 0 uses the environment's max_steps()
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const EvaluationConfig& c, F&& f) {
  f("episodes", c.episodes);
  f("seed", c.seed);
  f("max_steps", c.max_steps);
}

/// An environment whose evaluation takes its goals in order, episode k toward goal
/// k mod num_goals(), as benchmarks that evaluate each task equally often do (OGBench). Others
/// draw each episode's goal uniformly.
template <class E>
concept GoalsInOrder = requires {
  requires E::kGoalsInOrder;
};

/// Outcome of one episode.
struct EpisodeOutcome {
  Index goal = 0;
  std::string group;
  double final_distance = 0;  ///< oracle distance to the goal at the last step
  bool final_success = false;
  bool anytime_success = false;  ///< success at some step of the episode
  /// The environment's own final-step metrics (GoalEnvironmentWithMetrics), by name.
  std::map<std::string, double> metrics;
};

/// Averages over a set of episodes.
struct EvaluationSummary {
  Index episodes = 0;
  double final_success = 0;
  double final_distance = 0;
  /// The median of the final distances: where a typical episode ends, which the mean, pulled
  /// by the episodes that fail far away, does not say (a policy that ends just outside the
  /// success threshold has a median a little above it).
  double median_final_distance = 0;
  double anytime_success = 0;
  std::map<std::string, double> metrics;  ///< means of the episodes' own metrics
};

/// Evaluation results: overall, per goal group (sorted by name) and per episode.
struct EvaluationResult {
  EvaluationSummary overall;
  std::map<std::string, EvaluationSummary> groups;
  std::vector<EpisodeOutcome> episodes;
  double seconds = 0;
};

/// Averages a list of episode outcomes.
[[nodiscard]] inline EvaluationSummary summarize(const std::vector<const EpisodeOutcome*>& eps) {
  EvaluationSummary s;
  s.episodes = static_cast<Index>(eps.size());
  if (eps.empty()) return s;
  std::vector<double> distances;
  distances.reserve(eps.size());
  for (const auto* e : eps) distances.push_back(e->final_distance);
  const auto mid = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
  std::nth_element(distances.begin(), mid, distances.end());
  s.median_final_distance = *mid;
  if (distances.size() % 2 == 0)  // the mean of the two middle values
    s.median_final_distance =
        0.5 * (s.median_final_distance + *std::max_element(distances.begin(), mid));
  for (const auto* e : eps) {
    s.final_success += e->final_success ? 1.0 : 0.0;
    s.final_distance += e->final_distance;
    s.anytime_success += e->anytime_success ? 1.0 : 0.0;
    for (const auto& [name, v] : e->metrics) s.metrics[name] += v;
  }
  const auto n = static_cast<double>(eps.size());
  s.final_success /= n;
  s.final_distance /= n;
  s.anytime_success /= n;
  for (auto& [name, v] : s.metrics) v /= n;
  return s;
}

/// Rolls out `policy` for `config.episodes` episodes of `prototype` (one copy per episode),
/// all in lockstep: each step gathers every episode's observation and goal into one batch,
/// asks the policy for the actions, then steps the environments in parallel. Episode k draws
/// its goal and start from stream k of Rng(config.seed), so results do not depend on the thread
/// count. `policy(obs, goal)` maps `obs_dim x n` observations and goals to `act_dim x n`
/// actions (e.g. an actor's deterministic act); it is called from the calling thread only.
/// Environments that also report metrics of their own (GoalEnvironmentWithMetrics) have them
/// recorded at the final step and averaged.
/// @throws std::invalid_argument for a bad config, an environment without goals, or actions of
/// the wrong shape.
template <GoalEnvironment E, class Policy>
[[nodiscard]] EvaluationResult evaluate(const E& prototype, Policy&& policy,
                                        const EvaluationConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  GOFRESH_EXPECTS(config.episodes >= 1,
                  cat("EvaluationConfig: episodes must be >= 1, got ", config.episodes));
  GOFRESH_EXPECTS(config.max_steps >= 0,
                  cat("EvaluationConfig: max_steps must be >= 0, got ", config.max_steps));
  GOFRESH_EXPECTS(prototype.num_goals() >= 1, "evaluate: the environment has no goals");
  const Index n = config.episodes;
  const Index steps = config.max_steps > 0 ? config.max_steps : prototype.max_steps();
  const Index obs_dim = prototype.obs_dim();
  const Index act_dim = prototype.act_dim();
  constexpr Index kChunk = 16;  // episodes per parallel work item

  std::vector<E> envs(static_cast<std::size_t>(n), prototype);
  std::vector<EpisodeOutcome> out(static_cast<std::size_t>(n));
  const Rng base(config.seed);
  parallel_for_chunks(n, kChunk, [&](Index, Index b, Index e) {
    for (Index k = b; k < e; ++k) {
      Rng rng = base.split(static_cast<std::uint64_t>(k));
      Index goal = 0;
      if constexpr (GoalsInOrder<E>)
        goal = k % prototype.num_goals();
      else
        goal = uniform_int(rng, 0, prototype.num_goals() - 1);
      auto& env = envs[static_cast<std::size_t>(k)];
      env.reset(rng, goal);
      out[static_cast<std::size_t>(k)].goal = goal;
      out[static_cast<std::size_t>(k)].group = env.goal_group();
    }
  });

  Matrix<float> obs(obs_dim, n), goals(obs_dim, n);
  parallel_for_chunks(n, kChunk, [&](Index, Index b, Index e) {
    for (Index k = b; k < e; ++k)
      goals.col(k) = envs[static_cast<std::size_t>(k)].goal_observation();
  });
  for (Index t = 0; t < steps; ++t) {
    parallel_for_chunks(n, kChunk, [&](Index, Index b, Index e) {
      for (Index k = b; k < e; ++k) obs.col(k) = envs[static_cast<std::size_t>(k)].observation();
    });
    const Matrix<float> actions = policy(obs, goals);
    GOFRESH_EXPECTS(actions.rows() == act_dim && actions.cols() == n,
                    cat("evaluate: the policy returned ", actions.rows(), " x ", actions.cols(),
                        " actions, expected ", act_dim, " x ", n));
    if (!actions.allFinite())
      for (Index k = 0; k < n; ++k)
        if (!actions.col(k).allFinite())
          throw std::runtime_error(cat("evaluate: the policy's action for episode ", k, " at step ",
                                       t, " is not finite (did its training diverge?)"));
    parallel_for_chunks(n, kChunk, [&](Index, Index b, Index e) {
      for (Index k = b; k < e; ++k) {
        auto& env = envs[static_cast<std::size_t>(k)];
        env.step(Vector<float>(actions.col(k)));
        if (env.success()) out[static_cast<std::size_t>(k)].anytime_success = true;
      }
    });
  }
  for (Index k = 0; k < n; ++k) {
    const auto& env = envs[static_cast<std::size_t>(k)];
    auto& o = out[static_cast<std::size_t>(k)];
    o.final_distance = env.distance();
    o.final_success = env.success();
    if constexpr (GoalEnvironmentWithMetrics<E>)
      for (const auto& [name, v] : env.metrics()) o.metrics[name] = v;
  }

  EvaluationResult result;
  std::vector<const EpisodeOutcome*> all;
  std::map<std::string, std::vector<const EpisodeOutcome*>> by_group;
  for (const auto& o : out) {
    all.push_back(&o);
    by_group[o.group].push_back(&o);
  }
  result.overall = summarize(all);
  for (const auto& [name, eps] : by_group) result.groups[name] = summarize(eps);
  result.episodes = std::move(out);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace gofresh

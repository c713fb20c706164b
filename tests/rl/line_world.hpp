// A 1-D goal-reaching toy for the RL tests: x in [-1, 1], x' = clamp(x + 0.1 a), success
// within 0.05 of the goal.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gofresh/core/random.hpp>
#include <gofresh/data/episode_dataset.hpp>
#include <gofresh/rl/concepts.hpp>

namespace gofresh::test {

inline constexpr double kLineStep = 0.1;
inline constexpr double kLineSuccess = 0.05;

inline double line_step(double x, double a) {
  return std::clamp(x + kLineStep * std::clamp(a, -1.0, 1.0), -1.0, 1.0);
}

/// Random-action episodes from uniform starts.
inline EpisodeDataset line_dataset(Index episodes, Index length, std::uint64_t seed) {
  EpisodeDataset d(1, 1);
  Rng rng(seed);
  for (Index e = 0; e < episodes; ++e) {
    Matrix<float> obs(1, length + 1), act(1, length);
    obs(0, 0) = uniform<float>(rng, -1.f, 1.f);
    for (Index t = 0; t < length; ++t) {
      act(0, t) = uniform<float>(rng, -1.f, 1.f);
      obs(0, t + 1) = static_cast<float>(line_step(obs(0, t), act(0, t)));
    }
    d.add_episode(obs, act);
  }
  return d;
}

/// The toy as a GoalEnvironment: goals evenly spaced in [-0.9, 0.9], groups "left"/"right".
class LineWorld {
 public:
  explicit LineWorld(Index num_goals = 19) {
    for (Index k = 0; k < num_goals; ++k)
      goals_.push_back(-0.9 + 1.8 * static_cast<double>(k) / static_cast<double>(num_goals - 1));
  }
  [[nodiscard]] Index num_goals() const { return static_cast<Index>(goals_.size()); }
  [[nodiscard]] Index max_steps() const { return 30; }
  [[nodiscard]] Index obs_dim() const { return 1; }
  [[nodiscard]] Index act_dim() const { return 1; }
  void reset(Rng& rng, Index goal) {
    goal_ = goals_.at(static_cast<std::size_t>(goal));
    x_ = uniform(rng, -1.0, 1.0);
  }
  void step(const Vector<float>& a) { x_ = line_step(x_, static_cast<double>(a.sum())); }  // 1-D
  [[nodiscard]] Vector<float> observation() const { return Vector<float>::Constant(1, float(x_)); }
  [[nodiscard]] Vector<float> goal_observation() const {
    return Vector<float>::Constant(1, float(goal_));
  }
  [[nodiscard]] double distance() const { return std::abs(x_ - goal_); }
  [[nodiscard]] bool success() const { return distance() < kLineSuccess; }
  [[nodiscard]] std::string goal_group() const { return goal_ < 0 ? "left" : "right"; }

 private:
  std::vector<double> goals_;
  double x_ = 0;
  double goal_ = 0;
};
static_assert(GoalEnvironment<LineWorld>);

}  // namespace gofresh::test

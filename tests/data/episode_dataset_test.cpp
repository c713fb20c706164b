#include <catch2/catch.hpp>

#include <gofresh/data/action_range.hpp>
#include <gofresh/data/episode_dataset.hpp>

using Catch::Matchers::Contains;
using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vector;

TEST_CASE("EpisodeDataset: indexing, views and validation", "[data][dataset]") {
  EpisodeDataset d(3, 1, 0);
  CHECK(d.empty());
  Matrix<float> obs(3, 4);
  obs << 0, 1, 2, 3, 10, 11, 12, 13, 20, 21, 22, 23;
  Matrix<float> act(1, 3);
  act << 5, 6, 7;
  d.add_episode(obs, act);
  d.add_episode(obs.leftCols(2), act.leftCols(1));
  d.add_episode(obs, act);
  CHECK(d.num_episodes() == 3);
  CHECK(d.num_states() == 10);
  CHECK(d.num_transitions() == 7);
  CHECK(d.common_episode_length() == -1);
  for (gofresh::Index t = 0; t < d.num_transitions(); ++t) {
    const auto e = d.episode_of_transition(t);
    const auto s = d.transition_state(t);
    CHECK(d.episode_of_state(s) == e);
    CHECK(d.episode_of_state(s + 1) == e);  // a transition never crosses an episode boundary
  }
  CHECK(d.transition_index(2, 0) == 4);
  CHECK(d.state_index(2, 0) == 6);
  const auto tr = d.transition(5);
  CHECK(tr.obs(0) == 1.f);
  CHECK(tr.next_obs(0) == 2.f);
  CHECK(tr.action(0) == 6.f);
  CHECK(d.observation_prefix(2).rows() == 2);
  CHECK(d.observation_prefix(2).cols() == 10);
  CHECK(d.episode_observations(1).cols() == 2);
  CHECK_THROWS_WITH(d.observation_prefix(4), Contains("dims"));
  CHECK_THROWS_WITH(d.add_episode(obs, Matrix<float>(1, 2)), Contains("episode 3"));
  CHECK_THROWS_WITH(d.add_episode(obs.leftCols(1), Matrix<float>(1, 0)), Contains("at least 1"));
  CHECK_THROWS_WITH(d.episode_length(3), Contains("out of range"));
  d.shrink_to_fit();
  CHECK(d.observations().cols() == 10);
}

TEST_CASE("EpisodeDataset: actions rescaled to [-1, 1] and checked against a bound",
          "[data][dataset]") {
  EpisodeDataset d(1, 2);
  Matrix<float> obs = Matrix<float>::Zero(1, 3);
  Matrix<float> act(2, 2);
  act << 0.0f, 10.0f, -2.0f, 2.0f;
  d.add_episode(obs, act);
  const auto range = gofresh::observed_action_range(d);
  CHECK(range.low == (Vector<float>(2) << 0.0f, -2.0f).finished());
  CHECK(range.high == (Vector<float>(2) << 10.0f, 2.0f).finished());
  CHECK_THROWS_WITH(gofresh::check_action_bound(d, 1.0f, "mine"),
                    Contains("mine: action 0 of episode 0 (dimension 1) is -2"));
  d.rescale_actions(range.low, range.high);
  CHECK(d.actions().isApprox((Matrix<float>(2, 2) << -1.0f, 1.0f, -1.0f, 1.0f).finished()));
  CHECK_NOTHROW(gofresh::check_action_bound(d, 1.0f, "mine"));
  CHECK_THROWS_WITH(gofresh::check_action_bound(d, 0.0f, "mine"), Contains("> 0"));
  CHECK_THROWS_WITH(gofresh::observed_action_range(EpisodeDataset(1, 2)), Contains("empty"));
}

#include <catch2/catch.hpp>

#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/relabel/actionable_models.hpp>
#include <gofresh/relabel/concepts.hpp>

#include <vector>

#include "support/relabel_toys.hpp"

using gofresh::Index;
using gofresh::Matrix;
using gofresh::ReplayBuffer;
using gofresh::RowVector;
using gofresh::Slot;
using gofresh::test::relabel_walks;

TEST_CASE("Actionable Models: chained critic values and policy negatives", "[relabel][am]") {
  const auto data = relabel_walks(20, 30, 10);
  auto critic = [](const Matrix<float>& obs, const Matrix<float>& act, const Matrix<float>& goal,
                   RowVector<float>& q) { q = obs.row(0) + 10.f * act.row(1) - goal.row(1); };
  auto policy = [](const Matrix<float>& obs, const Matrix<float>& goal, Matrix<float>& act) {
    act.resize(2, obs.cols());
    act.row(0) = obs.row(0) * 0.01f;
    act.row(1) = goal.row(1) * 0.01f;
  };
  auto am = gofresh::make_actionable_models(data, {}, critic, policy);
  ReplayBuffer buffer(data, 4000);
  gofresh::Rng rng(11);
  gofresh::fill(am, buffer, rng);
  Index chained = 0, negatives = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    const auto a = buffer.action(i);
    const auto obs = data.observation(s.state);
    const auto goal = data.observation(s.goal);
    if (s.kind == gofresh::HindsightSlot::kRandomGoal) {
      ++chained;
      REQUIRE(s.reward == Approx(obs(0) + 10.f * a[1] - goal(1)));
      REQUIRE(s.done);
    }
    if (s.kind == gofresh::HindsightSlot::kNegativeAction) {
      ++negatives;
      REQUIRE(a[0] == Approx(obs(0) * 0.01f));
      REQUIRE(a[1] == Approx(goal(1) * 0.01f));
      REQUIRE(s.reward == 0.f);
    }
  }
  CHECK(chained > 10);
  CHECK(negatives > buffer.capacity() / 2 - 2);
}

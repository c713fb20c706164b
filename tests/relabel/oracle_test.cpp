#include <catch2/catch.hpp>

#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/relabel/concepts.hpp>
#include <gofresh/relabel/oracle.hpp>

#include <vector>

#include "support/relabel_toys.hpp"

using gofresh::Index;
using gofresh::ReplayBuffer;
using gofresh::Slot;
using gofresh::test::relabel_walks;

TEST_CASE("Oracle relabeler: dense and sparse rewards", "[relabel]") {
  const auto data = relabel_walks(10, 20, 12);
  auto distance = [](const auto& a, const auto& b) { return static_cast<double>((a - b).norm()); };
  gofresh::OracleRelabeler dense(data, distance, gofresh::OracleReward::kDense, 0.5);
  gofresh::OracleRelabeler sparse(data, distance, gofresh::OracleReward::kSparse, 0.5);
  ReplayBuffer buffer(data, 500);
  gofresh::Rng rng(13);
  gofresh::fill(dense, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    REQUIRE(s.reward ==
            Approx(-distance(data.observation(s.next_state), data.observation(s.goal))));
  }
  gofresh::fill(sparse, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    const double d = distance(data.observation(s.next_state), data.observation(s.goal));
    REQUIRE(s.reward == (d < 0.5 ? 0.f : -1.f));
  }
  // The same distance on state indices, scaled.
  auto by_index = [&](Index a, Index b) {
    return distance(data.observation(a), data.observation(b));
  };
  gofresh::OracleRelabeler indexed(data, by_index, gofresh::OracleReward::kDense, 0.5, 0.1);
  gofresh::fill(indexed, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    REQUIRE(s.reward == Approx(-0.1 * by_index(s.next_state, s.goal)));
  }
}

#include <catch2/catch.hpp>

#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/relabel/concepts.hpp>
#include <gofresh/relabel/hindsight.hpp>

#include <span>
#include <vector>

#include "support/relabel_toys.hpp"

using gofresh::Index;
using gofresh::ReplayBuffer;

using gofresh::test::relabel_walks;

TEST_CASE("ReplayBuffer: minibatches gather the slots' observations", "[data][buffer]") {
  const auto data = relabel_walks(5, 10, 14);
  gofresh::HERRelabeler her(data, {});
  ReplayBuffer buffer(data, 300);
  gofresh::Rng rng(15);
  gofresh::fill(her, buffer, rng);
  gofresh::TransitionBatch<float> batch;
  buffer.sample(rng, 64, batch);
  CHECK(batch.obs.cols() == 64);
  CHECK(batch.action.rows() == 2);
  std::vector<Index> idx{0, 1};
  buffer.gather(std::span<const Index>(idx), batch);
  CHECK(batch.obs.col(0) == data.observation(buffer.slot(0).state));
  CHECK(batch.goal.col(1) == data.observation(buffer.slot(1).goal));
  CHECK(batch.not_done(0) == 0.f);  // the random-goal slot is terminal
  CHECK(batch.reward(1) == 1.f);
  CHECK_THROWS_AS(ReplayBuffer(data, 0), std::invalid_argument);
}

#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/relabel/concepts.hpp>
#include <gofresh/relabel/graph_reward.hpp>

#include <vector>

#include "support/relabel_toys.hpp"

using gofresh::Index;
using gofresh::ReplayBuffer;
using Fixture = gofresh::test::RelabelFixture;

TEST_CASE("relabelers: a fill does not depend on the thread count", "[relabel]") {
  Fixture f;
  gofresh::GoFreshRelabeler relabeler(f.data, f.graph, f.model, f.emb, {});
  ReplayBuffer one(f.data, 150000), two(f.data, 150000);
  gofresh::set_num_threads(1);
  gofresh::Rng a(5);
  gofresh::fill(relabeler, one, a);
  gofresh::set_num_threads(2);
  gofresh::Rng b(5);
  gofresh::fill(relabeler, two, b);
  for (Index i = 0; i < one.capacity(); ++i) {
    REQUIRE(one.slot(i).state == two.slot(i).state);
    REQUIRE(one.slot(i).goal == two.slot(i).goal);
    REQUIRE(one.slot(i).reward == two.slot(i).reward);
  }
}

#include <catch2/catch.hpp>

#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/trajectory_consistency.hpp>

#include <algorithm>
#include <vector>

#include "support/graph_toys.hpp"

using Catch::Matchers::Contains;
using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vertex;
using gofresh::test::node_states;
using gofresh::test::random_walks;

TEST_CASE("make_trajectory_consistent: a node's states from behind a wall go back",
          "[graph][builder]") {
  // Walks along x on two sides of a wall: episodes 0-9 at y = 0 (side A), 10-19 at y = 5
  // (side B). Nodes every 4 units on each side (A: 0..5, B: 6..11), each made from a state of
  // its side; states take the node of their side's cell, except that A's states with x in
  // [8, 12) take B's node there (node 8), as an embedding blind to the wall would make them.
  EpisodeDataset data(2, 2);
  gofresh::Rng rng(5);
  for (Index e = 0; e < 20; ++e) {
    Matrix<float> obs(2, 201), act(2, 200);
    obs.col(0) << gofresh::uniform(rng, 0.f, 23.f), e < 10 ? 0.f : 5.f;
    for (Index t = 0; t < 200; ++t) {
      act.col(t) << gofresh::uniform(rng, -2.f, 2.f), 0.f;
      obs.col(t + 1) = obs.col(t) + act.col(t);
      obs(0, t + 1) = std::clamp(obs(0, t + 1), 0.f, 23.9f);
    }
    data.add_episode(obs, act);
  }
  auto cell = [](float x) { return static_cast<Vertex>(x / 4); };  // 0..5
  gofresh::NearestNodes nn;
  std::vector<Index> node_states(12, -1);
  for (Index s = 0; s < data.num_states(); ++s) {
    const auto o = data.observation(s);
    const bool b = o(1) > 1;
    const Vertex v = cell(o(0)) + (b || (o(0) >= 8 && o(0) < 12) ? 6 : 0);
    nn.out.push_back(v);
    auto& own = node_states[static_cast<std::size_t>(cell(o(0)) + (b ? 6 : 0))];
    if (own < 0 && (b || cell(o(0)) != 2)) own = s;
  }
  node_states[2] = 0;  // A's node 2 has no states left; any state of A will do
  nn.in = nn.out;
  const auto before = nn;
  const auto moved = gofresh::make_trajectory_consistent(data, nn, node_states);
  CHECK(moved.states_reassigned > 0);
  CHECK(moved.nodes_with_foreign_visits == 1);
  CHECK(nn.in == nn.out);
  for (Index s = 0; s < data.num_states(); ++s) {
    const auto i = static_cast<std::size_t>(s);
    const bool b = data.observation(s)(1) > 1;
    INFO("state " << s << " at x = " << data.observation(s)(0));
    if (b) {
      REQUIRE(nn.out[i] == before.out[i]);  // the node's own side keeps its states
    } else {
      REQUIRE(nn.out[i] < 6);  // no state of A is left with a node of B
      // Moved states go to the node they came from or go to, a neighbour of node 8's cell.
      if (before.out[i] == 8)
        REQUIRE((nn.out[i] == 1 || nn.out[i] == 3));
      else
        REQUIRE(nn.out[i] == before.out[i]);
    }
  }
  // The graph on the repaired nodes has no edge between the sides.
  const auto edges = gofresh::build_edges(data, nn, 12, {});
  for (Vertex u = 0; u < 12; ++u)
    for (const Vertex v : edges.adjacency.out_edges(u)) REQUIRE((u < 6) == (v < 6));
  // Nearest nodes that agree with the trajectories stay as they are.
  auto again = nn;
  CHECK(gofresh::make_trajectory_consistent(data, again, node_states).states_reassigned == 0);
  CHECK(again.out == nn.out);
  CHECK_THROWS_WITH(gofresh::make_trajectory_consistent(random_walks(2, 5, 1), nn, node_states),
                    Catch::Matchers::Contains("nearest nodes for"));
}

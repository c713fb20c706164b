#include <catch2/catch.hpp>

#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/planner.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "support/toy_data.hpp"

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vector;
using gofresh::Vertex;

namespace {

// Reachable within 2 units (logit 2 - distance); embeddings are the 2-D states themselves.
struct NearModel : gofresh::test::DriftModel {
  NearModel() : gofresh::test::DriftModel{.radius = 2.0f, .drift = 0.0f} {}
};

Vector<float> point(float x, float y) { return (Vector<float>(2) << x, y).finished(); }

// A memory over the given node positions with two-way edges between the listed pairs.
gofresh::ReachabilityGraph memory(const std::vector<Vector<float>>& at,
                                  const std::vector<std::pair<Vertex, Vertex>>& links) {
  std::vector<gofresh::MemoryNode> nodes;
  for (std::size_t v = 0; v < at.size(); ++v)
    nodes.push_back({static_cast<Index>(v), at[v], at[v]});
  gofresh::AdjacencyList a(static_cast<Vertex>(at.size()));
  for (const auto& [u, v] : links) {
    a.add_edge(u, v);
    a.add_edge(v, u);
  }
  gofresh::ReachabilityGraph g;
  g.graph = gofresh::Graph<gofresh::MemoryNode, gofresh::CSRGraph>(nodes, gofresh::CSRGraph(a));
  g.paths = gofresh::ShortestPaths<gofresh::ReachabilityGraph::Hop>(g.graph.topology());
  return g;
}

// Nodes every 3 units on a line, x = 0, 3, ..., 27, linked in a chain.
gofresh::ReachabilityGraph line_memory() {
  std::vector<Vector<float>> at;
  std::vector<std::pair<Vertex, Vertex>> links;
  for (Vertex v = 0; v < 10; ++v) {
    at.push_back(point(3.0f * static_cast<float>(v), 0));
    if (v > 0) links.emplace_back(v - 1, v);
  }
  return memory(at, links);
}

bool same(const Vector<float>& a, const Vector<float>& b) { return (a - b).norm() < 1e-6f; }

}  // namespace

TEST_CASE("GraphPlanner: waypoints follow the path and advance when within reach",
          "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  // The path's rule alone: the goal only from the lookahead's hop on, no patience.
  const gofresh::GraphPlanner planner(g, model, {.direct_hops = 0, .patience = 0});
  auto ep = planner.start(point(27, 0));
  CHECK(ep.goal_node == 9);
  // At node 0: the next node on the path, node 1 (3 units away, not within reach).
  CHECK(same(planner.goal_for(ep, point(0, 0)), point(3, 0)));
  CHECK(ep.waypoint == 1);
  // Held while not within reach.
  CHECK(same(planner.goal_for(ep, point(0.5f, 0)), point(3, 0)));
  // Within reach of node 1 (1.5 < 2): on to node 2.
  CHECK(same(planner.goal_for(ep, point(1.5f, 0)), point(6, 0)));
  CHECK(ep.waypoint == 2);
  // Pushed back to node 0's side: node 2 is still ahead, held.
  CHECK(same(planner.goal_for(ep, point(0.2f, 0)), point(6, 0)));
  // Overshot: at node 5 the state is closer to the goal than the waypoint, so it replans.
  const Index replans = ep.replans;
  CHECK(same(planner.goal_for(ep, point(15, 0)), point(18, 0)));
  CHECK(ep.replans == replans + 1);
  // One hop from the goal's node, and within reach of the goal: the goal itself.
  CHECK(same(planner.goal_for(ep, point(24, 0)), point(27, 0)));
  CHECK(ep.waypoint == -1);
  CHECK(same(planner.goal_for(ep, point(26, 0)), point(27, 0)));
}

TEST_CASE("GraphPlanner: a lookahead of L hops hands out the node L hops along the path",
          "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  const gofresh::GraphPlanner planner(g, model, {.lookahead = 3});
  auto ep = planner.start(point(27, 0));
  CHECK(same(planner.goal_for(ep, point(0, 0)), point(9, 0)));  // node 3
  CHECK(same(planner.goal_for(ep, point(4, 0)), point(9, 0)));  // held
  // Within reach of node 3: on to node 6, 3 hops beyond it.
  CHECK(same(planner.goal_for(ep, point(8, 0)), point(18, 0)));
  CHECK(ep.waypoint == 6);
  // At node 7 the goal's node is 2 hops away, within the lookahead: the goal itself.
  CHECK(same(planner.goal_for(ep, point(21, 0)), point(27, 0)));
  CHECK(ep.waypoint == -1);
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.lookahead = 0}),
                    Catch::Matchers::Contains("lookahead"));
}

TEST_CASE("GraphPlanner: a goal within direct_hops is handed to the policy", "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  // The default: from 2 hops on, the goal itself.
  const gofresh::GraphPlanner planner(g, model);
  auto ep = planner.start(point(27, 0));
  CHECK(same(planner.goal_for(ep, point(18, 0)), point(21, 0)));  // node 6, 3 hops: a waypoint
  CHECK(same(planner.goal_for(ep, point(21, 0)), point(27, 0)));  // node 7, 2 hops: the goal
  CHECK(ep.waypoint == -1);
  // Farther with a larger direct_hops, and never below the lookahead.
  const gofresh::GraphPlanner far(g, model, {.direct_hops = 5});
  auto ep_far = far.start(point(27, 0));
  CHECK(same(far.goal_for(ep_far, point(12, 0)), point(27, 0)));  // node 4, 5 hops
  const gofresh::GraphPlanner ahead(g, model, {.lookahead = 3, .direct_hops = 1});
  auto ep_ahead = ahead.start(point(27, 0));
  CHECK(same(ahead.goal_for(ep_ahead, point(18, 0)), point(27, 0)));  // 3 hops, the lookahead
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.direct_hops = -1}),
                    Catch::Matchers::Contains("direct_hops"));
}

TEST_CASE("GraphPlanner: keep_goal keeps the goal once it is near", "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  const gofresh::GraphPlanner plain(g, model);
  const gofresh::GraphPlanner keep(g, model, {.keep_goal = true});
  auto ep_plain = plain.start(point(27, 0));
  auto ep_keep = keep.start(point(27, 0));
  // Node 7, 2 hops from the goal's: both hand over the goal.
  CHECK(same(plain.goal_for(ep_plain, point(21, 0)), point(27, 0)));
  CHECK(same(keep.goal_for(ep_keep, point(21, 0)), point(27, 0)));
  CHECK_FALSE(ep_plain.direct);
  CHECK(ep_keep.direct);
  // Pushed back to node 5, 4 hops away: a waypoint again, unless the goal is kept.
  CHECK(same(plain.goal_for(ep_plain, point(15, 0)), point(18, 0)));
  CHECK(same(keep.goal_for(ep_keep, point(15, 0)), point(27, 0)));
  CHECK(ep_keep.waypoint == -1);
  // A waypoint reached on the path that ends at the goal's node also keeps the goal.
  const gofresh::GraphPlanner keep_path(g, model, {.direct_hops = 0, .keep_goal = true});
  auto ep_path = keep_path.start(point(27, 0));
  // At node 7 (2 hops, above D = 1) node 8 is within reach, and the path goes on to the goal's.
  CHECK(same(keep_path.goal_for(ep_path, point(22.2f, 0)), point(27, 0)));
  CHECK(ep_path.direct);
  CHECK(same(keep_path.goal_for(ep_path, point(3, 0)), point(27, 0)));
}

namespace {

// The line plus an edge 0 <-> 9 "across a wall".
gofresh::ReachabilityGraph line_with_shortcut(bool chain_to_9) {
  std::vector<Vector<float>> at;
  std::vector<std::pair<Vertex, Vertex>> links{{0, 9}};
  for (Vertex v = 0; v < 10; ++v) {
    at.push_back(point(3.0f * static_cast<float>(v), 0));
    if (v > 0 && (v < 9 || chain_to_9)) links.emplace_back(v - 1, v);
  }
  return memory(at, links);
}

}  // namespace

TEST_CASE("GraphPlanner: a detour drops the edge the policy cannot follow", "[graph][planner]") {
  // The goal's node is 1 hop from node 0, so the goal is handed over at once, and a policy held
  // at x = 0 (against the wall) never gets closer.
  const auto g = line_with_shortcut(true);
  const NearModel model;
  const gofresh::GraphPlanner plain(g, model, {.patience = 0});
  auto ep_plain = plain.start(point(27, 0));
  for (int t = 0; t < 20; ++t) CHECK(same(plain.goal_for(ep_plain, point(0, 0)), point(27, 0)));
  CHECK(ep_plain.detours == 0);

  const gofresh::GraphPlanner planner(g, model, {.patience = 0, .detour_patience = 5});
  auto ep = planner.start(point(27, 0));
  // The first step sets the best hop count (1); 5 more without progress take a detour: node 0
  // is no longer the state's (node 1 is, the next best), and 0 -> 9 is dropped, so the path
  // runs along the line and its waypoint is node 2.
  for (int t = 0; t < 5; ++t) CHECK(same(planner.goal_for(ep, point(0, 0)), point(27, 0)));
  CHECK(ep.detours == 0);
  CHECK(same(planner.goal_for(ep, point(0, 0)), point(6, 0)));
  CHECK(ep.detours == 1);
  REQUIRE(ep.dropped.size() == 1);
  CHECK(ep.dropped[0] == std::pair<Vertex, Vertex>(0, 9));
  REQUIRE(ep.state_nodes.size() == 10);
  CHECK(ep.state_nodes[0] == 0);
  CHECK(ep.state_nodes[1] == 1);
  CHECK(ep.goal_node == 9);
  // The episode's paths, not the memory's: from node 1 the table's path (1 -> 0 -> 9) is 2 hops
  // and would hand the goal over; without the edge it is 8.
  CHECK(g.paths.hops(1, 9) == 2);
  CHECK(same(planner.goal_for(ep, point(3, 0)), point(6, 0)));
  CHECK(ep.best_hops == 8);
  // The memory itself is unchanged, and a new episode starts from it.
  auto fresh = planner.start(point(27, 0));
  CHECK(same(planner.goal_for(fresh, point(0, 0)), point(27, 0)));
  CHECK(fresh.detours == 0);
  CHECK(fresh.dropped.empty());

  // max_detours bounds the detours.
  const gofresh::GraphPlanner none(g, model,
                                   {.patience = 0, .detour_patience = 5, .max_detours = 0});
  auto ep_none = none.start(point(27, 0));
  for (int t = 0; t < 20; ++t) CHECK(same(none.goal_for(ep_none, point(0, 0)), point(27, 0)));
  CHECK(ep_none.detours == 0);
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.detour_patience = -1}),
                    Catch::Matchers::Contains("detour_patience"));
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.max_detours = -1}),
                    Catch::Matchers::Contains("max_detours"));
}

TEST_CASE("GraphPlanner: join_hops makes the paths follow the transitions", "[graph][planner]") {
  // The line with its shortcut 0 <-> 9 as a join (no transitions behind it), the chain's
  // edges each with one transition.
  auto g = line_with_shortcut(true);
  const auto& topo = g.graph.topology();
  auto& prov = g.provenance;
  prov.offsets.assign(1, 0);
  prov.transitions.clear();
  prov.first_edge.assign(1, 0);
  for (Vertex u = 0; u < g.num_nodes(); ++u) {
    for (const auto v : topo.out_edges(u)) {
      const bool join = (u == 0 && v == 9) || (u == 9 && v == 0);
      if (!join) prov.transitions.push_back(static_cast<std::int64_t>(prov.offsets.size()));
      prov.offsets.push_back(static_cast<std::int64_t>(prov.transitions.size()));
    }
    prov.first_edge.push_back(static_cast<std::int64_t>(prov.offsets.size()) - 1);
  }
  REQUIRE(g.transitions_behind(0, 9).empty());
  REQUIRE(g.transitions_behind(1, 2).size() == 1);
  const NearModel model;
  // The memory's paths: from node 1 the goal's node is 2 hops away through the join, and the
  // goal is handed over.
  const gofresh::GraphPlanner plain(g, model, {.patience = 0});
  auto ep_plain = plain.start(point(27, 0));
  CHECK(same(plain.goal_for(ep_plain, point(3, 0)), point(27, 0)));
  // A join worth 10 hops: 11 through it against 8 along the line, which the path now takes.
  const gofresh::GraphPlanner weighed(g, model, {.patience = 0, .join_hops = 10});
  auto ep = weighed.start(point(27, 0));
  CHECK(weighed.own_paths(ep));
  CHECK_FALSE(plain.own_paths(ep_plain));
  CHECK(same(weighed.goal_for(ep, point(3, 0)), point(6, 0)));
  CHECK(ep.detour.distance[1] == 8);
  CHECK(ep.detour.distance[0] == 9);  // along the line too: 10 through the join
  // Worth 5, the join is still the shorter way (6 against 8).
  const gofresh::GraphPlanner cheap(g, model, {.patience = 0, .join_hops = 5});
  auto ep_cheap = cheap.start(point(27, 0));
  CHECK(ep_cheap.detour.distance[1] == 6);
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.join_hops = 0}),
                    Catch::Matchers::Contains("join_hops"));
}

TEST_CASE("GraphPlanner: a detour that cuts the goal's node off heads for the best one left",
          "[graph][planner]") {
  // Node 9 is entered from node 0 only, across the wall: once 0 -> 9 is dropped the goal's
  // node is node 8, the one that best reaches the goal among those left.
  const auto g = line_with_shortcut(false);
  const NearModel model;
  const gofresh::GraphPlanner planner(g, model, {.patience = 0, .detour_patience = 3});
  auto ep = planner.start(point(27, 0));
  CHECK(ep.goal_node == 9);
  for (int t = 0; t < 3; ++t) CHECK(same(planner.goal_for(ep, point(0, 0)), point(27, 0)));
  CHECK(same(planner.goal_for(ep, point(0, 0)), point(6, 0)));
  CHECK(ep.goal_node == 8);
  // From node 7 on, within the direct hops of node 8: the goal itself.
  CHECK(same(planner.goal_for(ep, point(21, 0)), point(27, 0)));
  // Determinism: the same states give the same episode.
  auto again = planner.start(point(27, 0));
  for (int t = 0; t < 4; ++t) (void)planner.goal_for(again, point(0, 0));
  CHECK(again.goal_node == ep.goal_node);
  CHECK(again.dropped == ep.dropped);
}

TEST_CASE("GraphPlanner: a waypoint not reached within the patience gives way",
          "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  // Held at node 0 (3 units from node 1, never within reach): node 1 for 4 steps, then the
  // episode has stalled, and from then on the goal itself, even where planning would resume.
  const gofresh::GraphPlanner planner(g, model, {.patience = 4});
  auto ep = planner.start(point(27, 0));
  for (int t = 0; t < 4; ++t) CHECK(same(planner.goal_for(ep, point(0, 0)), point(3, 0)));
  CHECK(same(planner.goal_for(ep, point(0, 0)), point(27, 0)));
  CHECK(ep.stalls == 1);
  CHECK(ep.direct);
  CHECK(same(planner.goal_for(ep, point(3, 0)), point(27, 0)));
  CHECK(ep.waypoint == -1);
  // Progress resets the count: a waypoint reached within the patience holds no stall.
  auto moving = planner.start(point(27, 0));
  for (int t = 0; t < 12; ++t)
    (void)planner.goal_for(moving, point(1.5f * static_cast<float>(t), 0));
  CHECK(moving.stalls == 0);
  // With kNextWaypoint a stalled waypoint gives way to the next node along the path.
  const gofresh::GraphPlanner next(
      g, model, {.patience = 2, .on_stall = gofresh::PlannerStall::kNextWaypoint});
  auto ep_next = next.start(point(27, 0));
  for (int t = 0; t < 2; ++t) CHECK(same(next.goal_for(ep_next, point(0, 0)), point(3, 0)));
  CHECK(same(next.goal_for(ep_next, point(0, 0)), point(6, 0)));
  CHECK(ep_next.stalls == 1);
  CHECK_FALSE(ep_next.direct);
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.patience = -1}),
                    Catch::Matchers::Contains("patience"));
}

TEST_CASE("GraphPlanner: a stalled waypoint sends the policy back to the one it passed",
          "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  // kBackOff is the default. At x = 4.2 the state's node is node 1; node 2 (x = 6, 1.8 away)
  // is within reach and passed for node 3 (x = 9), which is not: a policy stuck there, as at a
  // wall corner, stalls.
  const gofresh::GraphPlanner planner(g, model, {.direct_hops = 0, .patience = 2});
  CHECK(planner.config().on_stall == gofresh::PlannerStall::kBackOff);
  auto ep = planner.start(point(27, 0));
  for (int t = 0; t < 2; ++t) CHECK(same(planner.goal_for(ep, point(4.2f, 0)), point(9, 0)));
  CHECK(ep.passed == 2);
  // Stalled: back to node 2, held although within reach, until the state's node is node 2.
  CHECK(same(planner.goal_for(ep, point(4.2f, 0)), point(6, 0)));
  CHECK(ep.stalls == 1);
  CHECK(ep.hold);
  CHECK_FALSE(ep.direct);
  CHECK(same(planner.goal_for(ep, point(4.4f, 0)), point(6, 0)));
  // At node 2: on along the path.
  CHECK(same(planner.goal_for(ep, point(6, 0)), point(9, 0)));
  CHECK_FALSE(ep.hold);
  // Stuck for good: sent back to node 2 and never there, the second stall hands over the goal.
  auto stuck = planner.start(point(27, 0));
  int stalls_seen = 0;
  for (int t = 0; t < 40 && !stuck.direct; ++t) {
    (void)planner.goal_for(stuck, point(4.2f, 0));
    stalls_seen = static_cast<int>(stuck.stalls);
  }
  CHECK(stuck.direct);
  CHECK(stalls_seen == 2);
  // With nothing passed, a stall hands over the goal at once (as kGoal does).
  auto none = planner.start(point(27, 0));
  for (int t = 0; t < 3; ++t) (void)planner.goal_for(none, point(0, 0));
  CHECK(none.direct);
  CHECK(none.stalls == 1);
}

TEST_CASE("GraphPlanner: a goal the graph cannot reach is handed to the policy",
          "[graph][planner]") {
  // Two chains with no link between them.
  const auto g = memory({point(0, 0), point(3, 0), point(6, 0), point(0, 10), point(3, 10)},
                        {{0, 1}, {1, 2}, {3, 4}});
  const NearModel model;
  const gofresh::GraphPlanner planner(g, model);
  auto ep = planner.start(point(3, 10));
  CHECK(ep.goal_node == 4);
  CHECK(same(planner.goal_for(ep, point(6, 0)), point(3, 10)));
  CHECK(ep.waypoint == -1);
  CHECK_THROWS_WITH(gofresh::GraphPlanner(g, model, {.nearest_candidates = -1}),
                    Catch::Matchers::Contains("nearest_candidates"));
}

TEST_CASE("GraphPlanner: the batch and single forms agree; new states find the builder's nodes",
          "[graph][planner]") {
  const auto g = line_memory();
  const NearModel model;
  const gofresh::GraphPlanner planner(g, model);
  gofresh::Rng rng(4);
  const Index n = 64;
  Matrix<float> obs(2, n);
  std::vector<gofresh::PlannerEpisode> batch, single;
  for (Index k = 0; k < n; ++k) {
    obs.col(k) = point(gofresh::uniform(rng, 0.f, 27.f), gofresh::uniform(rng, -1.f, 1.f));
    const auto goal = point(gofresh::uniform(rng, 0.f, 27.f), 0);
    batch.push_back(planner.start(goal));
    single.push_back(planner.start(goal));
  }
  for (int step = 0; step < 3; ++step) {
    const Matrix<float> goals = planner.goals_for(batch, obs);
    for (Index k = 0; k < n; ++k) {
      const Vector<float> one = planner.goal_for(single[static_cast<std::size_t>(k)], obs.col(k));
      REQUIRE(same(goals.col(k), one));
      REQUIRE(batch[static_cast<std::size_t>(k)].waypoint ==
              single[static_cast<std::size_t>(k)].waypoint);
    }
    obs.row(0).array() += 1.0f;
  }
  // NN_out / NN_in of new states are the builder's, for any number of candidates.
  const gofresh::test::DriftModel drift{.radius = 1.0f, .drift = 0.7f};
  const Matrix<float> nodes = g.node_embeddings();
  for (const Index k : {Index{0}, Index{1}, Index{2}, Index{3}}) {
    const gofresh::GraphPlanner p(g, drift, {.nearest_candidates = k});
    const auto nn = gofresh::nearest_nodes(drift, obs, nodes, true, k);
    gofresh::NodeChooser<gofresh::test::DriftModel>::Scratch scratch;
    for (Index s = 0; s < n; ++s) {
      REQUIRE(p.node_of(obs.col(s), gofresh::Direction::kOut, scratch) ==
              nn.out[static_cast<std::size_t>(s)]);
      REQUIRE(p.node_of(obs.col(s), gofresh::Direction::kIn, scratch) ==
              nn.in[static_cast<std::size_t>(s)]);
    }
  }
}

TEST_CASE("GraphPlanner: around a wall, the planner reaches goals the direct policy cannot",
          "[graph][planner]") {
  // A wall on x = 5 for y < 5. The policy steps straight toward its goal, at most 1 unit, and
  // stays put when the step would cross the wall. The memory goes around the wall's end.
  auto blocked = [](const Vector<float>& a, const Vector<float>& b) {
    if ((a(0) - 5) * (b(0) - 5) > 0) return false;  // same side
    const float t = (5 - a(0)) / (b(0) - a(0));
    return a(1) + t * (b(1) - a(1)) < 5;
  };
  auto policy = [](const Matrix<float>& obs, const Matrix<float>& goal) {
    Matrix<float> d = goal - obs;
    for (Index k = 0; k < d.cols(); ++k)
      if (d.col(k).norm() > 1) d.col(k).normalize();
    return d;  // the displacement
  };
  const auto g = memory({point(0, 0), point(0, 3), point(0, 6), point(2.5f, 8), point(5, 8),
                         point(7.5f, 8), point(10, 6), point(10, 3), point(10, 0)},
                        {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 7}, {7, 8}});
  const NearModel model;
  const gofresh::GraphPlanner planner(g, model);
  auto run = [&](bool plan) {
    Vector<float> s = point(0, 0);
    const Vector<float> goal = point(10, 0);
    auto ep = planner.start(goal);
    for (int t = 0; t < 40; ++t) {
      const Vector<float> target = plan ? planner.goal_for(ep, s) : goal;
      const Vector<float> next = s + Vector<float>(policy(s, target));
      if (!blocked(s, next)) s = next;
    }
    return (s - goal).norm();
  };
  CHECK(run(false) > 4.0f);  // stuck against the wall
  CHECK(run(true) < 0.5f);

  // The same memory with an edge 0 <-> 8 across the wall, as a wrong RNet makes one: the goal's
  // node is one hop away, the goal is handed over, and the policy stays against the wall, until
  // a detour drops the edge.
  const auto shortcut =
      memory({point(0, 0), point(0, 3), point(0, 6), point(2.5f, 8), point(5, 8), point(7.5f, 8),
              point(10, 6), point(10, 3), point(10, 0)},
             {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 7}, {7, 8}, {0, 8}});
  auto run_on = [&](const gofresh::GraphPlannerConfig& config) {
    const gofresh::GraphPlanner p(shortcut, model, config);
    Vector<float> s = point(0, 0);
    const Vector<float> goal = point(10, 0);
    auto ep = p.start(goal);
    for (int t = 0; t < 60; ++t) {
      const Vector<float> next = s + Vector<float>(policy(s, p.goal_for(ep, s)));
      if (!blocked(s, next)) s = next;
    }
    return (s - goal).norm();
  };
  CHECK(run_on({}) > 4.0f);
  CHECK(run_on({.detour_patience = 20}) < 0.5f);
}

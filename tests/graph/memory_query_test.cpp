#include <catch2/catch.hpp>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/parallel.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/graph/memory_query.hpp>
#include <gofresh/graph/planner.hpp>

#include <string>

#include "support/temp_dir.hpp"
#include "support/toy_data.hpp"

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vector;
using gofresh::Vertex;

namespace {

// A directed user model: reachable within 1 of a + (0.3, 0).
struct OffsetModel : gofresh::test::DriftModel {
  OffsetModel() : gofresh::test::DriftModel{.radius = 1.0f, .drift = 0.3f} {}
};

// Without trajectory consistency the memory's nearest nodes are the builder's rule itself,
// which the query must reproduce for every dataset state.
gofresh::ReachabilityGraph plain_memory(const OffsetModel& model,
                                        const gofresh::EpisodeDataset& data, Index candidates,
                                        bool directed = true) {
  return gofresh::build_graph(model, data,
                              {.capacity = 1000,
                               .directed = directed,
                               .nearest_candidates = candidates,
                               .trajectory_consistent = false});
}

}  // namespace

TEST_CASE("MemoryQuery: the nodes of a dataset state are the builder's", "[graph][query]") {
  const OffsetModel model;
  const auto data = gofresh::test::random_walks(20, 30, 6);
  for (const Index candidates : {Index{0}, Index{1}, Index{2}, Index{5}}) {
    INFO("candidates " << candidates);
    const auto g = plain_memory(model, data, candidates);
    REQUIRE(g.built_with);
    CHECK(g.nearest_candidates() == candidates);
    const gofresh::MemoryQuery query(g, model);
    const auto all = query.nodes_of_each(data.observations());
    REQUIRE(static_cast<Index>(all.size()) == data.num_states());
    for (Index s = 0; s < data.num_states(); s += 7) {
      const auto i = static_cast<std::size_t>(s);
      const auto one = query.nodes_of(Vector<float>(data.observation(s)));
      REQUIRE(one == all[i]);
      REQUIRE(one.out == g.nn_out[i]);
      REQUIRE(one.in == g.nn_in[i]);
    }
  }
}

TEST_CASE("MemoryQuery: hops and paths are the reward's graph distance", "[graph][query]") {
  const OffsetModel model;
  const auto data = gofresh::test::random_walks(20, 30, 6);
  const auto g = plain_memory(model, data, 2);
  const gofresh::MemoryQuery query(g, model);
  Index reachable = 0;
  for (Index s = 0; s < data.num_states(); s += 37) {
    for (Index t = 3; t < data.num_states(); t += 53) {
      const Vector<float> from = data.observation(s), to = data.observation(t);
      const auto hops = query.hops(from, to);
      const auto path = query.path(from, to);
      const auto expected = g.graph_distance(s, t);
      if (expected == gofresh::ShortestPaths<gofresh::ReachabilityGraph::Hop>::kUnreachable) {
        REQUIRE_FALSE(hops);
        REQUIRE(path.empty());
        continue;
      }
      ++reachable;
      REQUIRE(hops);
      REQUIRE(*hops == expected);
      REQUIRE(static_cast<Index>(path.size()) == *hops + 1);
      REQUIRE(path.front() == g.nn_out[static_cast<std::size_t>(s)]);
      REQUIRE(path.back() == g.nn_in[static_cast<std::size_t>(t)]);
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        REQUIRE(g.edge_number(path[k], path[k + 1]) >= 0);
    }
  }
  CHECK(reachable > 50);
}

TEST_CASE("MemoryQuery: undirected memories, other candidates, bad sizes", "[graph][query]") {
  const OffsetModel model;
  const auto data = gofresh::test::random_walks(20, 30, 6);
  const auto undirected = plain_memory(model, data, 2, false);
  const gofresh::MemoryQuery query(undirected, model);
  for (Index s = 0; s < data.num_states(); s += 11) {
    const auto n = query.nodes_of(Vector<float>(data.observation(s)));
    REQUIRE(n.in == n.out);
    REQUIRE(n.out == undirected.nn_out[static_cast<std::size_t>(s)]);
  }
  // An explicit rule overrides the recorded one: all nodes on a memory built with 2, as
  // nearest_nodes gives them with 0 candidates (and the recorded rule of a memory built with 0).
  const auto g = plain_memory(model, data, 2);
  const auto g0 = plain_memory(model, data, 0);
  const gofresh::MemoryQuery all_nodes(g, model, Index{0});
  const gofresh::MemoryQuery recorded(g0, model);
  const Matrix<float> emb = model.embed(Matrix<float>(data.observations()));
  const auto expected = gofresh::nearest_nodes(model, emb, g.node_embeddings(), true, 0);
  for (Index s = 0; s < data.num_states(); s += 13) {
    const auto i = static_cast<std::size_t>(s);
    const Vector<float> x = data.observation(s);
    const auto n = all_nodes.nodes_of(x);
    REQUIRE(n.out == expected.out[i]);
    REQUIRE(n.in == expected.in[i]);
    REQUIRE(recorded.nodes_of(x) == gofresh::StateNodes{g0.nn_out[i], g0.nn_in[i]});
  }
  CHECK_THROWS_WITH(
      query.nodes_of(Vector<float>(Vector<float>::Zero(3))),
      Catch::Matchers::Contains("observation of size 3") && Catch::Matchers::Contains("size 2"));
  CHECK_THROWS_WITH(
      query.hops(Vector<float>(Vector<float>::Zero(2)), Vector<float>(Vector<float>::Zero(5))),
      Catch::Matchers::Contains("size 5"));
  CHECK_THROWS_WITH(gofresh::MemoryQuery(g, model, Index{-1}),
                    Catch::Matchers::Contains("candidates"));
}

TEST_CASE("MemoryQuery and GraphPlanner follow the rule the memory was built with",
          "[graph][query][planner]") {
  const OffsetModel model;
  const auto data = gofresh::test::random_walks(20, 30, 6);
  const auto g = plain_memory(model, data, 0);
  const gofresh::GraphPlanner planner(g, model);
  const gofresh::GraphPlanner explicit_rule(g, model, {.nearest_candidates = 0});
  Index waypoints = 0;
  for (Index s = 0; s < data.num_states(); s += 29) {
    const Vector<float> obs = data.observation(s);
    const Vector<float> goal = data.observation((s + data.num_states() / 2) % data.num_states());
    const auto w = planner.waypoint(obs, goal);
    const auto e = explicit_rule.waypoint(obs, goal);
    REQUIRE(w.node == e.node);
    // The same as a fresh episode's first step.
    auto ep = planner.start(goal);
    const Vector<float> first = planner.goal_for(ep, obs);
    REQUIRE(first.isApprox(w.target));
    REQUIRE(ep.waypoint == w.node);
    if (w.node >= 0) {
      ++waypoints;
      REQUIRE(w.target.isApprox(g.node(w.node).observation));
    } else {
      REQUIRE(w.target.isApprox(goal));
    }
  }
  CHECK(waypoints > 0);
}

TEST_CASE("The memory's file keeps the builder's settings; formats 2 to 5 still load",
          "[graph][query][io]") {
  const gofresh::test::TempDir dir;
  const OffsetModel model;
  const auto data = gofresh::test::random_walks(20, 30, 6);
  const auto g = gofresh::build_graph(model, data,
                                      {.capacity = 700,
                                       .overflow = gofresh::NodeOverflow::kStop,
                                       .threshold = 0.25,
                                       .nearest_candidates = 3,
                                       .connect_candidates = 5,
                                       .connect_reversed = true,
                                       .seed = 9});
  gofresh::save_graph(dir / "g.bin", g);
  const auto back = gofresh::load_graph(dir / "g.bin");
  REQUIRE(back.built_with);
  CHECK(back.built_with->capacity == 700);
  CHECK(back.built_with->overflow == gofresh::NodeOverflow::kStop);
  CHECK(back.built_with->threshold == 0.25);
  CHECK(back.built_with->nearest_candidates == 3);
  CHECK(back.built_with->trajectory_consistent);
  CHECK(back.built_with->connect_candidates == 5);
  CHECK(back.built_with->connect_reversed);
  CHECK(back.built_with->seed == 9);
  CHECK(back.nearest_candidates() == 3);

  // Older formats, forged from this one's payload. Format 4 put the path storage (1 + 8 bytes)
  // before the tables, which stats (12 x 8 bytes) follow, and two settings (1 + 8 bytes) at
  // the end of built_with.
  const auto n = static_cast<std::size_t>(g.num_nodes());
  const std::size_t tables = 8 + n * n * 2 + 8 + n * n * 4;
  auto payload_of = [&](const gofresh::ReachabilityGraph& graph) {
    gofresh::save_graph(dir / "now.bin", graph);
    auto archive = gofresh::read_archive(dir / "now.bin", gofresh::kReachabilityGraphKind,
                                         gofresh::kReachabilityGraphVersion);
    std::string payload(archive.payload.remaining(), '\0');
    archive.payload.read_array(payload.data(), payload.size(), "payload");
    return payload;
  };
  auto write_as = [&](const std::string& payload, std::uint32_t version, const char* name) {
    gofresh::ByteWriter old;
    old.write_array(payload.data(), payload.size());
    gofresh::write_archive(dir / name, gofresh::kReachabilityGraphKind, version, old);
    return gofresh::load_graph(dir / name);
  };
  // Format 5: without connect_reversed (1 byte before the seed and the path storage).
  std::string v5 = payload_of(g);
  v5.erase(v5.size() - 9 - 8 - 1, 1);
  const auto from_v5 = write_as(v5, 5, "v5.bin");
  REQUIRE(from_v5.built_with);
  CHECK(from_v5.built_with->connect_candidates == 5);
  CHECK_FALSE(from_v5.built_with->connect_reversed);
  CHECK(from_v5.built_with->seed == 9);
  // Format 4: without connect_candidates either (8 more bytes); its components were joined by
  // the reference's rule.
  std::string v4 = v5;
  v4.erase(v4.size() - 9 - 8 - 8, 8);
  const auto from_v4 = write_as(v4, 4, "v4.bin");
  REQUIRE(from_v4.built_with);
  CHECK(from_v4.built_with->connect_candidates == 0);
  CHECK(from_v4.built_with->seed == 9);
  CHECK(from_v4.paths.hop_table() == g.paths.hop_table());
  // Format 3: with the settings, without the path storage.
  std::string v3 = v4;
  v3.erase(v3.size() - 9, 9);
  const std::size_t settings = 8 + 1 + 3 * 8 + 1 + 8 + 1 + 8;
  v3.erase(v3.size() - settings - 1 - 12 * 8 - tables - 9, 9);
  const auto from_v3 = write_as(v3, 3, "v3.bin");
  REQUIRE(from_v3.built_with);
  CHECK(from_v3.built_with->nearest_candidates == 3);
  CHECK(from_v3.built_with->paths == gofresh::PathStorage::kAllPairs);
  CHECK(from_v3.paths.hop_table() == g.paths.hop_table());
  // Format 2: without the settings either.
  auto hand = g;
  hand.built_with.reset();
  std::string v2 = payload_of(hand);
  v2.pop_back();  // the built_with flag
  v2.erase(v2.size() - 12 * 8 - tables - 9, 9);
  const auto from_v2 = write_as(v2, 2, "v2.bin");
  CHECK_FALSE(from_v2.built_with);
  CHECK(from_v2.nearest_candidates() == gofresh::kDefaultNearestCandidates);
  CHECK(from_v2.paths.hop_table() == g.paths.hop_table());
}

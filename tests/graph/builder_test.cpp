#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/envs/umaze_graph_quality.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <utility>
#include <vector>

#include "support/graph_toys.hpp"

using gofresh::Direction;
using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;
using gofresh::Vertex;
using gofresh::test::node_states;
using gofresh::test::random_walks;
using DriftModel = gofresh::test::RightDriftModel;

namespace {

// The same drift model written by a user with the fast hooks of FastReachabilityModel. It
// counts the calls of each path, so a test can tell which one the builder took.
struct FastDriftModel : DriftModel {
  struct Calls {
    std::atomic<long> generic{0}, fast{0};
  };
  Calls* calls;
  explicit FastDriftModel(Calls& c) : calls(&c) {}
  RowVector<float> logits(const Matrix<float>& from, const Matrix<float>& to) const {
    calls->generic += from.cols();
    return DriftModel::logits(from, to);
  }
  struct Prepared {
    const FastDriftModel* model;
    Matrix<float> nodes;
    gofresh::Vector<float> state_key(const gofresh::Vector<float>& e, Direction) const { return e; }
    void logits_range(const gofresh::Vector<float>& key, Direction d, Index begin, Index end,
                      float* out) const {
      model->calls->fast += end - begin;
      const Matrix<float> block = nodes.middleCols(begin, end - begin);
      const Matrix<float> state = key.replicate(1, end - begin);
      const RowVector<float> l = d == Direction::kOut ? model->DriftModel::logits(state, block)
                                                      : model->DriftModel::logits(block, state);
      std::copy(l.data(), l.data() + l.size(), out);
    }
  };
  Prepared prepare_nodes(const Matrix<float>& nodes) const { return {this, nodes}; }
};
static_assert(gofresh::FastReachabilityModel<FastDriftModel>);
static_assert(!gofresh::FastReachabilityModel<DriftModel>);

gofresh::ReachabilityGraph umaze_graph(const EpisodeDataset& data, Index epochs, Index pairs,
                                       std::uint64_t seed) {
  gofresh::Rng rng(seed);
  gofresh::SiameseRNet<float> net(gofresh::envs::umaze_rnet_config(), rng);
  const gofresh::PairSampler sampler(data, {.tau_reach = 5});
  const auto history = gofresh::train_rnet(
      net, data, sampler,
      {.epochs = epochs, .train_pairs = pairs, .val_pairs = 20000, .seed = seed});
  REQUIRE(history.back().val_accuracy > 0.9);
  return gofresh::build_graph(net.fold(), data, {.capacity = 1000, .seed = seed});
}

// The graph follows the U: no edge through a wall, hops ranked like the room-aware oracle
// distance, and from the start room the rooms come in the order of the U.
void check_follows_the_maze(const gofresh::ReachabilityGraph& g) {
  const auto q = gofresh::envs::umaze_graph_quality(g);
  const auto& h = q.median_hops_from_start_room;
  INFO("nodes per room " << q.nodes_per_room[0] << " " << q.nodes_per_room[1] << " "
                         << q.nodes_per_room[2] << " " << q.nodes_per_room[3]);
  INFO("median hops from room 1 to rooms 1-4: " << h[0] << " " << h[1] << " " << h[2] << " "
                                                << h[3]);
  INFO("rank correlation " << q.oracle.rank_correlation << ", far edges " << q.oracle.far_edges
                           << " of " << q.oracle.edges);
  for (const Index nodes : q.nodes_per_room) CHECK(nodes > 20);
  CHECK(q.non_adjacent_room_edges == 0);
  CHECK(q.oracle.far_edges == 0);
  CHECK(q.oracle.rank_correlation > 0.9);
  CHECK(h[1] >= h[0] + 1);
  CHECK(h[2] >= h[1] + 1);
  CHECK(h[3] >= h[2] + 1);
}

// With the default rules (the argmax over the 2 nearest embeddings, nearest nodes made to agree
// with the trajectories) on a tenth of the paper's data and a tenth of its RNet budget. The
// paper's rule (argmax over all nodes) gives shortcut edges through the walls on some seeds at
// this size (571 on seed 1). Measured with the default rules over seeds 1-6 and 1-4 of this
// size, built with -ffp-contract=off and portably (-march=x86-64), and seeds 0-7 built
// natively: no edge between non-adjacent rooms, rank correlation 0.956-0.971, median hops from
// room 1 3 / 5 / 7-8 / 10-11.

}  // namespace

TEST_CASE("build_graph: nearest nodes, edges, provenance and connectivity", "[graph][builder]") {
  const DriftModel model;
  const auto data = random_walks(40, 60, 2);
  // The paper's rule: NN_out / NN_in over all nodes, as they come.
  const auto g = gofresh::build_graph(
      model, data, {.capacity = 1000, .nearest_candidates = 0, .trajectory_consistent = false});
  const Matrix<float> nodes = g.node_embeddings();
  const Vertex n = g.num_nodes();
  REQUIRE(n > 5);
  // Nodes are pairwise not close; every state is close to some node (capacity not reached).
  for (Vertex a = 0; a < n; ++a)
    for (Vertex b = 0; b < n; ++b)
      if (a != b) REQUIRE(model.logits(nodes.col(a), nodes.col(b))(0) <= 0);
  // NN_out / NN_in are the argmaxes.
  for (Index s = 0; s < data.num_states(); s += 7) {
    const Matrix<float> x = data.observation(s).replicate(1, n);
    Index out, in;
    model.logits(x, nodes).maxCoeff(&out);
    model.logits(nodes, x).maxCoeff(&in);
    REQUIRE(g.nn_out[static_cast<std::size_t>(s)] == out);
    REQUIRE(g.nn_in[static_cast<std::size_t>(s)] == in);
  }
  // Every edge with provenance is produced by one of its transitions under the three rules.
  const auto& csr = g.graph.topology();
  std::int64_t with_provenance = 0;
  for (Vertex u = 0; u < n; ++u)
    for (const Vertex v : csr.out_edges(u)) {
      const auto transitions = g.provenance.of(csr.edge_index(u, v));
      if (!transitions.empty()) ++with_provenance;
      for (const auto t : transitions) {
        const auto s0 = static_cast<std::size_t>(data.transition_state(t));
        const auto s1 = s0 + 1;
        const bool made = (g.nn_in[s0] == u && g.nn_out[s0] == v) ||
                          (g.nn_in[s1] == u && g.nn_out[s1] == v) ||
                          (g.nn_in[s0] == u && g.nn_out[s1] == v);
        REQUIRE(made);
      }
    }
  CHECK(with_provenance == g.num_edges() - g.stats.connecting_edges);
  // Strongly connected; distances are consistent with paths.
  CHECK(gofresh::strongly_connected_components(csr).count == 1);
  for (Vertex a = 0; a < n; a += 3)
    for (Vertex b = 0; b < n; b += 5) {
      const auto p = g.paths.path(a, b);
      REQUIRE(p.size() == static_cast<std::size_t>(g.paths.hops(a, b)) + 1);
    }
  CHECK(g.graph_distance(0, 0) == g.paths.hops(g.nn_out[0], g.nn_in[0]));

  // The default rules: the argmax over the nearest embeddings, then agreement with the
  // trajectories.
  const auto d = gofresh::build_graph(model, data, {.capacity = 1000});
  auto expected = gofresh::nearest_nodes(model, data.observations(), nodes, true,
                                         gofresh::kDefaultNearestCandidates);
  std::vector<Index> states;
  for (const auto& node : d.graph.nodes()) states.push_back(node.state);
  gofresh::make_trajectory_consistent(data, expected, states);
  CHECK(d.nn_out == expected.out);
  CHECK(d.nn_in == expected.in);
}

TEST_CASE("build_graph: a user model with the fast hooks gets the fast path, same graph",
          "[graph][builder][concepts]") {
  const auto data = random_walks(30, 40, 2);
  FastDriftModel::Calls calls;
  const FastDriftModel fast(calls);
  const auto g = gofresh::build_graph(fast, data, {.capacity = 1000});
  CHECK(calls.fast > 0);
  CHECK(calls.generic == 0);
  const auto plain = gofresh::build_graph(DriftModel{}, data, {.capacity = 1000});
  CHECK(node_states(g) == node_states(plain));
  CHECK(g.nn_out == plain.nn_out);
  CHECK(g.nn_in == plain.nn_in);
  CHECK(g.graph.topology().targets() == plain.graph.topology().targets());
}

TEST_CASE("build_graph: the graph is joined into one component", "[graph][builder]") {
  // Two far-apart clusters of walks: no transition links them, so connection must.
  const DriftModel model;
  auto data = random_walks(10, 30, 3);
  const auto far = random_walks(10, 30, 4);
  for (Index e = 0; e < far.num_episodes(); ++e) {
    Matrix<float> obs = far.episode_observations(e);
    obs.row(1).array() += 100.f;
    data.add_episode(obs, far.episode_actions(e));
  }
  const auto g = gofresh::build_graph(model, data, {.capacity = 1000});
  CHECK(g.stats.components_before_connection > 1);
  CHECK(g.stats.connecting_edges >= 2);
  CHECK(gofresh::strongly_connected_components(g.graph.topology()).count == 1);
}

namespace {

// A comparator that confuses a point with the one 50 units to its right (logit 1 - the
// smaller of the two distances): far pairs score as if they were one spot.
struct AliasModel {
  using scalar_type = float;
  Matrix<float> embed(const Matrix<float>& obs) const { return obs; }
  RowVector<float> logits(const Matrix<float>& from, const Matrix<float>& to) const {
    Matrix<float> d = to - from;
    const RowVector<float> near = d.colwise().norm();
    d.row(0).array() -= 50.f;
    return RowVector<float>(1.f - near.array().min(d.colwise().norm().array()));
  }
};

// Nodes on a line: A = {0, 1}, B = {3, 4, 5}, F = {51, 52, 53}, each group a two-way chain.
struct ThreeIslands {
  Matrix<float> nodes{2, 8};
  gofresh::EdgeSet edges;
  ThreeIslands() {
    const float x[] = {0, 1, 3, 4, 5, 51, 52, 53};
    nodes.setZero();
    for (Index i = 0; i < 8; ++i) nodes(0, i) = x[i];
    edges.adjacency = gofresh::AdjacencyList(8);
    edges.reverse = gofresh::AdjacencyList(8);
    for (const auto& [u, v] : {std::pair{0, 1}, {2, 3}, {3, 4}, {5, 6}, {6, 7}})
      for (const auto& [a, b] : {std::pair{u, v}, {v, u}}) {
        edges.adjacency.add_edge(a, b);
        edges.reverse.add_edge(b, a);
      }
  }
  [[nodiscard]] float longest_from_a() const {
    float longest = 0;
    for (const Vertex a : {0, 1})
      for (const Vertex b : edges.adjacency.out_edges(a))
        longest = std::max(longest, std::abs(nodes(0, b) - nodes(0, a)));
    for (const Vertex b : {0, 1})
      for (const Vertex a : edges.reverse.out_edges(b))
        longest = std::max(longest, std::abs(nodes(0, b) - nodes(0, a)));
    return longest;
  }
};

}  // namespace

TEST_CASE("connect_components: candidates keep the joins among near embeddings",
          "[graph][builder]") {
  const AliasModel model;
  // The reference's rule: the best logit out of the smallest island A is to F, 50 units away,
  // which the comparator takes for A itself.
  ThreeIslands all;
  const auto joined = gofresh::connect_components(model, all.nodes, all.edges, true, 0);
  CHECK(joined.components_before == 3);
  CHECK(all.edges.adjacency.has_edge(1, 5));
  CHECK(all.longest_from_a() > 40.f);
  CHECK(gofresh::strongly_connected_components(all.edges.adjacency).count == 1);
  // Two candidates: A is joined to B, its neighbour in embedding space, and F to A or B by its
  // own nearest ones; the graph is still one component.
  for (const Index k : {Index{1}, Index{2}, Index{3}}) {
    ThreeIslands near;
    const auto c = gofresh::connect_components(model, near.nodes, near.edges, true, k);
    INFO("candidates " << k);
    CHECK(c.components_before == 3);
    CHECK(gofresh::strongly_connected_components(near.edges.adjacency).count == 1);
    CHECK(near.longest_from_a() < 5.f);
  }
  // As many candidates as nodes is the reference's rule.
  ThreeIslands wide;
  gofresh::connect_components(model, wide.nodes, wide.edges, true, 8);
  CHECK(wide.edges.adjacency.has_edge(1, 5));
  ThreeIslands bad;
  CHECK_THROWS_WITH(gofresh::connect_components(model, bad.nodes, bad.edges, true, -1),
                    Catch::Matchers::Contains("candidates"));
  CHECK_THROWS_WITH((gofresh::GraphBuilderConfig{.connect_candidates = -2}.validate()),
                    Catch::Matchers::Contains("connect_candidates"));
}

TEST_CASE("connect_components: reversed joins undo a transition, never a join",
          "[graph][builder]") {
  const AliasModel model;
  // One-way transitions from B (node 2, x = 3) into A (node 1, x = 1) and from F (node 7,
  // x = 53) into B (node 4, x = 5): F -> B -> A, and A is the smallest component.
  auto islands = [](bool f_to_b) {
    ThreeIslands t;
    for (const auto& [u, v] : {std::pair{2, 1}, {7, 4}})
      if (u != 7 || f_to_b) {
        t.edges.adjacency.add_edge(u, v);
        t.edges.reverse.add_edge(v, u);
      }
    return t;
  };
  // The reference's rule: A's best join out over every node is to F (node 5, x = 51), 50 units
  // away, and closes the cycle F -> B -> A -> F.
  ThreeIslands reference = islands(true);
  const auto one = gofresh::connect_components(model, reference.nodes, reference.edges, true, 0);
  CHECK(one.edges_added == 1);
  CHECK(one.edges_reversed == 0);
  CHECK(reference.edges.adjacency.has_edge(1, 5));
  // Reversed: A goes back along its transition to B (1 -> 2), and F, which the transition
  // 7 -> 4 leaves, is entered back along it (4 -> 7); nothing crosses the 50 units.
  ThreeIslands back = islands(true);
  const auto two = gofresh::connect_components(model, back.nodes, back.edges, true, 0, true);
  CHECK(two.components_before == 3);
  CHECK(two.edges_added == 2);
  CHECK(two.edges_reversed == 2);
  CHECK(back.edges.adjacency.has_edge(1, 2));
  CHECK(back.edges.adjacency.has_edge(4, 7));
  CHECK(back.longest_from_a() < 5.f);
  CHECK(gofresh::strongly_connected_components(back.edges.adjacency).count == 1);
  // F without a transition is joined by the reference's rule: 1 -> 5 into it, then 5 -> 4 out of
  // it, and not 5 -> 1, which would reverse the join that entered it.
  ThreeIslands lone = islands(false);
  const auto three = gofresh::connect_components(model, lone.nodes, lone.edges, true, 0, true);
  CHECK(three.edges_added == 3);
  CHECK(three.edges_reversed == 1);
  CHECK(lone.edges.adjacency.has_edge(1, 2));
  CHECK(lone.edges.adjacency.has_edge(1, 5));
  CHECK(lone.edges.adjacency.has_edge(5, 4));
  CHECK_FALSE(lone.edges.adjacency.has_edge(5, 1));
  CHECK(gofresh::strongly_connected_components(lone.edges.adjacency).count == 1);
  CHECK_FALSE(gofresh::GraphBuilderConfig{}.connect_reversed);
}

TEST_CASE("build_graph: deterministic across thread counts, subsampling included",
          "[graph][builder]") {
  const DriftModel model;
  const auto data = random_walks(50, 50, 5);
  const gofresh::GraphBuilderConfig config{
      .capacity = 20, .node_ratio = 0.5, .edge_ratio = 0.3, .seed = 9};
  gofresh::set_num_threads(1);
  const auto one = gofresh::build_graph(model, data, config);
  gofresh::set_num_threads(2);
  const auto two = gofresh::build_graph(model, data, config);
  CHECK(node_states(one) == node_states(two));
  CHECK(one.nn_out == two.nn_out);
  CHECK(one.graph.topology().targets() == two.graph.topology().targets());
  CHECK(one.provenance.transitions == two.provenance.transitions);
  CHECK(one.stats.transitions_used < data.num_transitions() / 2);
}

TEST_CASE("build_graph on the U-maze with a trained RNet: the graph follows the maze",
          "[graph][builder][umaze][learning]") {
  const auto data =
      gofresh::envs::generate_umaze_dataset({.episodes = 1000, .length = 1000, .seed = 1});
  check_follows_the_maze(umaze_graph(data, 20, 250000, 1));
}

// At the paper's data size and RNet budget. Slow (several minutes); run with
// `graph_test "[slow]"`.
TEST_CASE("build_graph on the paper's U-maze data: the graph follows the maze", "[.slow][umaze]") {
  const auto data =
      gofresh::envs::generate_umaze_dataset({.episodes = 10000, .length = 1000, .seed = 2});
  check_follows_the_maze(umaze_graph(data, 100, 500000, 2));
}

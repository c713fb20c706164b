#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>

#include "support/temp_dir.hpp"
#include "support/toy_data.hpp"

#include <algorithm>

using gofresh::Direction;
using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;
using gofresh::Vertex;

namespace {

using gofresh::test::random_walks;

// A directed user model: reachable within 1 of a + (0.3, 0).
struct DriftModel : gofresh::test::DriftModel {
  DriftModel() : gofresh::test::DriftModel{.radius = 1.0f, .drift = 0.3f} {}
};

// The sequential scan of the definition, for comparison.
std::vector<Index> sequential_nodes(const DriftModel& m, const EpisodeDataset& d,
                                    const gofresh::GraphBuilderConfig& c) {
  std::vector<Index> nodes;
  gofresh::Rng replace = gofresh::Rng(c.seed).split(1);
  for (Index s = 0; s < d.num_states(); ++s) {
    const Matrix<float> x = d.observation(s);
    bool novel = true;
    for (const Index n : nodes) {
      const Matrix<float> y = d.observation(n);
      if (m.logits(x, y)(0) > 0 || m.logits(y, x)(0) > 0) {
        novel = false;
        break;
      }
    }
    if (!novel) continue;
    if (static_cast<Index>(nodes.size()) < c.capacity)
      nodes.push_back(s);
    else if (c.overflow == gofresh::NodeOverflow::kReplaceRandom)
      nodes[static_cast<std::size_t>(gofresh::uniform_int(replace, 0, c.capacity - 1))] = s;
  }
  return nodes;
}

std::vector<Index> node_states(const gofresh::ReachabilityGraph& g) {
  std::vector<Index> out;
  for (const auto& n : g.graph.nodes()) out.push_back(n.state);
  return out;
}

}  // namespace

TEST_CASE("build_graph: node selection equals the sequential definition", "[graph][builder]") {
  const DriftModel model;
  const auto data = random_walks(30, 40, 1);
  for (const auto overflow : {gofresh::NodeOverflow::kStop, gofresh::NodeOverflow::kReplaceRandom})
    for (const Index capacity : {Index{5}, Index{1000}}) {
      const gofresh::GraphBuilderConfig config{
          .capacity = capacity, .overflow = overflow, .seed = 4};
      const auto g = gofresh::build_graph(model, data, config);
      INFO("capacity " << capacity << " overflow " << static_cast<int>(overflow));
      CHECK(node_states(g) == sequential_nodes(model, data, config));
    }
}

TEST_CASE("build_graph: nearest nodes, edges, provenance and connectivity", "[graph][builder]") {
  const DriftModel model;
  const auto data = random_walks(40, 60, 2);
  const auto g = gofresh::build_graph(model, data, {.capacity = 1000});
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
  CHECK(with_provenance == g.graph.num_edges() - g.stats.connecting_edges);
  // Strongly connected; distances are consistent with paths.
  CHECK(gofresh::strongly_connected_components(csr).count == 1);
  for (Vertex a = 0; a < n; a += 3)
    for (Vertex b = 0; b < n; b += 5) {
      const auto p = g.paths.path(a, b);
      REQUIRE(p.size() == static_cast<std::size_t>(g.paths.hops(a, b)) + 1);
    }
  CHECK(g.graph_distance(0, 0) == g.paths.hops(g.nn_out[0], g.nn_in[0]));
}

TEST_CASE("nearest_nodes: candidates restrict the argmax to the K nearest embeddings",
          "[graph][builder]") {
  // Integer embeddings: distances are exact, so ties at the K-th distance are common and all of
  // them are candidates. The drifting model's argmax is not the nearest node, so the
  // restriction matters.
  const DriftModel model;
  gofresh::Rng rng(12);
  auto grid = [&](Index cols) {
    Matrix<float> m(2, cols);
    for (Index i = 0; i < m.size(); ++i)
      m.data()[i] = static_cast<float>(gofresh::uniform_int(rng, -5, 5));
    return m;
  };
  const Matrix<float> states = grid(600);
  const Matrix<float> nodes = grid(40);
  const Index n = nodes.cols();
  auto first_max = [](const RowVector<float>& v, const std::vector<bool>& allowed) {
    Index best = -1;
    for (Index j = 0; j < v.size(); ++j)
      if (allowed[static_cast<std::size_t>(j)] && (best < 0 || v(j) > v(best))) best = j;
    return static_cast<Vertex>(best);
  };
  for (const Index k : {Index{1}, Index{3}, Index{8}, n, n + 10}) {
    gofresh::set_num_threads(1);
    const auto one = gofresh::nearest_nodes(model, states, nodes, true, k);
    gofresh::set_num_threads(2);
    const auto two = gofresh::nearest_nodes(model, states, nodes, true, k);
    CHECK(one.out == two.out);
    CHECK(one.in == two.in);
    for (Index s = 0; s < states.cols(); ++s) {
      const RowVector<float> dist = (nodes.colwise() - states.col(s)).colwise().squaredNorm();
      RowVector<float> sorted = dist;
      std::sort(sorted.data(), sorted.data() + n);
      const float radius = sorted(std::min(k, n) - 1);
      std::vector<bool> allowed(static_cast<std::size_t>(n));
      for (Index j = 0; j < n; ++j) allowed[static_cast<std::size_t>(j)] = dist(j) <= radius;
      const Matrix<float> x = states.col(s).replicate(1, n);
      INFO("k = " << k << ", state " << s);
      REQUIRE(two.out[static_cast<std::size_t>(s)] == first_max(model.logits(x, nodes), allowed));
      REQUIRE(two.in[static_cast<std::size_t>(s)] == first_max(model.logits(nodes, x), allowed));
    }
  }
  // K >= the node count is the unrestricted argmax.
  const auto all = gofresh::nearest_nodes(model, states, nodes);
  const auto wide = gofresh::nearest_nodes(model, states, nodes, true, n);
  CHECK(all.out == wide.out);
  CHECK(all.in == wide.in);
  CHECK_THROWS_WITH(gofresh::nearest_nodes(model, states, nodes, true, -1),
                    Catch::Matchers::Contains("candidates"));
  CHECK_THROWS_WITH((gofresh::GraphBuilderConfig{.nearest_candidates = -2}.validate()),
                    Catch::Matchers::Contains("nearest_candidates"));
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

TEST_CASE("graph: save/load round trip and npz export", "[graph][builder]") {
  gofresh::test::TempDir dir;
  const DriftModel model;
  const auto data = random_walks(20, 30, 6);
  const auto g = gofresh::build_graph(model, data, {.capacity = 1000});
  gofresh::save_graph(dir / "g.bin", g);
  const auto back = gofresh::load_graph(dir / "g.bin");
  CHECK(node_states(back) == node_states(g));
  CHECK(back.graph.topology().targets() == g.graph.topology().targets());
  CHECK(back.provenance.transitions == g.provenance.transitions);
  CHECK(back.paths.hop_table() == g.paths.hop_table());
  CHECK(back.nn_in == g.nn_in);
  CHECK(back.node_observations() == g.node_observations());
  std::string bytes = gofresh::read_file(dir / "g.bin");
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 4);
  gofresh::write_file_atomic(dir / "bad.bin", bytes);
  CHECK_THROWS_WITH(gofresh::load_graph(dir / "bad.bin"), Catch::Matchers::Contains("checksum"));

  gofresh::export_graph_npz(dir / "g.npz", g);
  const auto npz = gofresh::io::read_npz(dir / "g.npz");
  const Vertex n = g.num_nodes();
  CHECK(npz.at("node_obs", {n, 2}).size() == 2 * n);
  CHECK(npz.at("edges", {g.graph.num_edges(), 2}).size() == 2 * g.graph.num_edges());
  const auto hops = npz.at("hops", {n, n}).as_matrix<int>();  // hops(col = from, row = to)
  for (Vertex a = 0; a < n; ++a)
    for (Vertex b = 0; b < n; ++b) REQUIRE(hops(b, a) == g.paths.hops(a, b));
  CHECK(npz.at("nn_out", {data.num_states()}).size() == data.num_states());
}

namespace {

// Mean graph distance from dataset states within 2 of the start (0, 0) to the states of each
// room (index 1..4).
std::array<double, 5> hops_from_start(const gofresh::ReachabilityGraph& g,
                                      const EpisodeDataset& data) {
  using gofresh::envs::UMaze;
  std::array<double, 5> sum{};
  std::array<int, 5> count{};
  for (Index s = 0; s < data.num_states(); ++s) {
    const auto o = data.observation(s);
    if (std::hypot(o(0), o(1)) > 2.f) continue;
    for (Index t = s % 1009; t < data.num_states(); t += 1009) {
      const auto q = data.observation(t);
      const auto r = static_cast<std::size_t>(UMaze::room_of(q(0), q(1)));
      sum[r] += g.graph_distance(s, t);
      ++count[r];
    }
  }
  for (std::size_t r = 1; r <= 4; ++r) sum[r] /= count[r];
  return sum;
}

gofresh::ReachabilityGraph umaze_graph(const EpisodeDataset& data, Index epochs, Index pairs,
                                       Index nearest_candidates) {
  gofresh::Rng rng(1);
  gofresh::SiameseRNet<float> net(gofresh::RNetConfig::maze(), rng);
  const gofresh::PairSampler sampler(data, {.tau_reach = 5});
  const auto history = gofresh::train_rnet(
      net, data, sampler, {.epochs = epochs, .train_pairs = pairs, .val_pairs = 20000, .seed = 1});
  REQUIRE(history.back().val_accuracy > 0.9);
  return gofresh::build_graph(net.fold(), data,
                              {.capacity = 1000, .nearest_candidates = nearest_candidates});
}

}  // namespace

TEST_CASE("build_graph on the U-maze with a trained RNet: coverage and room order",
          "[graph][builder][umaze][learning]") {
  using gofresh::envs::UMaze;
  const auto data =
      gofresh::envs::generate_umaze_dataset({.episodes = 300, .length = 500, .seed = 1});
  const auto g = umaze_graph(data, 6, 100000, 0);
  std::array<int, 5> per_room{};
  for (const auto& node : g.graph.nodes())
    ++per_room[static_cast<std::size_t>(UMaze::room_of(node.observation(0), node.observation(1)))];
  for (int r = 1; r <= 4; ++r) CHECK(per_room[static_cast<std::size_t>(r)] > 5);
  // Along the U from the start: room 1, then 2, then 3; room 4 beyond room 1. At this size the
  // shortcuts through the wall between rooms 1 and 4 keep room 4 short of room 3 (see the
  // next test for the full U).
  const auto hops = hops_from_start(g, data);
  INFO("mean hops from the start to rooms 1-4: " << hops[1] << " " << hops[2] << " " << hops[3]
                                                 << " " << hops[4]);
  CHECK(hops[2] > hops[1]);
  CHECK(hops[3] > hops[2]);
  CHECK(hops[4] > hops[1]);
}

// At the paper's data size and RNet budget. With the paper's argmax over all nodes
// (nearest_candidates = 0) the trained comparator gives 0.2% of the states a nearest node out
// of their reach (more than 6 units away, mostly in another room), and the resulting shortcut
// edges put room 4 about as close to the start as room 2 (mean hops 3.6 / 4.2 / 3.4 to rooms
// 2 / 3 / 4); with the argmax over the 8 nodes nearest in embedding space the graph has no
// edge between non-adjacent rooms and follows the U (6.0 / 8.4 / 11.2). Slow (several
// minutes); run with `graph_test "[slow]"`.
TEST_CASE("build_graph on the paper's U-maze data: the graph follows the U", "[.slow][umaze]") {
  const auto data =
      gofresh::envs::generate_umaze_dataset({.episodes = 10000, .length = 1000, .seed = 1});
  const auto g = umaze_graph(data, 100, 500000, 8);
  const auto hops = hops_from_start(g, data);
  INFO("mean hops from the start to rooms 1-4: " << hops[1] << " " << hops[2] << " " << hops[3]
                                                 << " " << hops[4]);
  CHECK(hops[2] > hops[1]);
  CHECK(hops[3] > hops[2]);
  CHECK(hops[4] > hops[3]);
}

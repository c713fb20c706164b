#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/umaze_graph_quality.hpp>
#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/quality.hpp>

#include <cmath>
#include <vector>

using gofresh::AdjacencyList;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vertex;

namespace {

// A path graph 0 <-> 1 <-> ... <-> n-1 on the line, node v at x = v.
struct Line {
  AdjacencyList graph;
  Matrix<double> x;
  explicit Line(Vertex n) : graph(n), x(1, n) {
    for (Vertex v = 0; v < n; ++v) {
      x(0, v) = v;
      if (v + 1 < n) {
        graph.add_edge(v, v + 1);
        graph.add_edge(v + 1, v);
      }
    }
  }
};

double abs_distance(const auto& a, const auto& b) { return std::abs(a(0) - b(0)); }

// Pearson correlation of plain ranks, for samples without ties.
double rank_pearson(const std::vector<double>& x, const std::vector<double>& y) {
  auto rank = [](const std::vector<double>& v) {
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      for (std::size_t j = 0; j < v.size(); ++j) r[i] += v[j] < v[i] ? 1.0 : 0.0;
    return r;
  };
  const auto rx = rank(x), ry = rank(y);
  const double n = static_cast<double>(x.size());
  double d2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) d2 += (rx[i] - ry[i]) * (rx[i] - ry[i]);
  return 1 - 6 * d2 / (n * (n * n - 1));
}

}  // namespace

TEST_CASE("spearman: ranks, ties and degenerate samples", "[graph][quality]") {
  CHECK(gofresh::spearman({1, 2, 3, 4}, {10, 20, 30, 40}) == Approx(1.0));
  CHECK(gofresh::spearman({1, 2, 3, 4}, {4, 3, 2, 1}) == Approx(-1.0));
  // Monotone transforms do not change it.
  CHECK(gofresh::spearman({1, 2, 3, 4, 5}, {1, 8, 27, 64, 125}) == Approx(1.0));
  // Without ties it is the classic 1 - 6 sum d^2 / (n (n^2 - 1)).
  gofresh::Rng rng(3);
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    x.push_back(gofresh::uniform(rng, 0.0, 1.0));
    y.push_back(x.back() + gofresh::uniform(rng, 0.0, 0.5));
  }
  CHECK(gofresh::spearman(x, y) == Approx(rank_pearson(x, y)).margin(1e-12));
  // Ties take average ranks: x = (1, 1, 2) has ranks (1.5, 1.5, 3); against (1, 2, 3) the
  // Pearson correlation of the ranks is sqrt(3) / 2.
  CHECK(gofresh::spearman({1, 1, 2}, {1, 2, 3}) == Approx(std::sqrt(3.0) / 2));
  CHECK(gofresh::spearman({1, 1, 1}, {1, 2, 3}) == 0.0);
  CHECK_THROWS_WITH(gofresh::spearman({1, 2}, {1}), Catch::Matchers::Contains("2 and 1"));
  CHECK_THROWS_WITH(gofresh::spearman({1}, {1}), Catch::Matchers::Contains("2 values"));
}

TEST_CASE("graph_quality: a graph that follows the line, and one with a shortcut",
          "[graph][quality]") {
  Line line(30);
  const gofresh::ShortestPaths<> paths(line.graph);
  auto oracle = [](const auto& a, const auto& b) { return abs_distance(a, b); };
  const auto q = gofresh::graph_quality(paths, line.x, oracle, {.far_distance = 1.5});
  CHECK(q.nodes == 30);
  CHECK(q.pairs == 30 * 29);
  CHECK(q.rank_correlation == Approx(1.0));  // hops equal the distance
  CHECK(q.edges == 58);
  CHECK(q.far_edges == 0);
  CHECK(q.far_edge_share == 0.0);
  CHECK(q.max_edge_distance == 1.0);

  // A shortcut 0 <-> 29 folds the line into a ring: far pairs come out close.
  line.graph.add_edge(0, 29);
  line.graph.add_edge(29, 0);
  const gofresh::ShortestPaths<> ring(line.graph);
  const auto bad = gofresh::graph_quality(ring, line.x, oracle, {.far_distance = 1.5});
  CHECK(bad.edges == 60);
  CHECK(bad.far_edges == 2);
  CHECK(bad.far_edge_share == Approx(2.0 / 60));
  CHECK(bad.max_edge_distance == 29.0);
  CHECK(bad.rank_correlation < 0.8);
}

TEST_CASE("graph_quality: sampled pairs are deterministic on any thread count",
          "[graph][quality]") {
  Line line(200);
  const gofresh::ShortestPaths<> paths(line.graph);
  auto oracle = [](const auto& a, const auto& b) { return abs_distance(a, b); };
  const gofresh::GraphQualityConfig config{.far_distance = 1.5, .max_pairs = 5000, .seed = 7};
  gofresh::set_num_threads(1);
  const auto one = gofresh::graph_quality(paths, line.x, oracle, config);
  gofresh::set_num_threads(2);
  const auto two = gofresh::graph_quality(paths, line.x, oracle, config);
  CHECK(one.pairs == 5000);
  CHECK(one.rank_correlation == two.rank_correlation);
  CHECK(one.rank_correlation == Approx(1.0));
  CHECK(one.edges == 398);  // edges are always counted in full

  // Unreachable pairs are left out of the correlation.
  AdjacencyList oneway(3);
  oneway.add_edge(0, 1);
  oneway.add_edge(1, 2);
  const Matrix<double> x = (Matrix<double>(1, 3) << 0, 1, 2).finished();
  const auto q = gofresh::graph_quality(gofresh::ShortestPaths<>(oneway), x, oracle);
  CHECK(q.pairs == 3);
  CHECK(q.rank_correlation == Approx(1.0));
}

TEST_CASE("graph_quality: errors name the bad value", "[graph][quality]") {
  Line line(4);
  const gofresh::ShortestPaths<> paths(line.graph);
  auto oracle = [](const auto& a, const auto& b) { return abs_distance(a, b); };
  CHECK_THROWS_WITH(gofresh::graph_quality(paths, Matrix<double>(1, 3), oracle),
                    Catch::Matchers::Contains("3 node states for 4 nodes"));
  CHECK_THROWS_WITH(gofresh::graph_quality(paths, line.x, oracle, {.far_distance = -1}),
                    Catch::Matchers::Contains("far_distance"));
  CHECK_THROWS_WITH(gofresh::graph_quality(paths, line.x, oracle, {.max_pairs = 1}),
                    Catch::Matchers::Contains("max_pairs"));
  CHECK_THROWS_WITH(
      gofresh::graph_quality(paths, line.x, [](const auto&, const auto&) { return NAN; }),
      Catch::Matchers::Contains("oracle distance"));
}

TEST_CASE("umaze_graph_quality: wall edges and hops from the start room", "[graph][quality]") {
  // Two nodes per room along the U: room r holds nodes 2(r-1) and 2(r-1)+1.
  using gofresh::envs::UMaze;
  const std::vector<gofresh::envs::Point2> at = {{0, 0},    {4, -8},   {4, -16}, {8, -22},
                                                 {16, -22}, {20, -16}, {20, -8}, {20, 0}};
  std::vector<gofresh::MemoryNode> nodes;
  for (std::size_t v = 0; v < at.size(); ++v) {
    gofresh::MemoryNode node;
    node.state = static_cast<Index>(v);
    node.observation = gofresh::envs::PointUMaze::observation_of<float>({at[v].x, at[v].y, 0});
    node.embedding = gofresh::Vector<float>::Zero(2);
    nodes.push_back(node);
  }
  auto make = [&](bool shortcut) {
    AdjacencyList a(8);
    for (Vertex v = 0; v + 1 < 8; ++v) {
      a.add_edge(v, v + 1);
      a.add_edge(v + 1, v);
    }
    if (shortcut) {
      a.add_edge(0, 7);  // room 1 -> room 4, through the wall
      a.add_edge(7, 0);
    }
    gofresh::ReachabilityGraph g;
    g.graph = gofresh::Graph<gofresh::MemoryNode, gofresh::CSRGraph>(nodes, gofresh::CSRGraph(a));
    g.paths = gofresh::ShortestPaths<gofresh::ReachabilityGraph::Hop>(g.graph.topology());
    return g;
  };
  const auto good = gofresh::envs::umaze_graph_quality(make(false));
  CHECK(good.non_adjacent_room_edges == 0);
  CHECK(good.nodes_per_room == std::array<Index, 4>{2, 2, 2, 2});
  // From nodes 0 and 1: room 1 {0, 1, 1, 0} -> 0.5; room 2 {2, 3, 1, 2} -> 2; room 3 -> 4;
  // room 4 -> 6.
  CHECK(good.median_hops_from_start_room == std::array<double, 4>{0.5, 2, 4, 6});
  CHECK(good.oracle.far_edges == 0);
  CHECK(good.oracle.rank_correlation > 0.9);

  const auto bad = gofresh::envs::umaze_graph_quality(make(true));
  CHECK(bad.non_adjacent_room_edges == 2);
  CHECK(bad.oracle.far_edges == 2);
  CHECK(bad.median_hops_from_start_room[3] < bad.median_hops_from_start_room[2]);
  CHECK(bad.oracle.rank_correlation < good.oracle.rank_correlation);
}

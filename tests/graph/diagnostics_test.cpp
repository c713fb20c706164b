#include <catch2/catch.hpp>

#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/diagnostics.hpp>

#include <string>
#include <vector>

#include "support/toy_data.hpp"

using Catch::Matchers::Contains;
using gofresh::Index;
using gofresh::Vector;
using gofresh::Vertex;

namespace {

// A memory of `n` nodes with two-way edges between the listed pairs, as if built from `states`
// dataset states.
gofresh::ReachabilityGraph memory(Vertex n, const std::vector<std::pair<Vertex, Vertex>>& links,
                                  Index states) {
  std::vector<gofresh::MemoryNode> nodes;
  for (Vertex v = 0; v < n; ++v)
    nodes.push_back({v, Vector<float>::Zero(2), Vector<float>::Zero(2)});
  gofresh::AdjacencyList a(n);
  for (const auto& [u, v] : links) {
    a.add_edge(u, v);
    a.add_edge(v, u);
  }
  gofresh::ReachabilityGraph g;
  g.graph = gofresh::Graph<gofresh::MemoryNode, gofresh::CSRGraph>(nodes, gofresh::CSRGraph(a));
  g.nn_out.assign(static_cast<std::size_t>(states), 0);
  g.nn_in = g.nn_out;
  return g;
}

// A side x side grid, each node linked to its right and lower neighbours.
gofresh::ReachabilityGraph grid(Vertex side, Index states) {
  std::vector<std::pair<Vertex, Vertex>> links;
  for (Vertex r = 0; r < side; ++r)
    for (Vertex c = 0; c < side; ++c) {
      if (c + 1 < side) links.emplace_back(r * side + c, r * side + c + 1);
      if (r + 1 < side) links.emplace_back(r * side + c, (r + 1) * side + c);
    }
  return memory(side * side, links, states);
}

}  // namespace

TEST_CASE("graph_warnings: a sound memory gives none", "[graph][diagnostics]") {
  CHECK(gofresh::graph_warnings(grid(10, 100000)).empty());
}

TEST_CASE("graph_warnings: too few nodes, dead ends, made-up edges", "[graph][diagnostics]") {
  // 36 nodes for 100,000 states: coarse.
  const auto coarse = gofresh::graph_warnings(grid(6, 100000));
  REQUIRE(coarse.size() == 1);
  CHECK_THAT(coarse[0], Contains("only 36 nodes for 100000 states") && Contains("threshold"));
  // The same grid for few states is not coarse.
  CHECK(gofresh::graph_warnings(grid(6, 300)).empty());

  // A star: every node but the centre has one neighbour.
  std::vector<std::pair<Vertex, Vertex>> spokes;
  for (Vertex v = 1; v < 60; ++v) spokes.emplace_back(0, v);
  const auto star = gofresh::graph_warnings(memory(60, spokes, 1000));
  REQUIRE(star.size() == 1);
  CHECK_THAT(star[0], Contains("59 of 60 nodes (98%) have one neighbour"));

  auto joined = grid(10, 1000);
  joined.stats.components_before_connection = 4;
  joined.stats.connecting_edges = 30;
  const auto made_up = gofresh::graph_warnings(joined);
  REQUIRE(made_up.size() == 1);
  CHECK_THAT(made_up[0], Contains("30 of 360 edges join 4 parts"));
  CHECK(gofresh::graph_warnings(joined, {.max_connecting_fraction = 0.1}).empty());
}

TEST_CASE("build_graph warns when the memory fills", "[graph][diagnostics]") {
  const gofresh::test::DriftModel model{.radius = 1.0f, .drift = 0.3f};
  const auto data = gofresh::test::random_walks(20, 30, 6);
  std::vector<std::string> lines;
  const auto log = [&](const std::string& line) { lines.push_back(line); };
  const auto roomy = gofresh::build_graph(model, data, {.capacity = 1000}, log);
  for (const auto& line : lines) CHECK_THAT(line, !Contains("memory was full"));
  lines.clear();
  const auto full = gofresh::build_graph(model, data, {.capacity = 5}, log);
  REQUIRE(full.stats.nodes_replaced > 0);
  bool warned = false;
  for (const auto& line : lines)
    warned = warned || (line.starts_with("warning: the memory was full (capacity 5) at state") &&
                        line.find(std::to_string(full.stats.nodes_replaced) +
                                  " later novel states") != std::string::npos);
  CHECK(warned);
  CHECK(roomy.num_nodes() > full.num_nodes());
}

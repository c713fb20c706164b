#include <catch2/catch.hpp>

#include <gofresh/core/random.hpp>
#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/csr.hpp>
#include <gofresh/graph/graph.hpp>

#include <map>
#include <set>

using gofresh::AdjacencyList;
using gofresh::CSRGraph;
using gofresh::Vertex;

namespace {

// Archetype: the least a type must provide to be a GraphStorage.
struct StorageArchetype {
  Vertex num_vertices() const { return 0; }
  std::int64_t num_edges() const { return 0; }
  std::span<const Vertex> out_edges(Vertex) const { return {}; }
  bool has_edge(Vertex, Vertex) const { return false; }
};
static_assert(gofresh::GraphStorage<StorageArchetype>);
static_assert(!gofresh::MutableGraphStorage<StorageArchetype>);
static_assert(gofresh::MutableGraphStorage<AdjacencyList>);
static_assert(gofresh::GraphStorage<CSRGraph>);
static_assert(gofresh::check_graph_storage<CSRGraph>());
static_assert(gofresh::check_graph_storage<StorageArchetype>());
static_assert(!gofresh::MutableGraphStorage<CSRGraph>);

// The user-side generic algorithm the concept is for: collect all edges by traversal.
template <gofresh::GraphStorage G>
std::vector<std::pair<Vertex, Vertex>> edge_list(const G& g) {
  std::vector<std::pair<Vertex, Vertex>> out;
  for (Vertex u = 0; u < g.num_vertices(); ++u)
    for (const Vertex v : g.out_edges(u)) out.emplace_back(u, v);
  return out;
}

}  // namespace

TEST_CASE("AdjacencyList: dense ids, idempotent add_edge, sorted traversal", "[graph][storage]") {
  AdjacencyList g;
  CHECK(g.add_vertex() == 0);
  CHECK(g.add_vertex() == 1);
  CHECK(g.add_vertex() == 2);
  CHECK(g.add_edge(0, 2));
  CHECK(g.add_edge(0, 1));
  CHECK(!g.add_edge(0, 2));  // already there
  CHECK(g.add_edge(2, 2));   // self-loops are the builder's business
  CHECK(g.num_edges() == 3);
  const auto out = g.out_edges(0);
  CHECK(std::vector<Vertex>(out.begin(), out.end()) == std::vector<Vertex>{1, 2});
  CHECK(g.has_edge(0, 1));
  CHECK(!g.has_edge(1, 0));
  CHECK_THROWS_WITH(g.add_edge(0, 3), Catch::Matchers::Contains("vertex 3 out of range"));
}

TEST_CASE("CSRGraph: same traversal as the adjacency list, edge indices, reversal",
          "[graph][storage]") {
  gofresh::Rng rng(1);
  AdjacencyList adj(50);
  std::vector<std::pair<Vertex, Vertex>> edges;
  for (int k = 0; k < 400; ++k) {
    const auto u = static_cast<Vertex>(gofresh::uniform_int(rng, 0, 49));
    const auto v = static_cast<Vertex>(gofresh::uniform_int(rng, 0, 49));
    adj.add_edge(u, v);
    edges.emplace_back(u, v);
  }
  const CSRGraph frozen(adj);
  const CSRGraph from_list(50, edges);
  CHECK(edge_list(frozen) == edge_list(adj));
  CHECK(edge_list(from_list) == edge_list(adj));
  CHECK(frozen.num_edges() == adj.num_edges());
  std::set<std::int64_t> indices;
  for (const auto& [u, v] : edge_list(adj)) {
    REQUIRE(frozen.has_edge(u, v));
    indices.insert(frozen.edge_index(u, v));
  }
  CHECK(indices.size() == static_cast<std::size_t>(adj.num_edges()));
  CHECK(*indices.rbegin() == adj.num_edges() - 1);
  CHECK(frozen.edge_index(0, 0) == (adj.has_edge(0, 0) ? frozen.edge_index(0, 0) : -1));
  const CSRGraph rev = frozen.reversed();
  for (const auto& [u, v] : edge_list(adj)) REQUIRE(rev.has_edge(v, u));
  CHECK(rev.num_edges() == frozen.num_edges());
  CHECK_THROWS_AS(CSRGraph(3, {{0, 3}}), std::invalid_argument);
}

TEST_CASE("Graph: payloads over either storage", "[graph]") {
  gofresh::Graph<std::string> g;
  const Vertex a = g.add_node("a");
  const Vertex b = g.add_node("b");
  CHECK(g.add_edge(a, b));
  CHECK(!g.add_edge(a, b));
  CHECK(g.node(b) == "b");
  const auto frozen = g.with_storage<CSRGraph>();
  CHECK(frozen.num_nodes() == 2);
  CHECK(frozen.has_edge(a, b));
  CHECK(frozen.node(a) == "a");
  CHECK_THROWS_AS((gofresh::Graph<int, CSRGraph>({1, 2, 3}, CSRGraph(2, {}))),
                  std::invalid_argument);
}

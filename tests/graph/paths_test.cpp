#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/csr.hpp>
#include <gofresh/graph/scc.hpp>
#include <gofresh/graph/shortest_paths.hpp>

#include "support/graph_toys.hpp"

using gofresh::AdjacencyList;
using gofresh::Vertex;

namespace {

// Transitive closure by repeated squaring of a boolean matrix: the brute-force reference.
std::vector<char> closure(const AdjacencyList& g) {
  const auto n = static_cast<std::size_t>(g.num_vertices());
  std::vector<char> r(n * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    r[i * n + i] = 1;
    for (const Vertex j : g.out_edges(static_cast<Vertex>(i)))
      r[i * n + static_cast<std::size_t>(j)] = 1;
  }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i)
      if (r[i * n + k])
        for (std::size_t j = 0; j < n; ++j)
          r[i * n + j] = static_cast<char>(r[i * n + j] | r[k * n + j]);
  return r;
}

}  // namespace

TEST_CASE("strongly_connected_components agrees with brute force", "[graph][scc]") {
  gofresh::Rng rng(1);
  for (int trial = 0; trial < 40; ++trial) {
    const auto n = static_cast<Vertex>(gofresh::uniform_int(rng, 1, 60));
    const auto g =
        gofresh::test::random_graph(rng, n, static_cast<int>(gofresh::uniform_int(rng, 0, 3 * n)));
    const auto comps = gofresh::strongly_connected_components(g);
    const auto r = closure(g);
    const auto nn = static_cast<std::size_t>(n);
    for (std::size_t a = 0; a < nn; ++a)
      for (std::size_t b = 0; b < nn; ++b) {
        const bool same = r[a * nn + b] && r[b * nn + a];
        REQUIRE((comps.label[a] == comps.label[b]) == same);
      }
    // Labels are numbered by smallest member.
    Vertex next = 0;
    for (std::size_t v = 0; v < nn; ++v) {
      REQUIRE(comps.label[v] <= next);
      if (comps.label[v] == next) ++next;
    }
    CHECK(next == comps.count);
  }
}

TEST_CASE("SCC: a long chain does not overflow any stack", "[graph][scc]") {
  const Vertex n = 200000;
  AdjacencyList g(n);
  for (Vertex v = 0; v + 1 < n; ++v) g.add_edge(v, v + 1);
  CHECK(gofresh::strongly_connected_components(g).count == n);
  g.add_edge(n - 1, 0);
  CHECK(gofresh::strongly_connected_components(g).count == 1);
}

TEST_CASE("ShortestPaths: BFS hop counts equal Floyd-Warshall; paths use real edges",
          "[graph][paths]") {
  gofresh::Rng rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const auto n = static_cast<Vertex>(gofresh::uniform_int(rng, 1, 50));
    const auto g =
        gofresh::test::random_graph(rng, n, static_cast<int>(gofresh::uniform_int(rng, 0, 4 * n)));
    const gofresh::ShortestPaths<> sp(g);
    const auto fw = gofresh::floyd_warshall_hops(g);
    for (Vertex a = 0; a < n; ++a)
      for (Vertex b = 0; b < n; ++b) {
        const auto d = fw[static_cast<std::size_t>(a * n + b)];
        if (d >= (1u << 30)) {
          REQUIRE(!sp.reachable(a, b));
          REQUIRE(sp.path(a, b).empty());
          continue;
        }
        REQUIRE(sp.hops(a, b) == d);
        const auto p = sp.path(a, b);
        REQUIRE(p.size() == d + 1);
        REQUIRE(p.front() == a);
        REQUIRE(p.back() == b);
        for (std::size_t k = 0; k + 1 < p.size(); ++k) REQUIRE(g.has_edge(p[k], p[k + 1]));
      }
  }
}

TEST_CASE("ShortestPaths: independent of the thread count; too many vertices rejected",
          "[graph][paths]") {
  gofresh::Rng rng(3);
  const auto g = gofresh::test::random_graph(rng, 300, 1500);
  gofresh::set_num_threads(1);
  const gofresh::ShortestPaths<> one(g);
  gofresh::set_num_threads(2);
  const gofresh::ShortestPaths<> two(g);
  CHECK(one.hop_table() == two.hop_table());
  CHECK(one.next_table() == two.next_table());
  CHECK_THROWS_AS(gofresh::ShortestPaths<std::uint8_t>(g), std::invalid_argument);
}

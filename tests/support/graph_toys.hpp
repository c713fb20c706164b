// Graph-test helpers shared by the tests of the builder's stages.
#pragma once

#include <gofresh/core/random.hpp>
#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/reachability_graph.hpp>

#include <vector>

#include "support/toy_data.hpp"

namespace gofresh::test {

/// A directed user model: reachable within 1 of a + (0.3, 0).
struct RightDriftModel : DriftModel {
  RightDriftModel() : DriftModel{.radius = 1.0f, .drift = 0.3f} {}
};

/// A digraph on n vertices with `edges` uniformly drawn edges (duplicates merged).
inline AdjacencyList random_graph(Rng& rng, Vertex n, int edges) {
  AdjacencyList g(n);
  for (int k = 0; k < edges; ++k)
    g.add_edge(static_cast<Vertex>(uniform_int(rng, 0, n - 1)),
               static_cast<Vertex>(uniform_int(rng, 0, n - 1)));
  return g;
}

/// The dataset state of each node, in node order.
template <class Memory>
std::vector<Index> node_states(const Memory& g) {
  std::vector<Index> out;
  for (const auto& n : g.graph.nodes()) out.push_back(n.state);
  return out;
}

}  // namespace gofresh::test

/// @file
/// Signs that a built memory is wrong, found without an oracle: too few nodes, many dead ends,
/// edges that no transition made. build_graph logs them; graph_quality with the user's own
/// distance is the check that settles it.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/reachability_graph.hpp"

namespace gofresh {

/// Thresholds of graph_warnings.
struct GraphWarningLimits {
  Index min_nodes = 50;                   ///< fewer nodes than this is a coarse memory
  double max_leaf_fraction = 0.2;         ///< nodes with one neighbour, of all nodes
  double max_connecting_fraction = 0.05;  ///< edges added to connect components, of all edges
};

/// Warnings about a memory, each a sentence that says what is odd and what to change; empty
/// when nothing looks wrong. A node's neighbours are the nodes it has an edge to or from.
template <MemoryGraphStorage Storage>
[[nodiscard]] std::vector<std::string> graph_warnings(const BasicReachabilityGraph<Storage>& g,
                                                      const GraphWarningLimits& limits = {}) {
  std::vector<std::string> out;
  const Vertex n = g.num_nodes();
  const auto states = static_cast<Index>(g.nn_out.size());
  if (n < limits.min_nodes && states > 10 * limits.min_nodes)
    out.push_back(cat("only ", n, " nodes for ", states,
                      " states: the reachability model judges far states reachable (train it "
                      "longer) or the threshold is too low (raise GraphBuilderConfig::threshold, "
                      "e.g. to 1 or 2); a coarse memory links places through walls. Check it "
                      "with graph_quality and your own distance"));
  if (n > 1) {
    std::vector<std::vector<Vertex>> neighbours(static_cast<std::size_t>(n));
    for (Vertex u = 0; u < n; ++u)
      for (const Vertex v : g.out_edges(u))
        if (v != u) {
          neighbours[static_cast<std::size_t>(u)].push_back(v);
          neighbours[static_cast<std::size_t>(v)].push_back(u);
        }
    Index leaves = 0;
    for (auto& list : neighbours) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
      if (list.size() <= 1) ++leaves;
    }
    const double fraction = static_cast<double>(leaves) / static_cast<double>(n);
    if (fraction > limits.max_leaf_fraction)
      out.push_back(cat(leaves, " of ", n, " nodes (", static_cast<int>(100 * fraction + 0.5),
                        "%) have one neighbour: transitions between them are rare, so paths "
                        "bend through few nodes; use more data or more edges "
                        "(GraphBuilderConfig::edge_ratio 1), or fewer nodes (a lower threshold)"));
  }
  const std::int64_t edges = g.num_edges();
  if (edges > 0 && g.stats.connecting_edges > 0 &&
      static_cast<double>(g.stats.connecting_edges) >
          limits.max_connecting_fraction * static_cast<double>(edges))
    out.push_back(cat(g.stats.connecting_edges, " of ", edges, " edges join ",
                      g.stats.components_before_connection,
                      " parts that no transition links: the data does not cover the space, or "
                      "the nodes are too fine for it (lower the threshold)"));
  return out;
}

}  // namespace gofresh

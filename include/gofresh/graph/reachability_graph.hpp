/// @file
/// The GO-FRESH graph memory: nodes, edges with their dataset transitions, nearest nodes of
/// every dataset state, and all-pairs hop counts.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/builder_config.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/graph.hpp"
#include "gofresh/graph/shortest_paths.hpp"

namespace gofresh {

/// Payload of a memory node: the dataset state it was made from, its observation and its RNet
/// embedding.
struct MemoryNode {
  Index state = 0;
  Vector<float> observation;
  Vector<float> embedding;
};

/// For each edge the dataset transitions that created it, sorted. Edges are numbered in the
/// storage's order (tail u ascending, then heads as out_edges(u) lists them; on CSRGraph,
/// whose heads are increasing, this is its edge index). Edges added to make the graph strongly
/// connected have none.
struct EdgeProvenance {
  std::vector<std::int64_t> offsets{0};  ///< num_edges + 1 entries
  std::vector<std::int64_t> transitions;
  std::vector<std::int64_t> first_edge{0};  ///< num_nodes + 1 entries: edges before each tail

  /// The transitions behind edge number `edge`.
  [[nodiscard]] std::span<const std::int64_t> of(std::int64_t edge) const {
    const auto b = static_cast<std::size_t>(offsets[static_cast<std::size_t>(edge)]);
    const auto e = static_cast<std::size_t>(offsets[static_cast<std::size_t>(edge) + 1]);
    return {transitions.data() + b, e - b};
  }
};

/// Sizes and timings of a graph build.
struct GraphBuildStats {
  Index states_scanned = 0;
  Index nodes_replaced = 0;
  Index transitions_used = 0;
  Index states_reassigned = 0;  ///< nearest nodes moved by make_trajectory_consistent
  Index components_before_connection = 0;
  Index connecting_edges = 0;
  double seconds_embed = 0, seconds_nodes = 0, seconds_nearest = 0, seconds_edges = 0,
         seconds_connect = 0, seconds_paths = 0;
  [[nodiscard]] double seconds_total() const {
    return seconds_embed + seconds_nodes + seconds_nearest + seconds_edges + seconds_connect +
           seconds_paths;
  }
};

/// The built memory graph (frozen), over any GraphStorage (CSRGraph unless asked otherwise:
/// `ReachabilityGraph` is `BasicReachabilityGraph<CSRGraph>`, as std::string is
/// std::basic_string<char>).
///
/// d_g(s, g) = hops(NN_out(s), NN_in(g)): the graph distance from a dataset state s to a
/// dataset state g goes from the node reachable from s to the node from which g is reachable.
template <MemoryGraphStorage Storage = CSRGraph>
struct BasicReachabilityGraph {
  using Hop = std::uint16_t;
  using storage_type = Storage;

  Graph<MemoryNode, Storage> graph;
  EdgeProvenance provenance;
  std::vector<Vertex> nn_out;  ///< per dataset state: argmax_n R(s -> n)
  std::vector<Vertex> nn_in;   ///< per dataset state: argmax_n R(n -> s)
  ShortestPaths<Hop> paths;
  bool directed = true;
  GraphBuildStats stats;
  /// The settings build_graph made it with (saved with it); empty for a memory assembled by
  /// hand or read from a file of format 2. GraphPlanner and MemoryQuery find the nodes of new
  /// states with its `nearest_candidates`, as the builder did.
  std::optional<GraphBuilderConfig> built_with;

  /// The nearest-candidates rule the memory's nodes were chosen with (the built-in default
  /// when it is not recorded).
  [[nodiscard]] Index nearest_candidates() const noexcept {
    return built_with ? built_with->nearest_candidates : kDefaultNearestCandidates;
  }

  [[nodiscard]] Vertex num_nodes() const noexcept { return graph.num_nodes(); }
  [[nodiscard]] std::int64_t num_edges() const noexcept { return graph.num_edges(); }
  /// Node v's payload (its dataset state, observation and embedding).
  [[nodiscard]] const MemoryNode& node(Vertex v) const { return graph.node(v); }
  /// The heads of u's edges, as the storage lists them (increasing on CSRGraph).
  [[nodiscard]] decltype(auto) out_edges(Vertex u) const { return graph.out_edges(u); }

  /// Graph distance (hops) from dataset state s to dataset state g.
  [[nodiscard]] Hop graph_distance(Index s, Index g) const {
    return paths.hops(nn_out[static_cast<std::size_t>(s)], nn_in[static_cast<std::size_t>(g)]);
  }

  /// Number the storage gives edge u -> v (see EdgeProvenance), or -1 if there is none.
  /// O(log out-degree of u) on CSRGraph, O(out-degree of u) on other storages.
  [[nodiscard]] std::int64_t edge_number(Vertex u, Vertex v) const {
    if constexpr (requires { graph.topology().edge_index(u, v); }) {
      return graph.topology().edge_index(u, v);
    } else {
      std::int64_t position = 0;
      for (const auto head : graph.out_edges(u)) {
        if (static_cast<Vertex>(head) == v)
          return provenance.first_edge[static_cast<std::size_t>(u)] + position;
        ++position;
      }
      return -1;
    }
  }

  /// The dataset transitions behind edge u -> v (empty for a connecting edge).
  /// @pre the edge exists.
  [[nodiscard]] std::span<const std::int64_t> transitions_behind(Vertex u, Vertex v) const {
    const std::int64_t e = edge_number(u, v);
    GOFRESH_ASSERT(e >= 0);
    return provenance.of(e);
  }

  /// Node embeddings, one column per node (feat x n).
  [[nodiscard]] Matrix<float> node_embeddings() const {
    const Vertex n = num_nodes();
    Matrix<float> m(n > 0 ? graph.node(0).embedding.size() : 0, n);
    for (Vertex v = 0; v < n; ++v) m.col(v) = graph.node(v).embedding;
    return m;
  }
  /// Node observations, one column per node (obs_dim x n).
  [[nodiscard]] Matrix<float> node_observations() const {
    const Vertex n = num_nodes();
    Matrix<float> m(n > 0 ? graph.node(0).observation.size() : 0, n);
    for (Vertex v = 0; v < n; ++v) m.col(v) = graph.node(v).observation;
    return m;
  }
};

/// The memory over the built-in frozen storage.
using ReachabilityGraph = BasicReachabilityGraph<CSRGraph>;

}  // namespace gofresh

/// @file
/// Building the GO-FRESH graph memory from a dataset and a reachability model (paper Algorithm 1;
/// go_fresh/rnet/memory.py of facebookresearch/go-fresh): build_graph runs the stages, each in its
/// own header and usable alone: node_selection.hpp, nearest_nodes.hpp, trajectory_consistency.hpp
/// and edges.hpp.
#pragma once

#include <algorithm>
#include <concepts>
#include <functional>
#include <string>
#include <vector>

#include "gofresh/core/clock.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/adjacency_list.hpp"
#include "gofresh/graph/builder_config.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/diagnostics.hpp"
#include "gofresh/graph/edges.hpp"
#include "gofresh/graph/nearest_nodes.hpp"
#include "gofresh/graph/node_selection.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/graph/shortest_paths.hpp"
#include "gofresh/graph/trajectory_consistency.hpp"
#include "gofresh/reachability/concepts.hpp"

namespace gofresh {

/// Builds the graph memory (paper Algorithm 1): embed_states, select_nodes, nearest_nodes,
/// build_edges, connect_components, then hop counts and next hops by one BFS per node, all at
/// once or on demand (GraphBuilderConfig::paths). `log` (optional) receives one line per stage, and
/// a line starting "warning: " for each sign that the memory is wrong (a full memory, and
/// graph_warnings). The stages build on AdjacencyList; the result is frozen into `Storage`
/// (CSRGraph by default, or any GraphStorage constructible from an AdjacencyList), the same graph
/// whatever the storage.
/// @throws std::invalid_argument for a bad configuration or an empty dataset.
template <MemoryGraphStorage Storage = CSRGraph, ReachabilityModel M>
requires std::constructible_from<Storage, const AdjacencyList&>
[[nodiscard]] BasicReachabilityGraph<Storage> build_graph(
    const M& model, const EpisodeDataset& data, const GraphBuilderConfig& config,
    const std::function<void(const std::string&)>& log = {}) {
  using Clock = SteadyClock;
  config.validate();
  GOFRESH_EXPECTS(!data.empty(), "build_graph: the dataset has no episodes");
  BasicReachabilityGraph<Storage> result;
  result.directed = config.directed;
  result.built_with = config;
  GraphBuildStats& stats = result.stats;
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };

  auto t0 = Clock::now();
  const auto emb = embed_states(model, data);
  stats.seconds_embed = seconds_since(t0);
  say(cat("embedded ", data.num_states(), " states in ", seconds_text(stats.seconds_embed)));

  t0 = Clock::now();
  auto sel = select_nodes(model, emb, config);
  const auto n = static_cast<Vertex>(sel.states.size());
  stats.states_scanned = sel.scanned;
  stats.nodes_replaced = sel.replaced;
  stats.seconds_nodes = seconds_since(t0);
  say(cat("selected ", n, " nodes from ", sel.scanned, " states (", sel.replaced,
          " replacements) in ", seconds_text(stats.seconds_nodes)));
  if (sel.replaced > 0)
    say(cat("warning: the memory was full (capacity ", config.capacity, ") at state ",
            sel.first_replacement, " of ", data.num_states(), ", and ", sel.replaced,
            " later novel states replaced random nodes: places seen early may have lost their "
            "nodes, and the scan costs more per state; raise the capacity or lower the "
            "threshold"));

  t0 = Clock::now();
  NearestNodes nn =
      nearest_nodes(model, emb, sel.embeddings, config.directed, config.nearest_candidates);
  stats.seconds_nearest = seconds_since(t0);
  say(cat("nearest nodes of ", data.num_states(), " states in ",
          seconds_text(stats.seconds_nearest)));

  if (config.trajectory_consistent) {
    t0 = Clock::now();
    const TrajectoryConsistency tc = make_trajectory_consistent(data, nn, sel.states);
    stats.states_reassigned = tc.states_reassigned;
    stats.seconds_nearest += seconds_since(t0);
    say(cat(tc.states_reassigned, " nearest nodes of ", tc.nodes_with_foreign_visits,
            " nodes moved to agree with their trajectories (", tc.passes, " passes) in ",
            seconds_text(seconds_since(t0))));
  }

  t0 = Clock::now();
  EdgeSet edges = build_edges(data, nn, n, config);
  stats.transitions_used = edges.transitions_used;
  stats.seconds_edges = seconds_since(t0);
  say(cat(edges.adjacency.num_edges(), " edges from ", edges.transitions_used, " transitions in ",
          seconds_text(stats.seconds_edges)));

  t0 = Clock::now();
  const Connection joined = connect_components(model, sel.embeddings, edges, config.directed,
                                               config.connect_candidates, config.connect_reversed);
  stats.components_before_connection = joined.components_before;
  stats.connecting_edges = joined.edges_added;
  stats.seconds_connect = seconds_since(t0);
  say(cat(joined.components_before, " strongly connected components joined with ",
          joined.edges_added, " edges",
          config.connect_reversed ? cat(" (", joined.edges_reversed, " reversing a transition)")
                                  : std::string(),
          " in ", seconds_text(stats.seconds_connect)));

  // Freeze: payloads, the storage, provenance in the storage's edge order.
  std::vector<MemoryNode> payload(static_cast<std::size_t>(n));
  for (Vertex v = 0; v < n; ++v) {
    auto& node = payload[static_cast<std::size_t>(v)];
    node.state = sel.states[static_cast<std::size_t>(v)];
    node.observation = data.observation(node.state);
    node.embedding = sel.embeddings.col(v).template cast<float>();
  }
  Storage frozen(edges.adjacency);
  GOFRESH_ASSERT(frozen.num_vertices() == n && frozen.num_edges() == edges.adjacency.num_edges());
  EdgeProvenance& prov = result.provenance;
  prov.offsets.assign(static_cast<std::size_t>(frozen.num_edges()) + 1, 0);
  prov.first_edge.assign(static_cast<std::size_t>(n) + 1, 0);
  prov.transitions.reserve(edges.records.size());
  const auto& records = edges.records;  // sorted by (from, to, transition)
  std::int64_t edge = 0;
  for (Vertex u = 0; u < n; ++u) {
    prov.first_edge[static_cast<std::size_t>(u)] = edge;
    // Heads in whatever order the storage lists them: each edge's records found by search.
    for (const auto head : frozen.out_edges(u)) {
      const auto v = static_cast<Vertex>(head);
      const auto [first, last] =
          std::equal_range(records.begin(), records.end(), EdgeRecord{u, v, 0},
                           [](const EdgeRecord& a, const EdgeRecord& b) {
                             return a.from != b.from ? a.from < b.from : a.to < b.to;
                           });
      for (auto it = first; it != last; ++it) prov.transitions.push_back(it->transition);
      prov.offsets[static_cast<std::size_t>(++edge)] =
          static_cast<std::int64_t>(prov.transitions.size());
    }
  }
  prov.first_edge[static_cast<std::size_t>(n)] = edge;
  edges = EdgeSet{};
  result.graph = Graph<MemoryNode, Storage>(std::move(payload), std::move(frozen));
  result.nn_out = std::move(nn.out);
  result.nn_in = std::move(nn.in);

  t0 = Clock::now();
  using Paths = ShortestPaths<typename BasicReachabilityGraph<Storage>::Hop>;
  if (config.paths == PathStorage::kAllPairs) {
    result.paths = Paths(result.graph.topology());
    stats.seconds_paths = seconds_since(t0);
    say(cat("all-pairs shortest paths over ", n, " nodes in ", seconds_text(stats.seconds_paths)));
  } else {
    result.paths = Paths::on_demand(result.graph.topology(), config.cached_targets);
    stats.seconds_paths = seconds_since(t0);
    say(cat("shortest paths over ", n, " nodes on demand (", config.cached_targets,
            " targets cached)"));
  }
  if (log)
    for (const std::string& w : graph_warnings(result)) say("warning: " + w);
  return result;
}

}  // namespace gofresh

/// @file
/// The GO-FRESH graph memory: nodes, edges with their dataset transitions, nearest nodes of
/// every dataset state, and all-pairs hop counts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/graph.hpp"
#include "gofresh/graph/shortest_paths.hpp"
#include "gofresh/io/npz.hpp"

namespace gofresh {

/// Payload of a memory node: the dataset state it was made from, its observation and its RNet
/// embedding.
struct MemoryNode {
  Index state = 0;
  Vector<float> observation;
  Vector<float> embedding;
};

/// For each edge (by CSRGraph edge index) the dataset transitions that created it, sorted.
/// Edges added to make the graph strongly connected have none.
struct EdgeProvenance {
  std::vector<std::int64_t> offsets{0};  ///< num_edges + 1 entries
  std::vector<std::int64_t> transitions;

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

/// The built memory graph (frozen).
///
/// d_g(s, g) = hops(NN_out(s), NN_in(g)): the graph distance from a dataset state s to a
/// dataset state g goes from the node reachable from s to the node from which g is reachable.
struct ReachabilityGraph {
  using Hop = std::uint16_t;

  Graph<MemoryNode, CSRGraph> graph;
  EdgeProvenance provenance;
  std::vector<Vertex> nn_out;  ///< per dataset state: argmax_n R(s -> n)
  std::vector<Vertex> nn_in;   ///< per dataset state: argmax_n R(n -> s)
  ShortestPaths<Hop> paths;
  bool directed = true;
  GraphBuildStats stats;

  [[nodiscard]] Vertex num_nodes() const noexcept { return graph.num_nodes(); }

  /// Graph distance (hops) from dataset state s to dataset state g.
  [[nodiscard]] Hop graph_distance(Index s, Index g) const {
    return paths.hops(nn_out[static_cast<std::size_t>(s)], nn_in[static_cast<std::size_t>(g)]);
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

/// Archive kind of a saved ReachabilityGraph.
inline constexpr std::string_view kReachabilityGraphKind = "gofresh.graph";
/// Format version of a saved ReachabilityGraph (2: with GraphBuildStats::states_reassigned).
inline constexpr std::uint32_t kReachabilityGraphVersion = 2;

/// Saves the whole graph (nodes, edges, provenance, nearest nodes, distances, stats) as one
/// versioned, checksummed file, written atomically, with the caller's `label` (see
/// write_archive; graph_label reads it back).
inline void save_graph(const std::filesystem::path& path, const ReachabilityGraph& g,
                       std::string_view label = {}) {
  ByteWriter out;
  out.write<std::uint8_t>(g.directed ? 1 : 0);
  const Vertex n = g.num_nodes();
  out.write<std::int64_t>(n);
  out.write_matrix(g.node_observations());
  out.write_matrix(g.node_embeddings());
  for (Vertex v = 0; v < n; ++v) out.write<std::int64_t>(g.graph.node(v).state);
  const auto& csr = g.graph.topology();
  auto write_vector = [&](const auto& v) {
    out.write<std::uint64_t>(v.size());
    out.write_array(v.data(), v.size());
  };
  write_vector(csr.offsets());
  write_vector(csr.targets());
  write_vector(g.provenance.offsets);
  write_vector(g.provenance.transitions);
  write_vector(g.nn_out);
  write_vector(g.nn_in);
  write_vector(g.paths.hop_table());
  write_vector(g.paths.next_table());
  const auto& s = g.stats;
  for (const Index v : {s.states_scanned, s.nodes_replaced, s.transitions_used, s.states_reassigned,
                        s.components_before_connection, s.connecting_edges})
    out.write<std::int64_t>(v);
  for (const double v : {s.seconds_embed, s.seconds_nodes, s.seconds_nearest, s.seconds_edges,
                         s.seconds_connect, s.seconds_paths})
    out.write(v);
  write_archive(path, kReachabilityGraphKind, kReachabilityGraphVersion, out, label);
}

/// The label a graph file was saved with.
/// @throws IoError for a damaged or foreign file.
[[nodiscard]] inline std::string graph_label(const std::filesystem::path& path) {
  return archive_label(path, kReachabilityGraphKind, kReachabilityGraphVersion);
}

/// Loads a graph written by save_graph, checking every size and index.
/// @throws IoError naming the file and the field at fault.
[[nodiscard]] inline ReachabilityGraph load_graph(const std::filesystem::path& path) {
  auto archive = read_archive(path, kReachabilityGraphKind, kReachabilityGraphVersion);
  ByteReader& in = archive.payload;
  ReachabilityGraph g;
  g.directed = in.read<std::uint8_t>("directed") != 0;
  const auto n = in.read<std::int64_t>("num_nodes");
  if (n < 0 || n >= ShortestPaths<ReachabilityGraph::Hop>::kUnreachable)
    in.fail("num_nodes", cat("implausible node count ", n));
  const Matrix<float> obs = in.read_matrix<float>("node_observations");
  const Matrix<float> emb = in.read_matrix<float>("node_embeddings");
  if (obs.cols() != n || emb.cols() != n) in.fail("nodes", "payload columns differ from num_nodes");
  std::vector<MemoryNode> nodes(static_cast<std::size_t>(n));
  for (std::size_t v = 0; v < nodes.size(); ++v) {
    nodes[v].state = in.read<std::int64_t>("node_states");
    nodes[v].observation = obs.col(static_cast<Index>(v));
    nodes[v].embedding = emb.col(static_cast<Index>(v));
  }
  auto read_vector = [&](auto& v, std::string_view field) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    const auto size = in.read<std::uint64_t>(field);
    if (size > in.remaining() / sizeof(T)) in.fail(field, cat(size, " entries run past the end"));
    v.resize(static_cast<std::size_t>(size));
    in.read_array(v.data(), v.size(), field);
  };
  std::vector<std::int64_t> offsets;
  std::vector<Vertex> targets;
  read_vector(offsets, "edge_offsets");
  read_vector(targets, "edge_targets");
  if (offsets.size() != static_cast<std::size_t>(n) + 1 || offsets.front() != 0 ||
      offsets.back() != static_cast<std::int64_t>(targets.size()))
    in.fail("edge_offsets", "inconsistent with the node and edge counts");
  std::vector<std::pair<Vertex, Vertex>> edges;
  edges.reserve(targets.size());
  for (Vertex u = 0; u < n; ++u) {
    const auto b = offsets[static_cast<std::size_t>(u)];
    const auto e = offsets[static_cast<std::size_t>(u) + 1];
    if (b > e) in.fail("edge_offsets", "not increasing");
    for (auto k = b; k < e; ++k) {
      const Vertex v = targets[static_cast<std::size_t>(k)];
      if (v < 0 || v >= n) in.fail("edge_targets", cat("vertex ", v, " out of range"));
      edges.emplace_back(u, v);
    }
  }
  CSRGraph csr(static_cast<Vertex>(n), edges);
  if (csr.num_edges() != static_cast<std::int64_t>(targets.size()))
    in.fail("edge_targets", "duplicate or unsorted edges");
  g.graph = Graph<MemoryNode, CSRGraph>(std::move(nodes), std::move(csr));
  read_vector(g.provenance.offsets, "provenance_offsets");
  read_vector(g.provenance.transitions, "provenance_transitions");
  if (g.provenance.offsets.size() != targets.size() + 1 || g.provenance.offsets.front() != 0 ||
      g.provenance.offsets.back() != static_cast<std::int64_t>(g.provenance.transitions.size()))
    in.fail("provenance_offsets", "inconsistent with the edge count");
  read_vector(g.nn_out, "nn_out");
  read_vector(g.nn_in, "nn_in");
  if (g.nn_out.size() != g.nn_in.size()) in.fail("nn_in", "length differs from nn_out");
  for (const auto* nn : {&g.nn_out, &g.nn_in})
    for (const Vertex v : *nn)
      if (v < 0 || v >= n) in.fail("nearest nodes", cat("vertex ", v, " out of range"));
  std::vector<ReachabilityGraph::Hop> hops;
  std::vector<Vertex> next;
  read_vector(hops, "hops");
  read_vector(next, "next_hops");
  if (hops.size() != static_cast<std::size_t>(n * n) || next.size() != hops.size())
    in.fail("hops", "table size differs from num_nodes squared");
  g.paths = ShortestPaths<ReachabilityGraph::Hop>::from_tables(static_cast<Vertex>(n),
                                                               std::move(hops), std::move(next));
  auto& s = g.stats;
  for (Index* v : {&s.states_scanned, &s.nodes_replaced, &s.transitions_used, &s.states_reassigned,
                   &s.components_before_connection, &s.connecting_edges})
    if (v != &s.states_reassigned || archive.version >= 2) *v = in.read<std::int64_t>("stats");
  for (double* v : {&s.seconds_embed, &s.seconds_nodes, &s.seconds_nearest, &s.seconds_edges,
                    &s.seconds_connect, &s.seconds_paths})
    *v = in.read<double>("stats");
  in.expect_end();
  return g;
}

/// Writes the graph for inspection with numpy: `node_obs` (n x obs_dim), `node_state` (n),
/// `edges` (m x 2, from -> to), `hops` (n x n, row = from, 65535 = unreachable), `nn_out` and
/// `nn_in` (one per dataset state).
inline void export_graph_npz(const std::filesystem::path& path, const ReachabilityGraph& g,
                             bool compress = true) {
  using io::NpyArray;
  io::Npz npz;
  const Vertex n = g.num_nodes();
  npz.set("node_obs", NpyArray::from_matrix(g.node_observations()));
  Eigen::Matrix<std::int64_t, 1, Eigen::Dynamic> states(n);
  for (Vertex v = 0; v < n; ++v) states(v) = g.graph.node(v).state;
  npz.set("node_state", NpyArray::from_matrix(states, true));
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic> edges(2, g.graph.num_edges());
  Index k = 0;
  for (Vertex u = 0; u < n; ++u)
    for (const Vertex v : g.graph.out_edges(u)) {
      edges(0, k) = u;
      edges(1, k++) = v;
    }
  npz.set("edges", NpyArray::from_matrix(edges));
  // The table is target-major, i.e. the column-major matrix M(from, to); from_matrix(X)
  // writes C-order rows from X's columns, so X = M^T gives rows indexed by `from`.
  Eigen::Map<const Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic>> hops(
      g.paths.hop_table().data(), n, n);
  npz.set("hops", NpyArray::from_matrix(hops.transpose()));
  auto vertices = [](const std::vector<Vertex>& v) {
    return NpyArray::from_matrix(Eigen::Map<const Eigen::Matrix<Vertex, 1, Eigen::Dynamic>>(
                                     v.data(), static_cast<Index>(v.size())),
                                 true);
  };
  npz.set("nn_out", vertices(g.nn_out));
  npz.set("nn_in", vertices(g.nn_in));
  io::write_npz(path, npz, compress);
}

}  // namespace gofresh

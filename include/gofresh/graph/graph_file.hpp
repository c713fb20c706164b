/// @file
/// The graph memory's files: save_graph / load_graph (one versioned, checksummed archive) and
/// export_graph_npz (for numpy).
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/io/npz.hpp"

namespace gofresh {

/// Archive kind of a saved ReachabilityGraph.
inline constexpr std::string_view kReachabilityGraphKind = "gofresh.graph";
/// Format version of a saved ReachabilityGraph (2: with GraphBuildStats::states_reassigned;
/// 3: with the builder's settings, `built_with`; 4: with the path storage, whose on-demand
/// paths are saved without a table and computed again on load; 5: with
/// GraphBuilderConfig::connect_candidates, which older files were built without, as 0; 6: with
/// GraphBuilderConfig::connect_reversed, false before). Older versions still load.
inline constexpr std::uint32_t kReachabilityGraphVersion = 6;

// save_graph and load_graph list GraphBuilderConfig's fields one by one (the format is fixed per
// version): a new field must be added to both, and to a new format version.
static_assert(field_count<GraphBuilderConfig>() == 13,
              "GraphBuilderConfig changed: save its new field in save_graph and load_graph");

/// Saves the whole graph (nodes, edges, provenance, nearest nodes, distances, stats) as one
/// versioned, checksummed file, written atomically, with the caller's `label` (see
/// write_archive; graph_label reads it back).
template <MemoryGraphStorage Storage>
void save_graph(const std::filesystem::path& path, const BasicReachabilityGraph<Storage>& g,
                std::string_view label = {}) {
  ByteWriter out;
  out.write<std::uint8_t>(g.directed ? 1 : 0);
  const Vertex n = g.num_nodes();
  out.write<std::int64_t>(n);
  out.write_matrix(g.node_observations());
  out.write_matrix(g.node_embeddings());
  for (Vertex v = 0; v < n; ++v) out.write<std::int64_t>(g.graph.node(v).state);
  auto write_vector = [&](const auto& v) {
    out.write<std::uint64_t>(v.size());
    out.write_array(v.data(), v.size());
  };
  // The topology as CSR offsets and targets, whatever the storage.
  std::vector<std::int64_t> offsets{0};
  std::vector<Vertex> targets;
  targets.reserve(static_cast<std::size_t>(g.graph.num_edges()));
  for (Vertex u = 0; u < n; ++u) {
    for (const Vertex v : g.graph.out_edges(u)) targets.push_back(v);
    offsets.push_back(static_cast<std::int64_t>(targets.size()));
  }
  write_vector(offsets);
  write_vector(targets);
  write_vector(g.provenance.offsets);
  write_vector(g.provenance.transitions);
  write_vector(g.nn_out);
  write_vector(g.nn_in);
  // The path storage, and the table where there is one (on-demand paths are computed again).
  const bool table = g.paths.storage() == PathStorage::kAllPairs;
  out.write<std::uint8_t>(static_cast<std::uint8_t>(g.paths.storage()));
  out.write<std::int64_t>(g.paths.cached_targets());
  if (table) {
    write_vector(g.paths.hop_table());
    write_vector(g.paths.next_table());
  }
  const auto& s = g.stats;
  for (const Index v : {s.states_scanned, s.nodes_replaced, s.transitions_used, s.states_reassigned,
                        s.components_before_connection, s.connecting_edges})
    out.write<std::int64_t>(v);
  for (const double v : {s.seconds_embed, s.seconds_nodes, s.seconds_nearest, s.seconds_edges,
                         s.seconds_connect, s.seconds_paths})
    out.write(v);
  out.write<std::uint8_t>(g.built_with ? 1 : 0);
  if (g.built_with) {
    const GraphBuilderConfig& c = *g.built_with;
    out.write<std::int64_t>(c.capacity);
    out.write<std::uint8_t>(static_cast<std::uint8_t>(c.overflow));
    out.write(c.node_ratio);
    out.write(c.edge_ratio);
    out.write(c.threshold);
    out.write<std::uint8_t>(c.directed ? 1 : 0);
    out.write<std::int64_t>(c.nearest_candidates);
    out.write<std::uint8_t>(c.trajectory_consistent ? 1 : 0);
    out.write<std::int64_t>(c.connect_candidates);
    out.write<std::uint8_t>(c.connect_reversed ? 1 : 0);
    out.write<std::uint64_t>(c.seed);
    out.write<std::uint8_t>(static_cast<std::uint8_t>(c.paths));
    out.write<std::int64_t>(c.cached_targets);
  }
  write_archive(path, kReachabilityGraphKind, kReachabilityGraphVersion, out, label);
}

/// The label a graph file was saved with.
/// @throws IoError for a damaged or foreign file.
[[nodiscard]] inline std::string graph_label(const std::filesystem::path& path) {
  return archive_label(path, kReachabilityGraphKind, kReachabilityGraphVersion);
}

/// Loads a graph written by save_graph, checking every size and index, into `Storage` (which
/// must be constructible from a CSRGraph).
/// @throws IoError naming the file and the field at fault.
template <MemoryGraphStorage Storage = CSRGraph>
requires std::constructible_from<Storage, const CSRGraph&>
[[nodiscard]] BasicReachabilityGraph<Storage> load_graph(const std::filesystem::path& path) {
  using Hop = typename BasicReachabilityGraph<Storage>::Hop;
  auto archive = read_archive(path, kReachabilityGraphKind, kReachabilityGraphVersion);
  ByteReader& in = archive.payload;
  BasicReachabilityGraph<Storage> g;
  g.directed = in.read<std::uint8_t>("directed") != 0;
  const auto n = in.read<std::int64_t>("num_nodes");
  if (n < 0 || n > std::numeric_limits<Vertex>::max())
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
    in.fail("edge_targets", "duplicate edges");
  if constexpr (std::same_as<Storage, CSRGraph>)
    g.graph = Graph<MemoryNode, CSRGraph>(std::move(nodes), std::move(csr));
  else
    g.graph = Graph<MemoryNode, Storage>(std::move(nodes), Storage(csr));
  EdgeProvenance saved;
  read_vector(saved.offsets, "provenance_offsets");
  read_vector(saved.transitions, "provenance_transitions");
  if (saved.offsets.size() != targets.size() + 1 || saved.offsets.front() != 0 ||
      saved.offsets.back() != static_cast<std::int64_t>(saved.transitions.size()) ||
      !std::is_sorted(saved.offsets.begin(), saved.offsets.end()))
    in.fail("provenance_offsets", "inconsistent with the edge count");
  // The file numbers edges in the saved storage's order of heads; number them in the loaded
  // storage's order (the same on CSRGraph, whose heads are sorted in both).
  EdgeProvenance& prov = g.provenance;
  prov.first_edge.assign(1, 0);
  prov.offsets.assign(1, 0);
  prov.transitions.reserve(saved.transitions.size());
  std::vector<std::pair<Vertex, std::int64_t>> row;  // (head, saved edge number), by head
  for (Vertex u = 0; u < n; ++u) {
    row.clear();
    for (auto k = offsets[static_cast<std::size_t>(u)];
         k < offsets[static_cast<std::size_t>(u) + 1]; ++k)
      row.emplace_back(targets[static_cast<std::size_t>(k)], k);
    std::sort(row.begin(), row.end());
    for (const auto head : g.graph.out_edges(u)) {
      const auto v = static_cast<Vertex>(head);
      const auto it = std::lower_bound(row.begin(), row.end(), std::pair{v, std::int64_t{-1}});
      if (it == row.end() || it->first != v)
        in.fail("edge_targets", cat("the storage has an edge ", u, " -> ", v, " the file lacks"));
      const auto behind = saved.of(it->second);
      prov.transitions.insert(prov.transitions.end(), behind.begin(), behind.end());
      prov.offsets.push_back(static_cast<std::int64_t>(prov.transitions.size()));
    }
    prov.first_edge.push_back(static_cast<std::int64_t>(prov.offsets.size()) - 1);
  }
  if (prov.offsets.size() != saved.offsets.size())
    in.fail("edge_targets", "the storage holds another number of edges than the file");
  read_vector(g.nn_out, "nn_out");
  read_vector(g.nn_in, "nn_in");
  if (g.nn_out.size() != g.nn_in.size()) in.fail("nn_in", "length differs from nn_out");
  for (const auto* nn : {&g.nn_out, &g.nn_in})
    for (const Vertex v : *nn)
      if (v < 0 || v >= n) in.fail("nearest nodes", cat("vertex ", v, " out of range"));
  // An enum stored as a byte, checked against its last value.
  auto read_enum = [&]<class Enum>(std::string_view field, Enum last) {
    const auto value = in.read<std::uint8_t>(field);
    if (value > static_cast<std::uint8_t>(last)) in.fail(field, cat("unknown value ", int{value}));
    return static_cast<Enum>(value);
  };
  const PathStorage storage = archive.version >= 4
                                  ? read_enum("path_storage", PathStorage::kOnDemand)
                                  : PathStorage::kAllPairs;
  const auto cached = archive.version >= 4 ? in.read<std::int64_t>("cached_targets") : 0;
  if (storage == PathStorage::kAllPairs) {
    if (n >= ShortestPaths<Hop>::kUnreachable)
      in.fail("num_nodes", cat(n, " nodes are too many for an all-pairs table"));
    std::vector<Hop> hops;
    std::vector<Vertex> next;
    read_vector(hops, "hops");
    read_vector(next, "next_hops");
    if (hops.size() != static_cast<std::size_t>(n * n) || next.size() != hops.size())
      in.fail("hops", "table size differs from num_nodes squared");
    for (const Vertex v : next)
      if (v < -1 || v >= n) in.fail("next_hops", cat("vertex ", v, " out of range"));
    g.paths =
        ShortestPaths<Hop>::from_tables(static_cast<Vertex>(n), std::move(hops), std::move(next));
  } else {
    if (cached < 1) in.fail("cached_targets", cat("must be >= 1, got ", cached));
    g.paths = ShortestPaths<Hop>::on_demand(g.graph.topology(), cached);
  }
  auto& s = g.stats;
  for (Index* v : {&s.states_scanned, &s.nodes_replaced, &s.transitions_used, &s.states_reassigned,
                   &s.components_before_connection, &s.connecting_edges})
    if (v != &s.states_reassigned || archive.version >= 2) *v = in.read<std::int64_t>("stats");
  for (double* v : {&s.seconds_embed, &s.seconds_nodes, &s.seconds_nearest, &s.seconds_edges,
                    &s.seconds_connect, &s.seconds_paths})
    *v = in.read<double>("stats");
  if (archive.version >= 3 && in.read<std::uint8_t>("built_with") != 0) {
    GraphBuilderConfig c;
    c.capacity = in.read<std::int64_t>("built_with.capacity");
    c.overflow = read_enum("built_with.overflow", NodeOverflow::kStop);
    c.node_ratio = in.read<double>("built_with.node_ratio");
    c.edge_ratio = in.read<double>("built_with.edge_ratio");
    c.threshold = in.read<double>("built_with.threshold");
    c.directed = in.read<std::uint8_t>("built_with.directed") != 0;
    c.nearest_candidates = in.read<std::int64_t>("built_with.nearest_candidates");
    c.trajectory_consistent = in.read<std::uint8_t>("built_with.trajectory_consistent") != 0;
    // Before version 5 every component was joined by the reference's rule.
    c.connect_candidates =
        archive.version >= 5 ? in.read<std::int64_t>("built_with.connect_candidates") : 0;
    c.connect_reversed =
        archive.version >= 6 && in.read<std::uint8_t>("built_with.connect_reversed") != 0;
    c.seed = in.read<std::uint64_t>("built_with.seed");
    if (archive.version >= 4) {
      c.paths = read_enum("built_with.paths", PathStorage::kOnDemand);
      c.cached_targets = in.read<std::int64_t>("built_with.cached_targets");
    }
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      in.fail("built_with", e.what());
    }
    if (c.directed != g.directed) in.fail("built_with.directed", "differs from the graph's");
    g.built_with = c;
  }
  in.expect_end();
  return g;
}

/// Writes the graph for inspection with numpy: `node_obs` (n x obs_dim), `node_state` (n),
/// `edges` (m x 2, from -> to), `hops` (n x n, row = from, 65535 = unreachable; only where the
/// paths are an all-pairs table), `nn_out` and `nn_in` (one per dataset state).
template <MemoryGraphStorage Storage>
void export_graph_npz(const std::filesystem::path& path, const BasicReachabilityGraph<Storage>& g,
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
  if (g.paths.storage() == PathStorage::kAllPairs) {
    Eigen::Map<const Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic>> hops(
        g.paths.hop_table().data(), n, n);
    npz.set("hops", NpyArray::from_matrix(hops.transpose()));
  }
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

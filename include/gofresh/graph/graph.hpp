/// @file
/// Graph<State, Storage>: node payloads over a pluggable topology.
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/adjacency_list.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"

namespace gofresh {

/// A directed graph whose vertex v carries a `State` payload; the topology lives in `Storage`
/// (AdjacencyList while building, CSRGraph once frozen, or any user GraphStorage).
template <class State, GraphStorage Storage = AdjacencyList>
class Graph {
 public:
  using state_type = State;
  using storage_type = Storage;
  using vertex_type = vertex_id_t<Storage>;

  Graph() = default;
  /// Adopts payloads and a topology with one vertex per payload.
  /// @throws std::invalid_argument if the counts differ.
  Graph(std::vector<State> nodes, Storage topology)
      : nodes_(std::move(nodes)), topology_(std::move(topology)) {
    GOFRESH_EXPECTS(
        static_cast<std::size_t>(topology_.num_vertices()) == nodes_.size(),
        cat("Graph: ", nodes_.size(), " payloads for ", topology_.num_vertices(), " vertices"));
  }

  /// Adds a node and returns its id.
  vertex_type add_node(State state) requires MutableGraphStorage<Storage> {
    nodes_.push_back(std::move(state));
    return topology_.add_vertex();
  }

  /// Adds u -> v; false if it existed (idempotent).
  bool add_edge(vertex_type u, vertex_type v) requires MutableGraphStorage<Storage> {
    return topology_.add_edge(u, v);
  }

  [[nodiscard]] vertex_type num_nodes() const noexcept { return topology_.num_vertices(); }
  [[nodiscard]] std::int64_t num_edges() const noexcept { return topology_.num_edges(); }
  /// The heads of u's edges, as the storage lists them (a span for the built-in storages).
  [[nodiscard]] decltype(auto) out_edges(vertex_type u) const { return topology_.out_edges(u); }
  [[nodiscard]] bool has_edge(vertex_type u, vertex_type v) const {
    return topology_.has_edge(u, v);
  }

  [[nodiscard]] const State& node(vertex_type v) const {
    return nodes_.at(static_cast<std::size_t>(v));
  }
  [[nodiscard]] State& node(vertex_type v) { return nodes_.at(static_cast<std::size_t>(v)); }
  [[nodiscard]] const std::vector<State>& nodes() const noexcept { return nodes_; }
  [[nodiscard]] const Storage& topology() const noexcept { return topology_; }

  /// The same graph over another storage (e.g. frozen into CSRGraph).
  template <GraphStorage Other>
  [[nodiscard]] Graph<State, Other> with_storage() const {
    return Graph<State, Other>(nodes_, Other(topology_));
  }

 private:
  std::vector<State> nodes_;
  Storage topology_;
};

}  // namespace gofresh

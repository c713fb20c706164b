/// @file
/// Mutable adjacency-list graph storage (the default).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/concepts.hpp"

namespace gofresh {

/// Out-neighbour lists kept sorted, so add_edge is idempotent and traversal ordered.
class AdjacencyList {
 public:
  AdjacencyList() = default;
  explicit AdjacencyList(Vertex n) : out_(static_cast<std::size_t>(n)) {
    GOFRESH_EXPECTS(n >= 0, cat("AdjacencyList: negative vertex count ", n));
  }

  [[nodiscard]] Vertex num_vertices() const noexcept { return static_cast<Vertex>(out_.size()); }
  [[nodiscard]] std::int64_t num_edges() const noexcept { return edges_; }

  Vertex add_vertex() {
    out_.emplace_back();
    return num_vertices() - 1;
  }

  /// Inserts u -> v; false if it was already there.
  /// @throws std::invalid_argument for an unknown vertex.
  bool add_edge(Vertex u, Vertex v) {
    check(u);
    check(v);
    auto& list = out_[static_cast<std::size_t>(u)];
    const auto it = std::lower_bound(list.begin(), list.end(), v);
    if (it != list.end() && *it == v) return false;
    list.insert(it, v);
    ++edges_;
    return true;
  }

  [[nodiscard]] std::span<const Vertex> out_edges(Vertex u) const {
    return out_[static_cast<std::size_t>(u)];
  }
  [[nodiscard]] bool has_edge(Vertex u, Vertex v) const {
    const auto& list = out_[static_cast<std::size_t>(u)];
    return std::binary_search(list.begin(), list.end(), v);
  }

 private:
  void check(Vertex u) const {
    GOFRESH_EXPECTS(u >= 0 && u < num_vertices(),
                    cat("AdjacencyList: vertex ", u, " out of range [0, ", num_vertices(), ")"));
  }

  std::vector<std::vector<Vertex>> out_;
  std::int64_t edges_ = 0;
};

static_assert(MutableGraphStorage<AdjacencyList>);

}  // namespace gofresh

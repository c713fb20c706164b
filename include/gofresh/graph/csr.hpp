/// @file
/// Frozen compressed-sparse-row graph storage: compact and fastest to traverse.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/concepts.hpp"

namespace gofresh {

/// CSR storage: the heads of u's out-edges are targets[offsets[u] .. offsets[u + 1]), sorted.
/// Each edge has a dense index (its position in that order), used to attach per-edge data.
class CSRGraph {
 public:
  CSRGraph() : offsets_{0} {}

  /// Freezes any GraphStorage.
  template <GraphStorage G>
  explicit CSRGraph(const G& g) {
    const Vertex n = g.num_vertices();
    offsets_.reserve(static_cast<std::size_t>(n) + 1);
    offsets_.push_back(0);
    targets_.reserve(static_cast<std::size_t>(g.num_edges()));
    for (Vertex u = 0; u < n; ++u) {
      const auto out = g.out_edges(u);
      targets_.insert(targets_.end(), out.begin(), out.end());
      offsets_.push_back(static_cast<std::int64_t>(targets_.size()));
    }
  }

  /// Builds from an edge list (duplicates merged).
  /// @throws std::invalid_argument for a vertex outside [0, n).
  CSRGraph(Vertex n, std::vector<std::pair<Vertex, Vertex>> edges) {
    GOFRESH_EXPECTS(n >= 0, cat("CSRGraph: negative vertex count ", n));
    for (const auto& [u, v] : edges)
      GOFRESH_EXPECTS(u >= 0 && u < n && v >= 0 && v < n,
                      cat("CSRGraph: edge ", u, " -> ", v, " outside [0, ", n, ")"));
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
    targets_.reserve(edges.size());
    for (const auto& [u, v] : edges) {
      ++offsets_[static_cast<std::size_t>(u) + 1];
      targets_.push_back(v);
    }
    for (std::size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
  }

  [[nodiscard]] Vertex num_vertices() const noexcept {
    return static_cast<Vertex>(offsets_.size() - 1);
  }
  [[nodiscard]] std::int64_t num_edges() const noexcept {
    return static_cast<std::int64_t>(targets_.size());
  }
  [[nodiscard]] std::span<const Vertex> out_edges(Vertex u) const {
    const auto b = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(u)]);
    const auto e = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(u) + 1]);
    return {targets_.data() + b, e - b};
  }
  [[nodiscard]] bool has_edge(Vertex u, Vertex v) const { return edge_index(u, v) >= 0; }

  /// Dense index of u -> v, or -1 if there is no such edge.
  [[nodiscard]] std::int64_t edge_index(Vertex u, Vertex v) const {
    const auto out = out_edges(u);
    const auto it = std::lower_bound(out.begin(), out.end(), v);
    if (it == out.end() || *it != v) return -1;
    return offsets_[static_cast<std::size_t>(u)] + (it - out.begin());
  }

  [[nodiscard]] const std::vector<std::int64_t>& offsets() const noexcept { return offsets_; }
  [[nodiscard]] const std::vector<Vertex>& targets() const noexcept { return targets_; }

  /// The graph with every edge reversed.
  [[nodiscard]] CSRGraph reversed() const {
    std::vector<std::pair<Vertex, Vertex>> edges;
    edges.reserve(targets_.size());
    for (Vertex u = 0; u < num_vertices(); ++u)
      for (const Vertex v : out_edges(u)) edges.emplace_back(v, u);
    return CSRGraph(num_vertices(), std::move(edges));
  }

 private:
  std::vector<std::int64_t> offsets_;
  std::vector<Vertex> targets_;
};

static_assert(GraphStorage<CSRGraph>);

}  // namespace gofresh

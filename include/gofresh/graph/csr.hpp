/// @file
/// Frozen compressed-sparse-row graph storage: compact and fastest to traverse.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/concepts.hpp"

namespace gofresh {

/// CSR storage: the heads of u's out-edges are targets[offsets[u] .. offsets[u + 1]), sorted.
/// Each edge has a dense index (its position in that order), used to attach per-edge data.
/// `Id` is the vertex id type (CSRGraph: the memory's 32-bit Vertex).
template <std::integral Id>
class BasicCSRGraph {
 public:
  using vertex_type = Id;

  BasicCSRGraph() : offsets_{0} {}

  /// Freezes any GraphStorage whose ids convert to Id; each vertex's heads are sorted, whatever
  /// order the storage lists them in.
  /// @throws std::invalid_argument for a head outside [0, num_vertices()).
  template <GraphStorage G>
  requires(!std::same_as<G, BasicCSRGraph>) explicit BasicCSRGraph(const G& g) {
    const auto n = static_cast<Id>(g.num_vertices());
    offsets_.reserve(static_cast<std::size_t>(n) + 1);
    offsets_.push_back(0);
    targets_.reserve(static_cast<std::size_t>(std::max<std::int64_t>(g.num_edges(), 0)));
    for (Id u = 0; u < n; ++u) {
      const std::size_t begin = targets_.size();
      for (const auto v : g.out_edges(static_cast<vertex_id_t<G>>(u))) {
        const auto head = static_cast<Id>(v);
        GOFRESH_EXPECTS(head >= 0 && head < n,
                        cat("CSRGraph: edge ", u, " -> ", head, " outside [0, ", n, ")"));
        targets_.push_back(head);
      }
      const auto row = targets_.begin() + static_cast<std::ptrdiff_t>(begin);
      if (!std::is_sorted(row, targets_.end())) std::sort(row, targets_.end());
      offsets_.push_back(static_cast<std::int64_t>(targets_.size()));
    }
  }

  /// Builds from an edge list (duplicates merged).
  /// @throws std::invalid_argument for a vertex outside [0, n).
  BasicCSRGraph(Id n, std::vector<std::pair<Id, Id>> edges) {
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

  [[nodiscard]] Id num_vertices() const noexcept { return static_cast<Id>(offsets_.size() - 1); }
  [[nodiscard]] std::int64_t num_edges() const noexcept {
    return static_cast<std::int64_t>(targets_.size());
  }
  [[nodiscard]] std::span<const Id> out_edges(Id u) const {
    const auto b = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(u)]);
    const auto e = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(u) + 1]);
    return {targets_.data() + b, e - b};
  }
  [[nodiscard]] bool has_edge(Id u, Id v) const { return edge_index(u, v) >= 0; }

  /// Dense index of u -> v, or -1 if there is no such edge.
  [[nodiscard]] std::int64_t edge_index(Id u, Id v) const {
    const auto out = out_edges(u);
    const auto it = std::lower_bound(out.begin(), out.end(), v);
    if (it == out.end() || *it != v) return -1;
    return offsets_[static_cast<std::size_t>(u)] + (it - out.begin());
  }

  [[nodiscard]] const std::vector<std::int64_t>& offsets() const noexcept { return offsets_; }
  [[nodiscard]] const std::vector<Id>& targets() const noexcept { return targets_; }

  /// The graph with every edge reversed (a counting sort: O(V + E), heads sorted).
  [[nodiscard]] BasicCSRGraph reversed() const {
    BasicCSRGraph r;
    const auto n = static_cast<std::size_t>(num_vertices());
    r.offsets_.assign(n + 1, 0);
    for (const Id v : targets_) ++r.offsets_[static_cast<std::size_t>(v) + 1];
    for (std::size_t i = 1; i <= n; ++i) r.offsets_[i] += r.offsets_[i - 1];
    r.targets_.resize(targets_.size());
    std::vector<std::int64_t> fill(r.offsets_.begin(), r.offsets_.end() - 1);
    // Tails in increasing order, so each reversed row comes out sorted.
    for (std::size_t u = 0; u < n; ++u)
      for (const Id v : out_edges(static_cast<Id>(u)))
        r.targets_[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] =
            static_cast<Id>(u);
    return r;
  }

 private:
  std::vector<std::int64_t> offsets_;
  std::vector<Id> targets_;
};

/// CSR storage with the memory's 32-bit ids.
using CSRGraph = BasicCSRGraph<Vertex>;

static_assert(GraphStorage<CSRGraph>);
static_assert(GraphStorage<BasicCSRGraph<std::int64_t>>);

}  // namespace gofresh

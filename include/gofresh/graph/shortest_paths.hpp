/// @file
/// All-pairs shortest paths on an unweighted directed graph: one BFS per target, in parallel.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"

namespace gofresh {

/// Hop counts and next hops between every ordered pair of vertices.
///
/// `Hop` is the stored distance type: std::uint16_t (the default, half the memory) holds graphs
/// of up to 65,534 vertices; use std::uint32_t beyond. The largest value means "unreachable".
/// Computed with one breadth-first search per target on the reversed graph, which yields for
/// every source both its distance to the target and its first step toward it, so path(a, b)
/// costs O(path length). Ties between equally short paths go to the smallest next vertex.
template <class Hop = std::uint16_t>
class ShortestPaths {
 public:
  static constexpr Hop kUnreachable = std::numeric_limits<Hop>::max();

  ShortestPaths() = default;

  /// @throws std::invalid_argument if the graph has too many vertices for Hop.
  template <GraphStorage G>
  explicit ShortestPaths(const G& g) : n_(g.num_vertices()) {
    GOFRESH_EXPECTS(
        static_cast<std::uint64_t>(n_) < kUnreachable,
        cat("ShortestPaths: ", n_, " vertices do not fit this hop type; use a wider one"));
    const CSRGraph reverse = CSRGraph(g).reversed();
    const auto n = static_cast<std::size_t>(n_);
    hops_.assign(n * n, kUnreachable);
    next_.assign(n * n, -1);
    parallel_for(n_, [&](Index target) {
      Hop* hops = hops_.data() + static_cast<std::size_t>(target) * n;
      Vertex* next = next_.data() + static_cast<std::size_t>(target) * n;
      std::vector<Vertex> queue;
      queue.reserve(n);
      queue.push_back(static_cast<Vertex>(target));
      hops[target] = 0;
      next[target] = static_cast<Vertex>(target);
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const Vertex v = queue[q];
        // Sources u with an edge u -> v, visited in increasing order: u's first step is v.
        for (const Vertex u : reverse.out_edges(v)) {
          if (hops[u] != kUnreachable) continue;
          hops[u] = static_cast<Hop>(hops[v] + 1);
          next[u] = v;
          queue.push_back(u);
        }
      }
    });
  }

  [[nodiscard]] Vertex num_vertices() const noexcept { return n_; }

  /// Number of edges on a shortest path a -> b, or kUnreachable.
  [[nodiscard]] Hop hops(Vertex a, Vertex b) const noexcept { return hops_[at(a, b)]; }

  /// The vertex after a on a shortest path a -> b (b itself if a == b), or -1 if unreachable.
  [[nodiscard]] Vertex next_hop(Vertex a, Vertex b) const noexcept { return next_[at(a, b)]; }

  [[nodiscard]] bool reachable(Vertex a, Vertex b) const noexcept {
    return hops(a, b) != kUnreachable;
  }

  /// Vertices of a shortest path [a, ..., b], both ends included; [a] if a == b; empty if b is
  /// unreachable from a.
  [[nodiscard]] std::vector<Vertex> path(Vertex a, Vertex b) const {
    std::vector<Vertex> p;
    if (!reachable(a, b)) return p;
    p.reserve(static_cast<std::size_t>(hops(a, b)) + 1);
    p.push_back(a);
    while (a != b) {
      a = next_hop(a, b);
      p.push_back(a);
    }
    return p;
  }

  /// Raw tables, target-major: entry target * n + source.
  [[nodiscard]] const std::vector<Hop>& hop_table() const noexcept { return hops_; }
  [[nodiscard]] const std::vector<Vertex>& next_table() const noexcept { return next_; }

  /// Restores tables written from hop_table() / next_table().
  /// @throws std::invalid_argument on a size mismatch.
  static ShortestPaths from_tables(Vertex n, std::vector<Hop> hops, std::vector<Vertex> next) {
    const auto nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    GOFRESH_EXPECTS(hops.size() == nn && next.size() == nn,
                    cat("ShortestPaths::from_tables: tables of ", hops.size(), " and ", next.size(),
                        " entries for ", n, " vertices"));
    ShortestPaths s;
    s.n_ = n;
    s.hops_ = std::move(hops);
    s.next_ = std::move(next);
    return s;
  }

 private:
  [[nodiscard]] std::size_t at(Vertex a, Vertex b) const noexcept {
    return static_cast<std::size_t>(b) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(a);
  }

  Vertex n_ = 0;
  std::vector<Hop> hops_;  // target-major
  std::vector<Vertex> next_;
};

/// Floyd–Warshall hop counts (O(V^3)), the reference's method; kept as a baseline for tests and
/// benchmarks. Returns a row-major n x n table with `unreachable` for missing paths.
template <GraphStorage G>
[[nodiscard]] std::vector<std::uint32_t> floyd_warshall_hops(const G& g,
                                                             std::uint32_t unreachable = 1u << 30) {
  const auto n = static_cast<std::size_t>(g.num_vertices());
  std::vector<std::uint32_t> d(n * n, unreachable);
  for (std::size_t i = 0; i < n; ++i) {
    d[i * n + i] = 0;
    for (const Vertex j : g.out_edges(static_cast<Vertex>(i)))
      if (static_cast<std::size_t>(j) != i) d[i * n + static_cast<std::size_t>(j)] = 1;
  }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t dik = d[i * n + k];
      if (dik == unreachable) continue;
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint32_t through = dik + d[k * n + j];
        if (through < d[i * n + j]) d[i * n + j] = through;
      }
    }
  return d;
}

}  // namespace gofresh

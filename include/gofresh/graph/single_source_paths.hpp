/// @file
/// Shortest paths from one source or to one target, on any GraphStorage: breadth-first for hop
/// counts, Dijkstra for non-negative edge weights. O(V + E) (O(E log V) weighted) time and
/// O(V) memory per call, where the all-pairs table of ShortestPaths holds V^2 entries.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"

namespace gofresh {

/// Which way a PathTree's paths run: from its root to every vertex, or from every vertex to it.
enum class PathDirection : std::uint8_t { kFromRoot, kToRoot };

/// The shortest paths between one root and every vertex, with distances of type `Dist`
/// (std::uint32_t hop counts, or double weighted lengths).
///
/// kFromRoot: `distance[v]` = d(root -> v) and `step[v]` is the vertex before v on a shortest
/// path from the root. kToRoot: `distance[v]` = d(v -> root) and `step[v]` is the vertex after
/// v on a shortest path to the root. Neither depends on the order in which a storage lists its
/// heads: of several equally short paths, paths_from and the weighted searches take the
/// smallest `step`; paths_to and paths_to_reversed search a CSR of the in-edges, sorted, and
/// take the step their breadth-first search meets first (as ShortestPaths does).
template <std::integral Id, class Dist = std::uint32_t>
struct PathTree {
  static constexpr Dist kUnreachable = std::numeric_limits<Dist>::has_infinity
                                           ? std::numeric_limits<Dist>::infinity()
                                           : std::numeric_limits<Dist>::max();
  Id root = 0;
  PathDirection direction = PathDirection::kFromRoot;
  std::vector<Dist> distance;  ///< kUnreachable where no path exists
  std::vector<Id> step;        ///< -1 where no path exists; the root's is the root

  [[nodiscard]] bool reachable(Id v) const {
    return distance[static_cast<std::size_t>(v)] != kUnreachable;
  }

  /// The vertices of a shortest path between the root and v in the tree's direction, both
  /// ends included ([root, ..., v] or [v, ..., root]); empty if there is none.
  [[nodiscard]] std::vector<Id> path(Id v) const {
    std::vector<Id> p;
    if (!reachable(v)) return p;
    for (Id x = v;; x = step[static_cast<std::size_t>(x)]) {
      p.push_back(x);
      if (x == root) break;
    }
    if (direction == PathDirection::kFromRoot) std::reverse(p.begin(), p.end());
    return p;
  }
};

namespace detail {

// Breadth-first search over `heads_of` (out-edges from the root, or in-edges to it), written
// into `distance` (the largest Dist where there is no path) and `step`: the first time a vertex
// is met fixes its distance and step; with kSmallestStep, later meetings at the same distance
// keep the smallest step (for heads in a storage's own order; on a sorted CSR the first meeting
// is already independent of any storage, and the check costs time).
// @throws std::overflow_error for a distance that Dist cannot hold.
template <std::integral Id, bool kSmallestStep, class Dist, class Heads>
void breadth_first_into(Id root, Heads&& heads_of, std::span<Dist> distance, std::span<Id> step) {
  constexpr Dist kNone = std::numeric_limits<Dist>::max();
  std::fill(distance.begin(), distance.end(), kNone);
  std::fill(step.begin(), step.end(), Id{-1});
  std::vector<Id> queue;
  queue.reserve(distance.size());
  queue.push_back(root);
  distance[static_cast<std::size_t>(root)] = 0;
  step[static_cast<std::size_t>(root)] = root;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const Id v = queue[q];
    const auto d = static_cast<std::uint64_t>(distance[static_cast<std::size_t>(v)]) + 1;
    for (const auto head : heads_of(v)) {
      const auto u = static_cast<std::size_t>(static_cast<Id>(head));
      if (distance[u] == kNone) {
        if (d >= kNone)
          throw std::overflow_error(cat("shortest paths: a path of ", d, " hops to or from vertex ",
                                        root, " does not fit this hop type; use a wider one"));
        distance[u] = static_cast<Dist>(d);
        step[u] = v;
        queue.push_back(static_cast<Id>(head));
      } else if constexpr (kSmallestStep) {
        if (distance[u] == d && v < step[u]) step[u] = v;
      }
    }
  }
}

template <std::integral Id, bool kSmallestStep, class Heads>
[[nodiscard]] PathTree<Id> breadth_first(Id n, Id root, PathDirection direction, Heads&& heads_of) {
  GOFRESH_EXPECTS(root >= 0 && root < n,
                  cat("shortest paths: vertex ", root, " outside [0, ", n, ")"));
  PathTree<Id> t;
  t.root = root;
  t.direction = direction;
  t.distance.resize(static_cast<std::size_t>(n));
  t.step.resize(static_cast<std::size_t>(n));
  breadth_first_into<Id, kSmallestStep>(root, heads_of, std::span(t.distance), std::span(t.step));
  return t;
}

template <std::integral Id, class Heads, class Weight>
[[nodiscard]] PathTree<Id, double> dijkstra(Id n, Id root, PathDirection direction,
                                            Heads&& heads_of, Weight&& weight) {
  GOFRESH_EXPECTS(root >= 0 && root < n,
                  cat("shortest paths: vertex ", root, " outside [0, ", n, ")"));
  using Tree = PathTree<Id, double>;
  Tree t;
  t.root = root;
  t.direction = direction;
  t.distance.assign(static_cast<std::size_t>(n), Tree::kUnreachable);
  t.step.assign(static_cast<std::size_t>(n), Id{-1});
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  using Entry = std::pair<double, Id>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  t.distance[static_cast<std::size_t>(root)] = 0;
  t.step[static_cast<std::size_t>(root)] = root;
  open.emplace(0.0, root);
  while (!open.empty()) {
    const auto [dv, v] = open.top();
    open.pop();
    if (done[static_cast<std::size_t>(v)]) continue;
    done[static_cast<std::size_t>(v)] = 1;
    for (const auto head : heads_of(v)) {
      const auto u = static_cast<Id>(head);
      // The edge is u -> v when the paths run to the root, v -> u when they run from it.
      const double w = direction == PathDirection::kToRoot ? static_cast<double>(weight(u, v))
                                                           : static_cast<double>(weight(v, u));
      GOFRESH_EXPECTS(
          std::isfinite(w) && w >= 0,
          cat("shortest paths: the weight of edge ", direction == PathDirection::kToRoot ? u : v,
              " -> ", direction == PathDirection::kToRoot ? v : u, " is ", w,
              "; weights must be finite and >= 0"));
      const double du = dv + w;
      auto& best = t.distance[static_cast<std::size_t>(u)];
      auto& step = t.step[static_cast<std::size_t>(u)];
      if (du < best) {
        best = du;
        step = v;
        open.emplace(du, u);
      } else if (du == best && v < step && !done[static_cast<std::size_t>(u)]) {
        step = v;
      }
    }
  }
  return t;
}

}  // namespace detail

/// Hop counts and a shortest path from `source` to every vertex, by breadth-first search.
/// @throws std::invalid_argument if source is not a vertex.
template <GraphStorage G>
[[nodiscard]] PathTree<vertex_id_t<G>> paths_from(const G& g, vertex_id_t<G> source) {
  using Id = vertex_id_t<G>;
  return detail::breadth_first<Id, true>(static_cast<Id>(g.num_vertices()), source,
                                         PathDirection::kFromRoot,
                                         [&](Id v) -> decltype(auto) { return g.out_edges(v); });
}

/// Hop counts and a shortest path from every vertex to `target`, by breadth-first search on
/// `reverse`, the graph with its edges reversed (BasicCSRGraph::reversed; build it once for
/// many targets).
/// @throws std::invalid_argument if target is not a vertex.
template <std::integral Id>
[[nodiscard]] PathTree<Id> paths_to_reversed(const BasicCSRGraph<Id>& reverse, Id target) {
  return detail::breadth_first<Id, false>(reverse.num_vertices(), target, PathDirection::kToRoot,
                                          [&](Id v) { return reverse.out_edges(v); });
}

/// Hop counts and a shortest path from every vertex to `target`. Builds the reversed graph
/// (O(V + E)); use paths_to_reversed to share one between targets.
/// @throws std::invalid_argument if target is not a vertex.
template <GraphStorage G>
[[nodiscard]] PathTree<vertex_id_t<G>> paths_to(const G& g, vertex_id_t<G> target) {
  using Id = vertex_id_t<G>;
  return paths_to_reversed(BasicCSRGraph<Id>(g).reversed(), target);
}

/// Weighted shortest paths from `source` (Dijkstra): `weight(u, v)` is the length of edge
/// u -> v, finite and non-negative.
/// @throws std::invalid_argument for a bad source or a negative or non-finite weight.
template <GraphStorage G, class Weight>
requires std::invocable<Weight&, vertex_id_t<G>, vertex_id_t<G>>
[[nodiscard]] PathTree<vertex_id_t<G>, double> weighted_paths_from(const G& g,
                                                                   vertex_id_t<G> source,
                                                                   Weight&& weight) {
  using Id = vertex_id_t<G>;
  return detail::dijkstra<Id>(
      static_cast<Id>(g.num_vertices()), source, PathDirection::kFromRoot,
      [&](Id v) -> decltype(auto) { return g.out_edges(v); }, weight);
}

/// Weighted shortest paths from every vertex to `target` (Dijkstra on the reversed graph):
/// `weight(u, v)` is the length of edge u -> v, finite and non-negative.
/// @throws std::invalid_argument for a bad target or a negative or non-finite weight.
template <GraphStorage G, class Weight>
requires std::invocable<Weight&, vertex_id_t<G>, vertex_id_t<G>>
[[nodiscard]] PathTree<vertex_id_t<G>, double> weighted_paths_to(const G& g, vertex_id_t<G> target,
                                                                 Weight&& weight) {
  using Id = vertex_id_t<G>;
  const BasicCSRGraph<Id> reverse = BasicCSRGraph<Id>(g).reversed();
  return detail::dijkstra<Id>(
      reverse.num_vertices(), target, PathDirection::kToRoot,
      [&](Id v) { return reverse.out_edges(v); }, weight);
}

}  // namespace gofresh

/// @file
/// How well a graph memory follows the world: hop counts against a user's oracle distance.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/shortest_paths.hpp"

namespace gofresh {

/// Settings of graph_quality.
struct GraphQualityConfig {
  /// An edge whose endpoints are farther apart than this (in oracle units) counts as a far
  /// edge: one transition cannot join them.
  double far_distance = 0;
  /// Node pairs used for the rank correlation: every ordered pair when there are at most this
  /// many, otherwise this many drawn uniformly (with `seed`).
  Index max_pairs = 2'000'000;
  std::uint64_t seed = 0;

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    GOFRESH_EXPECTS(
        std::isfinite(far_distance) && far_distance >= 0,
        cat("GraphQualityConfig: far_distance must be finite and >= 0, got ", far_distance));
    GOFRESH_EXPECTS(max_pairs >= 2,
                    cat("GraphQualityConfig: max_pairs must be >= 2, got ", max_pairs));
  }
};

/// What graph_quality measures.
struct GraphQuality {
  Index nodes = 0;
  Index pairs = 0;               ///< ordered node pairs (a != b, b reachable) in the correlation
  double rank_correlation = 0;   ///< Spearman's rho of hops(a, b) against oracle(a, b)
  std::int64_t edges = 0;        ///< edges (pairs one hop apart)
  std::int64_t far_edges = 0;    ///< edges whose endpoints are farther than far_distance
  double far_edge_share = 0;     ///< far_edges / edges (0 without edges)
  double max_edge_distance = 0;  ///< the largest oracle distance an edge spans
};

namespace detail {

// Ranks 1..n of `v` with ties given their average rank (Spearman's convention).
inline std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return v[a] != v[b] ? v[a] < v[b] : a < b; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && v[order[j]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k) rank[order[k]] = r;
    i = j;
  }
  return rank;
}

}  // namespace detail

/// Spearman's rank correlation of two equally long samples (ties get average ranks); 0 when
/// either sample is constant.
/// @throws std::invalid_argument if the sizes differ or there are fewer than 2 values.
[[nodiscard]] inline double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  GOFRESH_EXPECTS(x.size() == y.size(),
                  cat("spearman: samples of ", x.size(), " and ", y.size(), " values"));
  GOFRESH_EXPECTS(x.size() >= 2, cat("spearman: needs 2 values or more, got ", x.size()));
  const auto rx = detail::average_ranks(x);
  const auto ry = detail::average_ranks(y);
  const double mean = 0.5 * static_cast<double>(x.size() + 1);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = rx[i] - mean, dy = ry[i] - mean;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

/// Measures a graph memory against an oracle distance: Spearman's rank correlation of hop
/// counts with `oracle(a, b)` over node pairs, and the edges that span more than
/// `config.far_distance`. A graph that follows the world has a correlation near 1 and no far
/// edge; a shortcut through a wall shows as a far edge and lowers the correlation.
///
/// `node_states` holds one column per node in whatever space the oracle reads (positions,
/// simulator states...); `oracle(node_states.col(a), node_states.col(b))` returns a distance.
/// Edges are the pairs one hop apart. Deterministic for a given seed, on any thread count; the
/// oracle is called from several threads at once.
/// @throws std::invalid_argument if the sizes disagree or the oracle returns a non-finite value.
template <class Hop, class S, class Oracle>
[[nodiscard]] GraphQuality graph_quality(const ShortestPaths<Hop>& paths,
                                         const Matrix<S>& node_states, Oracle&& oracle,
                                         const GraphQualityConfig& config = {}) {
  config.validate();
  const Vertex n = paths.num_vertices();
  GOFRESH_EXPECTS(node_states.cols() == n,
                  cat("graph_quality: ", node_states.cols(), " node states for ", n, " nodes"));
  GraphQuality q;
  q.nodes = n;
  const auto all_pairs = static_cast<Index>(n) * (n - 1);
  if (all_pairs < 1) return q;
  // The pairs: all ordered pairs, or a fixed-seed sample of them.
  const bool sample = all_pairs > config.max_pairs;
  const Index num = sample ? config.max_pairs : all_pairs;
  auto pair_at = [&](Index k, Rng& rng) -> std::pair<Vertex, Vertex> {
    if (!sample) {
      const auto a = static_cast<Vertex>(k / (n - 1));
      auto b = static_cast<Vertex>(k % (n - 1));
      return {a, b >= a ? b + 1 : b};
    }
    const auto a = static_cast<Vertex>(uniform_int(rng, 0, n - 1));
    auto b = static_cast<Vertex>(uniform_int(rng, 0, n - 2));
    return {a, b >= a ? b + 1 : b};
  };
  std::vector<std::pair<Vertex, Vertex>> pairs(static_cast<std::size_t>(num));
  constexpr Index kChunk = 1 << 14;
  const Rng base(config.seed);
  parallel_for_chunks(num, kChunk, [&](Index c, Index b, Index e) {
    Rng rng = base.split(static_cast<std::uint64_t>(c));
    for (Index k = b; k < e; ++k) pairs[static_cast<std::size_t>(k)] = pair_at(k, rng);
  });
  // Paths on demand answer the pairs grouped by target, one column each; the results go to the
  // pairs' own places, so they are the same in either storage.
  std::vector<Index> order(pairs.size());
  std::iota(order.begin(), order.end(), Index{0});
  if (paths.storage() == PathStorage::kOnDemand)
    std::stable_sort(order.begin(), order.end(), [&](Index x, Index y) {
      return pairs[static_cast<std::size_t>(x)].second < pairs[static_cast<std::size_t>(y)].second;
    });
  std::vector<double> hops(static_cast<std::size_t>(num)), dist(hops.size());
  std::vector<char> keep(hops.size(), 0);
  parallel_for_chunks(num, kChunk, [&](Index, Index b, Index e) {
    for (Index j = b; j < e; ++j) {
      const auto i = static_cast<std::size_t>(order[static_cast<std::size_t>(j)]);
      const auto [u, v] = pairs[i];
      const auto h = paths.hops(u, v);
      if (h == ShortestPaths<Hop>::kUnreachable) continue;
      const double d = static_cast<double>(oracle(node_states.col(u), node_states.col(v)));
      GOFRESH_EXPECTS(std::isfinite(d), cat("graph_quality: the oracle distance of nodes ", u,
                                            " and ", v, " is ", d));
      hops[i] = static_cast<double>(h);
      dist[i] = d;
      keep[i] = 1;
    }
  });
  std::size_t m = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) {
      hops[m] = hops[i];
      dist[m++] = dist[i];
    }
  hops.resize(m);
  dist.resize(m);
  q.pairs = static_cast<Index>(m);
  if (m >= 2) q.rank_correlation = spearman(hops, dist);
  // Edges: every pair one hop apart (all of them, sampled or not), by head, so that paths on
  // demand compute each head's column once.
  std::vector<std::int64_t> edges(static_cast<std::size_t>(n), 0), far(edges.size(), 0);
  std::vector<double> longest(edges.size(), 0);
  parallel_for(n, [&](Index b) {
    const auto v = static_cast<Vertex>(b);
    const auto i = static_cast<std::size_t>(b);
    const auto to_v = paths.column(v);
    for (Vertex u = 0; u < n; ++u) {
      if (v == u || to_v->hops[static_cast<std::size_t>(u)] != 1) continue;
      ++edges[i];
      const double d = static_cast<double>(oracle(node_states.col(u), node_states.col(v)));
      longest[i] = std::max(longest[i], d);
      if (d > config.far_distance) ++far[i];
    }
  });
  for (std::size_t i = 0; i < edges.size(); ++i) {
    q.edges += edges[i];
    q.far_edges += far[i];
    q.max_edge_distance = std::max(q.max_edge_distance, longest[i]);
  }
  q.far_edge_share =
      q.edges > 0 ? static_cast<double>(q.far_edges) / static_cast<double>(q.edges) : 0.0;
  return q;
}

}  // namespace gofresh

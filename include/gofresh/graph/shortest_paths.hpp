/// @file
/// Shortest paths between every pair of vertices of an unweighted directed graph: an all-pairs
/// table (one BFS per target, in parallel), or columns computed on demand and kept in a
/// bounded cache, for memories too large for a table.
#pragma once

#include <cstdint>
#include <limits>
#include <list>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/path_storage.hpp"
#include "gofresh/graph/single_source_paths.hpp"

namespace gofresh {

/// Every source's hop count to one target and its first step toward it.
template <class Hop>
struct PathColumn {
  std::vector<Hop> hops;     ///< by source; the largest Hop where the target is unreachable
  std::vector<Vertex> next;  ///< by source; -1 where the target is unreachable
};

/// Hop counts and next hops between every ordered pair of vertices, from a table or on demand
/// (PathStorage); the answers are the same either way.
///
/// `Hop` is the stored distance type: std::uint16_t (the default, half the memory) holds paths
/// of up to 65,534 hops; use std::uint32_t beyond. The largest value means "unreachable". Of
/// several equally short paths, next_hop takes the one the breadth-first search toward the
/// target meets first, visiting each vertex's in-neighbours in increasing order (as
/// paths_to_reversed does), so the answers depend neither on the order in which the storage
/// lists its heads nor on the thread count. path(a, b) costs O(path length). All queries are
/// const and may run from several threads at once.
template <class Hop = std::uint16_t>
class ShortestPaths {
 public:
  static constexpr Hop kUnreachable = std::numeric_limits<Hop>::max();
  /// The default number of targets an on-demand ShortestPaths keeps.
  static constexpr Index kDefaultCachedTargets = 64;

  ShortestPaths() = default;

  /// The all-pairs table of `g`.
  /// @throws std::invalid_argument if the graph has too many vertices for Hop.
  template <MemoryGraphStorage G>
  explicit ShortestPaths(const G& g) : n_(g.num_vertices()) {
    GOFRESH_EXPECTS(static_cast<std::uint64_t>(n_) < kUnreachable,
                    cat("ShortestPaths: ", n_,
                        " vertices do not fit this hop type in an all-pairs table; use "
                        "a wider one, or PathStorage::kOnDemand"));
    const CSRGraph reverse = CSRGraph(g).reversed();
    const auto n = static_cast<std::size_t>(n_);
    hops_.resize(n * n);
    next_.resize(n * n);
    parallel_for(n_, [&](Index target) {
      const auto column = static_cast<std::size_t>(target) * n;
      fill_column(reverse, static_cast<Vertex>(target), hops_.data() + column,
                  next_.data() + column);
    });
  }

  /// Answers for `g` computed on demand, keeping the columns of the `cached_targets` targets
  /// asked for most recently. Holds a reversed copy of g's topology (O(V + E)).
  /// @throws std::invalid_argument if cached_targets < 1.
  template <MemoryGraphStorage G>
  [[nodiscard]] static ShortestPaths on_demand(const G& g,
                                               Index cached_targets = kDefaultCachedTargets) {
    GOFRESH_EXPECTS(cached_targets >= 1, cat("ShortestPaths::on_demand: cached_targets must be "
                                             ">= 1, got ",
                                             cached_targets));
    ShortestPaths s;
    s.n_ = g.num_vertices();
    s.reverse_ = std::make_shared<const CSRGraph>(CSRGraph(g).reversed());
    s.cache_ = std::make_unique<Cache>(cached_targets);
    return s;
  }

  ShortestPaths(const ShortestPaths& o)
      : n_(o.n_),
        hops_(o.hops_),
        next_(o.next_),
        reverse_(o.reverse_),
        cache_(o.cache_ ? std::make_unique<Cache>(o.cache_->capacity) : nullptr) {}
  ShortestPaths& operator=(const ShortestPaths& o) {
    if (this != &o) *this = ShortestPaths(o);
    return *this;
  }
  ShortestPaths(ShortestPaths&&) noexcept = default;
  ShortestPaths& operator=(ShortestPaths&&) noexcept = default;
  ~ShortestPaths() = default;

  [[nodiscard]] Vertex num_vertices() const noexcept { return n_; }
  [[nodiscard]] PathStorage storage() const noexcept {
    return reverse_ ? PathStorage::kOnDemand : PathStorage::kAllPairs;
  }
  /// The number of targets an on-demand ShortestPaths keeps (0 for a table).
  [[nodiscard]] Index cached_targets() const noexcept { return cache_ ? cache_->capacity : 0; }

  /// Number of edges on a shortest path a -> b, or kUnreachable.
  /// @throws std::overflow_error (on demand) if a path to b is longer than Hop holds.
  [[nodiscard]] Hop hops(Vertex a, Vertex b) const {
    if (!reverse_) return hops_[at(a, b)];
    return column(b)->hops[static_cast<std::size_t>(a)];
  }

  /// The vertex after a on a shortest path a -> b (b itself if a == b), or -1 if unreachable.
  [[nodiscard]] Vertex next_hop(Vertex a, Vertex b) const {
    if (!reverse_) return next_[at(a, b)];
    return column(b)->next[static_cast<std::size_t>(a)];
  }

  [[nodiscard]] bool reachable(Vertex a, Vertex b) const { return hops(a, b) != kUnreachable; }

  /// Vertices of a shortest path [a, ..., b], both ends included; [a] if a == b; empty if b is
  /// unreachable from a.
  [[nodiscard]] std::vector<Vertex> path(Vertex a, Vertex b) const {
    std::vector<Vertex> p;
    if (reverse_) {
      const auto c = column(b);
      if (c->hops[static_cast<std::size_t>(a)] == kUnreachable) return p;
      p.push_back(a);
      for (; a != b; p.push_back(a)) a = c->next[static_cast<std::size_t>(a)];
      return p;
    }
    if (!reachable(a, b)) return p;
    p.reserve(static_cast<std::size_t>(hops(a, b)) + 1);
    p.push_back(a);
    while (a != b) {
      a = next_hop(a, b);
      p.push_back(a);
    }
    return p;
  }

  /// Every source's hops to `target` and next hop: a copy of the table's column (O(V), like
  /// reading it), or the on-demand column (computed now if it is not cached, shared with the
  /// cache), which stays valid while it is held.
  [[nodiscard]] std::shared_ptr<const PathColumn<Hop>> column(Vertex target) const {
    GOFRESH_EXPECTS(target >= 0 && target < n_,
                    cat("ShortestPaths: vertex ", target, " outside [0, ", n_, ")"));
    if (!reverse_) {
      auto c = std::make_shared<PathColumn<Hop>>();
      const auto b = hops_.begin() + static_cast<std::ptrdiff_t>(at(0, target));
      c->hops.assign(b, b + n_);
      const auto nb = next_.begin() + static_cast<std::ptrdiff_t>(at(0, target));
      c->next.assign(nb, nb + n_);
      return c;
    }
    Cache& cache = *cache_;
    {
      const std::lock_guard lock(cache.mutex);
      if (const auto it = cache.columns.find(target); it != cache.columns.end()) {
        cache.recent.splice(cache.recent.begin(), cache.recent, it->second.second);
        return it->second.first;
      }
    }
    // Computed outside the lock: other threads keep answering from cached columns. Two threads
    // that miss the same target compute the same column; the first one kept wins.
    auto c = std::make_shared<PathColumn<Hop>>();
    c->hops.resize(static_cast<std::size_t>(n_));
    c->next.resize(static_cast<std::size_t>(n_));
    fill_column(*reverse_, target, c->hops.data(), c->next.data());
    const std::lock_guard lock(cache.mutex);
    if (const auto it = cache.columns.find(target); it != cache.columns.end())
      return it->second.first;
    if (static_cast<Index>(cache.columns.size()) >= cache.capacity) {
      cache.columns.erase(cache.recent.back());
      cache.recent.pop_back();
    }
    cache.recent.push_front(target);
    cache.columns.emplace(target, std::make_pair(c, cache.recent.begin()));
    ++cache.computed;
    return c;
  }

  /// Columns computed so far by an on-demand ShortestPaths (0 for a table): with
  /// cached_targets, tells whether the cache is large enough for the queries' targets.
  [[nodiscard]] std::int64_t columns_computed() const {
    if (!cache_) return 0;
    const std::lock_guard lock(cache_->mutex);
    return cache_->computed;
  }

  /// Bytes held now: the table, or the reversed topology and the cached columns.
  [[nodiscard]] std::size_t memory_bytes() const {
    std::size_t bytes = hops_.capacity() * sizeof(Hop) + next_.capacity() * sizeof(Vertex);
    if (reverse_) {
      bytes += reverse_->offsets().capacity() * sizeof(std::int64_t) +
               reverse_->targets().capacity() * sizeof(Vertex);
      const std::lock_guard lock(cache_->mutex);
      bytes +=
          cache_->columns.size() * static_cast<std::size_t>(n_) * (sizeof(Hop) + sizeof(Vertex));
    }
    return bytes;
  }

  /// Raw tables, target-major: entry target * n + source.
  /// @throws std::logic_error on demand, where there is no table.
  [[nodiscard]] const std::vector<Hop>& hop_table() const {
    require_table("hop_table");
    return hops_;
  }
  [[nodiscard]] const std::vector<Vertex>& next_table() const {
    require_table("next_table");
    return next_;
  }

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
  struct Cache {
    explicit Cache(Index c) : capacity(c) {}
    Index capacity;
    std::mutex mutex;
    std::list<Vertex> recent;  // most recent first
    std::unordered_map<
        Vertex, std::pair<std::shared_ptr<const PathColumn<Hop>>, std::list<Vertex>::iterator>>
        columns;
    std::int64_t computed = 0;
  };

  // One BFS toward `target` over the reversed topology, written straight into Hop counts and
  // next hops, with paths_to_reversed's rule for ties.
  static void fill_column(const CSRGraph& reverse, Vertex target, Hop* hops, Vertex* next) {
    const auto n = static_cast<std::size_t>(reverse.num_vertices());
    detail::breadth_first_into<Vertex, false>(
        target, [&](Vertex v) { return reverse.out_edges(v); }, std::span(hops, n),
        std::span(next, n));
  }

  void require_table(const char* what) const {
    if (reverse_)
      throw std::logic_error(cat("ShortestPaths::", what,
                                 ": the paths are computed on demand and "
                                 "have no table"));
  }

  [[nodiscard]] std::size_t at(Vertex a, Vertex b) const noexcept {
    return static_cast<std::size_t>(b) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(a);
  }

  Vertex n_ = 0;
  std::vector<Hop> hops_;  // target-major (all pairs)
  std::vector<Vertex> next_;
  std::shared_ptr<const CSRGraph> reverse_;  // on demand
  std::unique_ptr<Cache> cache_;
};

/// Floyd–Warshall hop counts (O(V^3)), the reference's method; kept as a baseline for tests and
/// benchmarks. Returns a row-major n x n table with `unreachable` for missing paths.
template <GraphStorage G>
[[nodiscard]] std::vector<std::uint32_t> floyd_warshall_hops(const G& g,
                                                             std::uint32_t unreachable = 1u << 30) {
  using Id = vertex_id_t<G>;
  const auto n = static_cast<std::size_t>(g.num_vertices());
  std::vector<std::uint32_t> d(n * n, unreachable);
  for (std::size_t i = 0; i < n; ++i) {
    d[i * n + i] = 0;
    for (const auto head : g.out_edges(static_cast<Id>(i))) {
      const auto j = static_cast<std::size_t>(static_cast<Id>(head));
      if (j != i) d[i * n + j] = 1;
    }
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

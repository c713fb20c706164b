/// @file
/// PathStorage: how a memory holds its shortest paths, a table or columns computed on demand.
#pragma once

#include <cstdint>

namespace gofresh {

/// How ShortestPaths holds its answers (the same answers either way).
enum class PathStorage : std::uint8_t {
  /// The all-pairs table, built at once: O(1) queries, (sizeof(Hop) + 4) bytes per ordered pair
  /// (24 MB at 2,000 vertices, 600 MB at 10,000). The paper's (and the reference's) choice.
  kAllPairs,
  /// One target's column (every source's hops to it and next hop) computed by BFS when first
  /// asked for, and kept in a cache of a bounded number of targets: O(V + E) for a new target,
  /// (sizeof(Hop) + 4) bytes per vertex per cached target. Fits a 100,000-vertex memory.
  kOnDemand,
};

}  // namespace gofresh

/// @file
/// GraphBuilderConfig: the settings of the graph memory's construction.
#pragma once

#include <cstdint>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/path_storage.hpp"

namespace gofresh {

/// What happens when a novel state arrives and the memory is full.
enum class NodeOverflow {
  /// Overwrite a uniformly random node, as the reference does (without its off-by-one that
  /// never picks the last slot).
  kReplaceRandom,
  /// Keep the first `capacity` nodes and ignore later novel states.
  kStop,
};

/// The default of GraphBuilderConfig::nearest_candidates: two candidates keep a directed choice
/// while leaving out the far nodes a comparator confuses with near ones (examples/README.md, "The
/// graph memory", has the measurements).
inline constexpr Index kDefaultNearestCandidates = 2;

/// Graph construction settings. Defaults scan every state and every transition (the
/// reference subsamples 1% of each for the maze: node_ratio = edge_ratio = 0.01).
struct GraphBuilderConfig {
  Index capacity = 1000;
  NodeOverflow overflow = NodeOverflow::kReplaceRandom;
  double node_ratio = 1.0;  ///< fraction of states considered as nodes (Bernoulli per state)
  double edge_ratio = 1.0;  ///< fraction of transitions that create edges
  double threshold = 0.0;   ///< a node is "close" if its logit exceeds this (0 = sigmoid 0.5)
  bool directed = true;     ///< false: the undirected ablation (NN_in = NN_out, two-way edges)
  /// K > 0 (the default, K = 2): NN_out and NN_in are the argmax of R over the K nodes nearest
  /// to the state in embedding space (Euclidean), which guards against a comparator that
  /// scores some distant pairs as reachable (see nearest_nodes). 0 is the paper's and the
  /// reference's rule: the argmax over all nodes.
  Index nearest_candidates = kDefaultNearestCandidates;
  /// Make the nearest nodes of dataset states agree with their trajectories before making
  /// edges (see make_trajectory_consistent); false is the paper's rule.
  bool trajectory_consistent = true;
  /// K > 0: the edges that join the strongly connected components (connect_components) go
  /// from or to one of the K nodes nearest in embedding space to a node of the component, among
  /// those it may be joined to. 0 (the default) is the paper's and the reference's rule, the
  /// best logit over every node. Short trajectories (OGBench's stitch data) leave dozens of
  /// components to join; on giant stitch the restriction removes some joins across the maze
  /// but not those between places the embedding itself confuses (examples/README.md, "The graph
  /// memory").
  Index connect_candidates = 0;
  /// true: a component that transitions enter or leave is joined by reversing one of them (the
  /// best logit among those), and only the others by the rule above (connect_components). For
  /// dynamics that can be undone, such as a point mass in a maze, where the two ends of a
  /// transition are near each other whatever the comparator makes of them; false (the default)
  /// is the paper's and the reference's rule.
  bool connect_reversed = false;
  std::uint64_t seed = 0;  ///< subsampling and replacement draws
  /// How the memory holds its shortest paths: the all-pairs table (the paper's, for at most
  /// 65,534 nodes) or columns computed on demand, for memories too large for a table.
  PathStorage paths = PathStorage::kAllPairs;
  /// With paths = kOnDemand, the number of targets whose columns are kept; it changes speed,
  /// never answers.
  Index cached_targets = 64;

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    if (paths == PathStorage::kAllPairs)
      GOFRESH_EXPECTS(capacity >= 1 && capacity < 65535,
                      cat("GraphBuilderConfig: capacity must be in [1, 65534] with all-pairs "
                          "paths (paths = on_demand holds more), got ",
                          capacity));
    else
      GOFRESH_EXPECTS(capacity >= 1 && capacity <= 2147483647,
                      cat("GraphBuilderConfig: capacity must be in [1, 2^31 - 1], got ", capacity));
    GOFRESH_EXPECTS(paths == PathStorage::kAllPairs || paths == PathStorage::kOnDemand,
                    cat("GraphBuilderConfig: unknown paths value ", static_cast<int>(paths)));
    GOFRESH_EXPECTS(cached_targets >= 1,
                    cat("GraphBuilderConfig: cached_targets must be >= 1, got ", cached_targets));
    GOFRESH_EXPECTS(node_ratio > 0 && node_ratio <= 1,
                    cat("GraphBuilderConfig: node_ratio must be in (0, 1], got ", node_ratio));
    GOFRESH_EXPECTS(edge_ratio > 0 && edge_ratio <= 1,
                    cat("GraphBuilderConfig: edge_ratio must be in (0, 1], got ", edge_ratio));
    GOFRESH_EXPECTS(
        nearest_candidates >= 0,
        cat("GraphBuilderConfig: nearest_candidates must be >= 0, got ", nearest_candidates));
    GOFRESH_EXPECTS(
        connect_candidates >= 0,
        cat("GraphBuilderConfig: connect_candidates must be >= 0, got ", connect_candidates));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const GraphBuilderConfig& c, F&& f) {
  f("capacity", c.capacity);
  f("overflow", c.overflow);
  f("node_ratio", c.node_ratio);
  f("edge_ratio", c.edge_ratio);
  f("threshold", c.threshold);
  f("directed", c.directed);
  f("nearest_candidates", c.nearest_candidates);
  f("trajectory_consistent", c.trajectory_consistent);
  f("connect_candidates", c.connect_candidates);
  f("connect_reversed", c.connect_reversed);
  f("seed", c.seed);
  f("paths", c.paths);
  f("cached_targets", c.cached_targets);
}

}  // namespace gofresh

/// @file
/// Nearest nodes made to agree with the trajectories: the repair of nodes whose region reaches
/// behind a wall (see make_trajectory_consistent).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/nearest_nodes.hpp"

namespace gofresh {

/// What make_trajectory_consistent changed.
struct TrajectoryConsistency {
  Index states_reassigned = 0;  ///< states moved to another node (NN_out and NN_in counted apart)
  Index nodes_with_foreign_visits = 0;  ///< nodes that lost some of their states
  Index passes = 0;                     ///< passes until nothing changed (or the limit)
};

namespace detail {

// One maximal run of consecutive states of an episode with the same node, and the nodes of the
// runs before and after it (-1 at the episode's ends).
struct NodeVisit {
  Index begin, end;  // global states [begin, end)
  Vertex node, entry, exit;
};

// Union-find over a node's few neighbours, by position in a sorted list of their ids.
class NeighbourSets {
 public:
  void reset(std::vector<Vertex> ids) {
    ids_ = std::move(ids);
    parent_.resize(ids_.size());
    for (std::size_t i = 0; i < parent_.size(); ++i) parent_[i] = i;
  }
  [[nodiscard]] std::size_t find(Vertex id) {
    auto i =
        static_cast<std::size_t>(std::lower_bound(ids_.begin(), ids_.end(), id) - ids_.begin());
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void join(Vertex a, Vertex b) {
    const std::size_t ra = find(a), rb = find(b);
    if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
  }

 private:
  std::vector<Vertex> ids_;
  std::vector<std::size_t> parent_;
};

// One pass of make_trajectory_consistent over one assignment; returns the states moved.
inline Index consistent_pass(const EpisodeDataset& data, std::vector<Vertex>& nn,
                             const std::vector<Index>& node_states, Vertex num_nodes,
                             std::vector<char>& lost) {
  std::vector<NodeVisit> visits;
  for (Index e = 0; e < data.num_episodes(); ++e) {
    const Index b = data.episode_state_begin(e), end = data.episode_state_begin(e + 1);
    const std::size_t first = visits.size();
    for (Index s = b; s < end;) {
      Index t = s + 1;
      while (t < end && nn[static_cast<std::size_t>(t)] == nn[static_cast<std::size_t>(s)]) ++t;
      visits.push_back({s, t, nn[static_cast<std::size_t>(s)], -1, -1});
      s = t;
    }
    for (std::size_t i = first; i < visits.size(); ++i) {
      if (i > first) visits[i].entry = visits[i - 1].node;
      if (i + 1 < visits.size()) visits[i].exit = visits[i + 1].node;
    }
  }
  // Visits grouped by node.
  std::vector<std::int64_t> offset(static_cast<std::size_t>(num_nodes) + 1, 0);
  for (const auto& v : visits) ++offset[static_cast<std::size_t>(v.node) + 1];
  for (std::size_t i = 1; i < offset.size(); ++i) offset[i] += offset[i - 1];
  std::vector<std::int64_t> by_node(visits.size());
  {
    std::vector<std::int64_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t i = 0; i < visits.size(); ++i)
      by_node[static_cast<std::size_t>(fill[static_cast<std::size_t>(visits[i].node)]++)] =
          static_cast<std::int64_t>(i);
  }
  // Per node: which visits come from another side of it. Each visit writes only its own slot.
  std::vector<Vertex> target(visits.size(), -1);
  parallel_for_chunks(num_nodes, 64, [&](Index, Index b, Index e) {
    NeighbourSets sets;
    std::vector<Vertex> ids;
    std::vector<Index> weight;
    for (Index v = b; v < e; ++v) {
      const auto lo = offset[static_cast<std::size_t>(v)];
      const auto hi = offset[static_cast<std::size_t>(v) + 1];
      ids.clear();
      for (auto k = lo; k < hi; ++k) {
        const auto& x = visits[static_cast<std::size_t>(by_node[static_cast<std::size_t>(k)])];
        if (x.entry >= 0) ids.push_back(x.entry);
        if (x.exit >= 0) ids.push_back(x.exit);
      }
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      if (ids.size() < 2) continue;
      sets.reset(ids);
      // A visit enters from one neighbour and leaves to another without leaving the node's
      // region, so the two are on the same side of it.
      for (auto k = lo; k < hi; ++k) {
        const auto& x = visits[static_cast<std::size_t>(by_node[static_cast<std::size_t>(k)])];
        if (x.entry >= 0 && x.exit >= 0) sets.join(x.entry, x.exit);
      }
      auto side = [&](const NodeVisit& x) {
        return static_cast<std::ptrdiff_t>(sets.find(x.entry >= 0 ? x.entry : x.exit));
      };
      // The node's own side: that of the visit holding the node's own state, else the side
      // with the most states.
      std::ptrdiff_t home = -1;
      const Index own = node_states[static_cast<std::size_t>(v)];
      for (auto k = lo; k < hi && home < 0; ++k) {
        const auto& x = visits[static_cast<std::size_t>(by_node[static_cast<std::size_t>(k)])];
        if (x.begin <= own && own < x.end && (x.entry >= 0 || x.exit >= 0)) home = side(x);
      }
      if (home < 0) {
        weight.assign(ids.size(), 0);
        for (auto k = lo; k < hi; ++k) {
          const auto& x = visits[static_cast<std::size_t>(by_node[static_cast<std::size_t>(k)])];
          if (x.entry >= 0 || x.exit >= 0)
            weight[static_cast<std::size_t>(side(x))] += x.end - x.begin;
        }
        home = std::max_element(weight.begin(), weight.end()) - weight.begin();
      }
      for (auto k = lo; k < hi; ++k) {
        const auto i = static_cast<std::size_t>(by_node[static_cast<std::size_t>(k)]);
        const auto& x = visits[i];
        if ((x.entry >= 0 || x.exit >= 0) && side(x) != home)
          target[i] = x.entry >= 0 ? x.entry : x.exit;
      }
    }
  });
  Index moved = 0;
  for (std::size_t i = 0; i < visits.size(); ++i) {
    if (target[i] < 0) continue;
    lost[static_cast<std::size_t>(visits[i].node)] = 1;
    for (Index s = visits[i].begin; s < visits[i].end; ++s)
      nn[static_cast<std::size_t>(s)] = target[i];
    moved += visits[i].end - visits[i].begin;
  }
  return moved;
}

}  // namespace detail

/// Makes the nearest nodes agree with the trajectories: a node's region must not hold states
/// from both sides of a wall.
///
/// A reachability model that has never seen the two sides of a thin wall together can embed
/// them alike, so a node on one side becomes the nearest node of the states along the other
/// side, and every trajectory that passes there adds edges through the wall. The trajectories
/// show it: a visit (a run of consecutive states of an episode with the same nearest node)
/// enters from one neighbouring node and leaves to another without leaving the node's region,
/// so both are on the same side of it. Joining neighbours visit by visit splits them into the
/// node's sides; the visits of every side but the node's own (the side of the visit holding
/// the node's own dataset state) move to the node they came from (or, at an episode's start,
/// the node they go to). Passes repeat until nothing changes, at most `max_passes` times.
/// States outside the dataset (new observations) are unaffected: their nearest nodes come from
/// the model alone.
inline TrajectoryConsistency make_trajectory_consistent(const EpisodeDataset& data,
                                                        NearestNodes& nn,
                                                        const std::vector<Index>& node_states,
                                                        Index max_passes = 8) {
  const auto n = static_cast<Vertex>(node_states.size());
  GOFRESH_EXPECTS(static_cast<Index>(nn.out.size()) == data.num_states(),
                  cat("make_trajectory_consistent: ", nn.out.size(), " nearest nodes for ",
                      data.num_states(), " states"));
  TrajectoryConsistency result;
  std::vector<char> lost(static_cast<std::size_t>(n), 0);
  const bool same = nn.in == nn.out;
  for (auto* a : {&nn.out, &nn.in}) {
    if (a == &nn.in && same) {
      nn.in = nn.out;
      break;
    }
    for (Index pass = 0; pass < max_passes; ++pass) {
      const Index moved = detail::consistent_pass(data, *a, node_states, n, lost);
      result.passes = std::max(result.passes, pass + 1);
      result.states_reassigned += moved;
      if (moved == 0) break;
    }
  }
  for (const char l : lost) result.nodes_with_foreign_visits += l;
  return result;
}

}  // namespace gofresh

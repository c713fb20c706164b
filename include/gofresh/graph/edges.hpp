/// @file
/// Edges of the graph memory: from dataset transitions, with the transitions behind each
/// (go_fresh/rnet/memory.py, RNetMemory.compute_edges, in the authors' facebookresearch/go-fresh),
/// and the connection of its components (RNetMemory.connect_graph).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/adjacency_list.hpp"
#include "gofresh/graph/builder_config.hpp"
#include "gofresh/graph/nearest_nodes.hpp"
#include "gofresh/graph/scc.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"

namespace gofresh {

/// One (from, to) edge occurrence created by a dataset transition.
struct EdgeRecord {
  Vertex from, to;
  std::int64_t transition;
};

/// Edges built from transitions: the topology, its reverse, and every occurrence sorted by
/// (from, to, transition).
struct EdgeSet {
  AdjacencyList adjacency, reverse;
  std::vector<EdgeRecord> records;
  Index transitions_used = 0;
};

/// Edges from transitions: for each used transition (s_t, s_t+1) (an `edge_ratio` Bernoulli
/// subsample), NN_in(s_t) -> NN_out(s_t), NN_in(s_t+1) -> NN_out(s_t+1) and
/// NN_in(s_t) -> NN_out(s_t+1) in the directed case, NN(s_t) <-> NN(s_t+1) in the undirected
/// one; self-loops dropped. Occurrences are gathered per chunk, bucketed by `from` and sorted,
/// so the result does not depend on the thread count.
[[nodiscard]] inline EdgeSet build_edges(const EpisodeDataset& data, const NearestNodes& nn,
                                         Vertex num_nodes, const GraphBuilderConfig& config) {
  const Index num_transitions = data.num_transitions();
  constexpr Index kEdgeChunk = 1 << 15;
  const Index edge_chunks = (num_transitions + kEdgeChunk - 1) / kEdgeChunk;
  std::vector<std::vector<EdgeRecord>> per_chunk(static_cast<std::size_t>(edge_chunks));
  std::vector<Index> used(static_cast<std::size_t>(edge_chunks), 0);
  const Rng edge_rng = Rng(config.seed).split(3);
  parallel_for(edge_chunks, [&](Index c) {
    Rng rng = edge_rng.split(static_cast<std::uint64_t>(c));
    auto& out = per_chunk[static_cast<std::size_t>(c)];
    const Index b = c * kEdgeChunk;
    const Index e = std::min(num_transitions, b + kEdgeChunk);
    Index episode = data.episode_of_transition(b);
    for (Index t = b; t < e; ++t) {
      while (data.transition_index(episode, 0) + data.episode_length(episode) <= t) ++episode;
      if (config.edge_ratio < 1.0 && !bernoulli(rng, config.edge_ratio)) continue;
      ++used[static_cast<std::size_t>(c)];
      const auto s0 = static_cast<std::size_t>(t + episode);
      const auto s1 = s0 + 1;
      auto add = [&](Vertex u, Vertex v) {
        if (u != v) out.push_back({u, v, t});
      };
      if (config.directed) {
        add(nn.in[s0], nn.out[s0]);
        add(nn.in[s1], nn.out[s1]);
        add(nn.in[s0], nn.out[s1]);
      } else {
        add(nn.out[s0], nn.out[s1]);
        add(nn.out[s1], nn.out[s0]);
      }
    }
  });
  EdgeSet set;
  for (const Index u : used) set.transitions_used += u;
  std::vector<std::int64_t> bucket(static_cast<std::size_t>(num_nodes) + 1, 0);
  for (const auto& chunk : per_chunk)
    for (const auto& r : chunk) ++bucket[static_cast<std::size_t>(r.from) + 1];
  for (std::size_t i = 1; i < bucket.size(); ++i) bucket[i] += bucket[i - 1];
  set.records.resize(static_cast<std::size_t>(bucket.back()));
  {
    std::vector<std::int64_t> fill(bucket.begin(), bucket.end() - 1);
    for (auto& chunk : per_chunk) {
      for (const auto& r : chunk)
        set.records[static_cast<std::size_t>(fill[static_cast<std::size_t>(r.from)]++)] = r;
      std::vector<EdgeRecord>().swap(chunk);
    }
  }
  parallel_for(num_nodes, [&](Index u) {
    std::sort(set.records.begin() + bucket[static_cast<std::size_t>(u)],
              set.records.begin() + bucket[static_cast<std::size_t>(u) + 1],
              [](const EdgeRecord& a, const EdgeRecord& b) {
                return a.to != b.to ? a.to < b.to : a.transition < b.transition;
              });
  });
  set.adjacency = AdjacencyList(num_nodes);
  set.reverse = AdjacencyList(num_nodes);
  const auto& r = set.records;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (i == 0 || r[i].from != r[i - 1].from || r[i].to != r[i - 1].to) {
      set.adjacency.add_edge(r[i].from, r[i].to);
      set.reverse.add_edge(r[i].to, r[i].from);
    }
  return set;
}

/// Result of connect_components.
struct Connection {
  Index components_before = 0;
  Index edges_added = 0;
  Index edges_reversed = 0;  ///< of those, the ones that reverse a transition (`reversed`)
};

/// Makes the graph strongly connected as the reference does: while there is more than one
/// strongly connected component, the smallest (lowest label on ties) gets the single
/// best-logit edge out of it (to a node it cannot reach) or into it (from a node that cannot
/// reach it), the incoming one on ties; undirected graphs get the best edge both ways.
/// Reachability is one BFS per round instead of the reference's Floyd-Warshall.
///
/// With `candidates` = K > 0, a member of the component may be joined only to the K nodes
/// nearest to it in embedding space among those it may be joined to (all at the K-th distance
/// included), the guard of nearest_nodes: over every node, the best logit is often a far-apart
/// pair the comparator confuses with a near one, and the edge becomes a shortcut through walls
/// (GraphBuilderConfig::connect_candidates). 0 is the reference's rule.
///
/// With `reversed`, a component that some transition enters or leaves is joined by reversing
/// one of those transitions (the best logit among them: an edge back to a node a transition
/// came from, or from a node a transition went to), and only a component no transition enters
/// or leaves by the rule above. Where the dynamics can be undone (a point mass, a maze) the two
/// ends of a transition are near each other, wherever the comparator scores well
/// (GraphBuilderConfig::connect_reversed).
template <ReachabilityModel M>
Connection connect_components(const M& model, const Matrix<typename M::scalar_type>& nodes,
                              EdgeSet& edges, bool directed = true, Index candidates = 0,
                              bool reversed = false) {
  using S = typename M::scalar_type;
  GOFRESH_EXPECTS(candidates >= 0,
                  cat("connect_components: candidates must be >= 0, got ", candidates));
  const auto n = static_cast<Vertex>(nodes.cols());
  Connection result;
  const NodeQuery<M> query(model, nodes);
  RowVector<S> scores;
  const bool restrict = candidates > 0 && candidates < n;
  const Vector<S> node_sq =
      restrict ? Vector<S>(nodes.colwise().squaredNorm().transpose()) : Vector<S>();
  Vector<S> dist, masked;
  std::vector<S> kth;
  // Masks out of a member's `scores` what it may not be joined to: the nodes `taken` (those on the
  // component's side) and, with candidates, all but the K nearest of the others.
  auto eligible = [&](const std::vector<char>& taken) {
    constexpr S kInf = std::numeric_limits<S>::infinity();
    for (Vertex m = 0; m < n; ++m)
      if (taken[static_cast<std::size_t>(m)]) scores(m) = -kInf;
    if (!restrict) return;
    masked = dist;
    for (Vertex m = 0; m < n; ++m)
      if (taken[static_cast<std::size_t>(m)]) masked(m) = kInf;
    const S radius = detail::kth_smallest(masked, candidates, kth);
    for (Vertex m = 0; m < n; ++m)
      if (!(masked(m) <= radius)) scores(m) = -kInf;
  };
  // The transitions alone, before any join: a join is never reversed.
  const AdjacencyList moves = reversed ? edges.adjacency : AdjacencyList{};
  const AdjacencyList moves_back = reversed ? edges.reverse : AdjacencyList{};
  auto link = [&](Vertex u, Vertex v) {
    edges.adjacency.add_edge(u, v);
    edges.reverse.add_edge(v, u);
    ++result.edges_added;
  };
  for (bool first = true;; first = false) {
    // Undirected graphs have two-way edges, so their SCCs are the connected components.
    const Components comps = strongly_connected_components(edges.adjacency);
    if (first) result.components_before = comps.count;
    if (comps.count <= 1) break;
    std::vector<Index> size(static_cast<std::size_t>(comps.count), 0);
    for (const Vertex l : comps.label) ++size[static_cast<std::size_t>(l)];
    const auto smallest =
        static_cast<Vertex>(std::min_element(size.begin(), size.end()) - size.begin());
    std::vector<Vertex> members;
    for (Vertex v = 0; v < n; ++v)
      if (comps.label[static_cast<std::size_t>(v)] == smallest) members.push_back(v);
    const std::vector<char> reach_out = reachable_from(edges.adjacency, members.front());
    const std::vector<char> reach_in = reachable_from(edges.reverse, members.front());
    struct Candidate {
      S logit = -std::numeric_limits<S>::infinity();
      Vertex from = -1, to = -1;
    } best_out, best_in, back_out, back_in;
    for (const Vertex c : members) {
      // Squared distances up to c's own norm, which does not change their order.
      if (restrict) dist = node_sq - S(2) * (nodes.transpose() * nodes.col(c));
      query.logits(nodes.col(c), Direction::kOut, scores);
      // Reversed transitions first: scores(m) is R(c -> m) for m a transition came into c from.
      if (reversed)
        for (const Vertex m : moves_back.out_edges(c))
          if (!reach_out[static_cast<std::size_t>(m)] && scores(m) > back_out.logit)
            back_out = {scores(m), c, m};
      eligible(reach_out);
      for (Vertex m = 0; m < n; ++m)
        if (scores(m) > best_out.logit) best_out = {scores(m), c, m};
      if (!directed) continue;
      query.logits(nodes.col(c), Direction::kIn, scores);
      if (reversed)
        for (const Vertex m : moves.out_edges(c))
          if (!reach_in[static_cast<std::size_t>(m)] && scores(m) > back_in.logit)
            back_in = {scores(m), m, c};
      eligible(reach_in);
      for (Vertex m = 0; m < n; ++m)
        if (scores(m) > best_in.logit) best_in = {scores(m), m, c};
    }
    if (!directed) {
      link(best_out.from, best_out.to);
      link(best_out.to, best_out.from);
      continue;
    }
    const bool back = back_out.from >= 0 || back_in.from >= 0;
    const Candidate& in = back ? back_in : best_in;
    const Candidate& out = back ? back_out : best_out;
    const Candidate& pick = in.from >= 0 && in.logit >= out.logit ? in : out;
    GOFRESH_ASSERT(pick.from >= 0);
    link(pick.from, pick.to);
    if (back) ++result.edges_reversed;
  }
  return result;
}

}  // namespace gofresh

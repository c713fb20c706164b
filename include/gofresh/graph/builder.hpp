/// @file
/// Building the GO-FRESH graph memory from a dataset and a reachability model (paper
/// Algorithm 1; reference sections 2.5-2.10).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/adjacency_list.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/graph/scc.hpp"
#include "gofresh/graph/shortest_paths.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"

namespace gofresh {

/// What happens when a novel state arrives and the memory is full.
enum class NodeOverflow {
  /// Overwrite a uniformly random node, as the reference does (without its off-by-one that
  /// never picks the last slot).
  kReplaceRandom,
  /// Keep the first `capacity` nodes and ignore later novel states.
  kStop,
};

/// The default of GraphBuilderConfig::nearest_candidates. On the U-maze (paper-size data and
/// RNet budget, seeds 0-4; a tenth of the data with a fifth of the RNet budget, seeds 0-7)
/// K = 2 gives no edge between rooms that a wall separates. Over all nodes (the paper's rule)
/// 0.08% (paper size, seed 2) to 3% (a tenth, seed 1) of the states get a nearest node more
/// than 6 units away, and K = 8 still leaves 0.02% to 0.15%.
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
  std::uint64_t seed = 0;  ///< subsampling and replacement draws

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    GOFRESH_EXPECTS(capacity >= 1 && capacity < 65535,
                    cat("GraphBuilderConfig: capacity must be in [1, 65534], got ", capacity));
    GOFRESH_EXPECTS(node_ratio > 0 && node_ratio <= 1,
                    cat("GraphBuilderConfig: node_ratio must be in (0, 1], got ", node_ratio));
    GOFRESH_EXPECTS(edge_ratio > 0 && edge_ratio <= 1,
                    cat("GraphBuilderConfig: edge_ratio must be in (0, 1], got ", edge_ratio));
    GOFRESH_EXPECTS(
        nearest_candidates >= 0,
        cat("GraphBuilderConfig: nearest_candidates must be >= 0, got ", nearest_candidates));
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
  f("seed", c.seed);
}

namespace detail {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
// A duration for progress messages, to 3 significant digits ("8.73 s").
inline std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", s);
  return text;
}

// The k-th smallest entry of v (1 <= k <= size): one pass keeping the k smallest sorted, which
// for k << size rejects most entries with one comparison.
template <class S>
S kth_smallest(const Vector<S>& v, Index k, std::vector<S>& smallest) {
  const auto kk = static_cast<std::size_t>(k);
  smallest.assign(v.data(), v.data() + k);
  std::sort(smallest.begin(), smallest.end());
  for (Index j = k; j < v.size(); ++j) {
    const S x = v(j);
    if (!(x < smallest[kk - 1])) continue;
    auto at = std::upper_bound(smallest.begin(), smallest.end() - 1, x);
    std::move_backward(at, smallest.end() - 1, smallest.end());
    *at = x;
  }
  return smallest[kk - 1];
}

// Logits of one embedding against a run of nodes, through the model's range kernel when it has
// one, otherwise through generic pair batches.
template <ReachabilityModel M>
class NodeScorer {
 public:
  using S = typename M::scalar_type;
  static constexpr bool kRanged =
      requires(const typename PreparedNodes<M>::type& p, const Vector<S>& v, S* out) {
    p.first_layer(v, Direction::kOut);
    p.logits_range(v, Direction::kOut, Index{0}, Index{1}, out);
  };

  NodeScorer(const M& model, const Matrix<S>& nodes) : model_(&model), nodes_(&nodes) {
    if constexpr (kRanged) prepared_.emplace(model.prepare_nodes(nodes));
  }

  // The state's per-direction prefix (ranged models); empty otherwise.
  struct StateKey {
    Vector<S> e, out, in;
  };
  StateKey key(const Vector<S>& e) const {
    StateKey k;
    key_into(e, k);
    return k;
  }
  // As key(), reusing k's storage (no allocation once sized).
  template <class Derived>
  void key_into(const Eigen::MatrixBase<Derived>& e, StateKey& k) const {
    if constexpr (kRanged) {
      k.out = prepared_->first_layer(e, Direction::kOut);
      k.in = prepared_->first_layer(e, Direction::kIn);
    } else {
      k.e = e;
    }
  }

  void range(const StateKey& k, Direction d, Index begin, Index end, S* out) const {
    if constexpr (kRanged) {
      prepared_->logits_range(d == Direction::kOut ? k.out : k.in, d, begin, end, out);
    } else {
      const Index len = end - begin;
      const Matrix<S> rep = k.e.replicate(1, len);
      const Matrix<S> block = nodes_->middleCols(begin, len);
      const RowVector<S> l = d == Direction::kOut ? RowVector<S>(model_->logits(rep, block))
                                                  : RowVector<S>(model_->logits(block, rep));
      std::copy(l.data(), l.data() + len, out);
    }
  }

 private:
  const M* model_;
  const Matrix<S>* nodes_;
  std::optional<typename PreparedNodes<M>::type> prepared_;
};

}  // namespace detail

/// Nodes chosen by select_nodes.
template <Scalar S>
struct NodeSelection {
  std::vector<Index> states;  ///< dataset state of each node
  Matrix<S> embeddings;       ///< one column per node
  Index scanned = 0;          ///< states considered (after subsampling)
  Index replaced = 0;         ///< overwrites of full-memory slots
};

/// Nearest nodes of every state (NN_in equals NN_out in the undirected case).
struct NearestNodes {
  std::vector<Vertex> out;  ///< argmax_n R(s -> n)
  std::vector<Vertex> in;   ///< argmax_n R(n -> s)
};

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

/// Embeds every dataset state (in chunks, so any dataset size works): feat x num_states.
template <ReachabilityModel M>
[[nodiscard]] Matrix<typename M::scalar_type> embed_states(const M& model,
                                                           const EpisodeDataset& data) {
  using S = typename M::scalar_type;
  const Index num_states = data.num_states();
  Matrix<S> emb;
  constexpr Index kChunk = 1 << 16;
  for (Index b = 0; b < num_states; b += kChunk) {
    const Index n = std::min(kChunk, num_states - b);
    const Matrix<S> obs = data.observations().middleCols(b, n).template cast<S>();
    const Matrix<S> e = model.embed(obs);
    if (b == 0) emb.resize(e.rows(), num_states);
    emb.middleCols(b, n) = e;
  }
  return emb;
}

/// Node selection: scans states in order (a `node_ratio` Bernoulli subsample) and adds a state
/// iff R(s -> n) <= threshold and R(n -> s) <= threshold for every current node n (the first
/// state always). The scan has sequential semantics but runs in parallel: each chunk of states
/// is tested against the nodes at the chunk's start (stopping at the first close node, tried
/// first at the node that was close to the previous state), then resolved in order against
/// the nodes the chunk itself added or replaced. The result is exactly that of the sequential
/// scan, on any thread count.
template <ReachabilityModel M>
[[nodiscard]] NodeSelection<typename M::scalar_type> select_nodes(
    const M& model, const Matrix<typename M::scalar_type>& emb, const GraphBuilderConfig& config) {
  using S = typename M::scalar_type;
  config.validate();
  const Index num_states = emb.cols();
  const Rng base(config.seed);
  const auto threshold = static_cast<S>(config.threshold);
  NodeSelection<S> sel;
  std::vector<std::uint32_t> generation;  // bumped when a slot is replaced
  Rng replace_rng = base.split(1);
  const Rng node_rng = base.split(2);
  constexpr Index kBlock = 256;  // nodes tested per early-exit step
  // Is e close to one of the scorer's first `count` nodes? Returns a witness or -1.
  auto close_to = [&](const detail::NodeScorer<M>& scorer, const Vector<S>& e, Index count,
                      Index hint, std::vector<S>& scratch) -> Index {
    const auto key = scorer.key(e);
    scratch.resize(static_cast<std::size_t>(kBlock));
    auto test = [&](Index b, Index end) -> Index {
      for (const Direction d : {Direction::kOut, Direction::kIn}) {
        if (!config.directed && d == Direction::kIn) continue;
        scorer.range(key, d, b, end, scratch.data());
        for (Index i = 0; i < end - b; ++i)
          if (scratch[static_cast<std::size_t>(i)] > threshold) return b + i;
      }
      return -1;
    };
    if (hint >= 0 && hint < count) {
      if (const Index w = test(hint, hint + 1); w >= 0) return w;
    }
    for (Index b = 0; b < count; b += kBlock)
      if (const Index w = test(b, std::min(count, b + kBlock)); w >= 0) return w;
    return -1;
  };
  Matrix<S> nodes(emb.rows(), config.capacity);
  std::vector<Index> witness;
  std::vector<std::uint32_t> witness_generation;
  std::vector<char> considered;
  constexpr Index kDraw = 4096;  // subsampling: one stream per 4096 states, fixed by position
  // Chunks grow geometrically: the first ones add many nodes.
  for (Index begin = 0, chunk = 64; begin < num_states;
       begin += chunk, chunk = std::min<Index>(chunk * 2, 1 << 15)) {
    const Index end = std::min(num_states, begin + chunk);
    const auto count = static_cast<Index>(sel.states.size());
    const Matrix<S> snapshot = nodes.leftCols(count);
    const detail::NodeScorer<M> scorer(model, snapshot);
    witness.assign(static_cast<std::size_t>(end - begin), -1);
    witness_generation.assign(witness.size(), 0);
    considered.assign(witness.size(), 1);
    if (config.node_ratio < 1.0)
      for (Index st = begin; st < end; ++st) {
        Rng r = node_rng.split(static_cast<std::uint64_t>(st / kDraw))
                    .split(static_cast<std::uint64_t>(st % kDraw));
        // The first state is always a node, as in the reference.
        considered[static_cast<std::size_t>(st - begin)] =
            st == 0 || bernoulli(r, config.node_ratio) ? 1 : 0;
      }
    if (count > 0) {
      parallel_for_chunks(end - begin, 512, [&](Index, Index b, Index e) {
        std::vector<S> scratch;
        Index hint = -1;
        for (Index i = b; i < e; ++i) {
          if (!considered[static_cast<std::size_t>(i)]) continue;
          const Index w = close_to(scorer, emb.col(begin + i), count, hint, scratch);
          witness[static_cast<std::size_t>(i)] = w;
          if (w >= 0) {
            witness_generation[static_cast<std::size_t>(i)] =
                generation[static_cast<std::size_t>(w)];
            hint = w;
          }
        }
      });
    }
    // Resolve in order against what this chunk changed.
    std::vector<Index> changed;  // slots added or replaced during this chunk
    std::vector<S> scratch;
    for (Index i = 0; i < end - begin; ++i) {
      if (!considered[static_cast<std::size_t>(i)]) continue;
      ++sel.scanned;
      const Index w = witness[static_cast<std::size_t>(i)];
      if (w >= 0 && generation[static_cast<std::size_t>(w)] ==
                        witness_generation[static_cast<std::size_t>(i)])
        continue;  // its witness is still a node: not novel
      const Vector<S> v = emb.col(begin + i);
      bool novel = true;
      if (w >= 0) {
        // The witness was replaced meanwhile: test against all current nodes.
        const Matrix<S> now = nodes.leftCols(static_cast<Index>(sel.states.size()));
        novel = close_to(detail::NodeScorer<M>(model, now), v, now.cols(), -1, scratch) < 0;
      } else if (!changed.empty()) {
        Matrix<S> fresh(nodes.rows(), static_cast<Index>(changed.size()));
        for (std::size_t k = 0; k < changed.size(); ++k)
          fresh.col(static_cast<Index>(k)) = nodes.col(changed[k]);
        novel = close_to(detail::NodeScorer<M>(model, fresh), v, fresh.cols(), -1, scratch) < 0;
      }
      if (!novel) continue;
      Index slot;
      if (static_cast<Index>(sel.states.size()) < config.capacity) {
        slot = static_cast<Index>(sel.states.size());
        sel.states.push_back(begin + i);
        generation.push_back(0);
      } else if (config.overflow == NodeOverflow::kReplaceRandom) {
        slot = uniform_int(replace_rng, 0, config.capacity - 1);
        sel.states[static_cast<std::size_t>(slot)] = begin + i;
        ++generation[static_cast<std::size_t>(slot)];
        ++sel.replaced;
      } else {
        continue;
      }
      nodes.col(slot) = v;
      if (std::find(changed.begin(), changed.end(), slot) == changed.end()) changed.push_back(slot);
    }
  }
  nodes.conservativeResize(Eigen::NoChange, static_cast<Index>(sel.states.size()));
  sel.embeddings = std::move(nodes);
  return sel;
}

/// NN_out(s) = argmax_n R(s -> n) and NN_in(s) = argmax_n R(n -> s) for every embedding,
/// through the model's fast path when it has one, in parallel chunks (memory stays bounded:
/// one row of logits per thread).
///
/// With `candidates` = K > 0 the argmax runs over the K nodes nearest to the state in
/// embedding space only (all nodes at the K-th distance included). A comparator is free to
/// be non-metric, and a trained one can score some far-apart pairs as reachable: on the
/// paper's U-maze data, up to 0.1% of the states get a nearest node out of reach (more than 6
/// units away, mostly in another room: "the same spot of another room with a similar
/// heading", with logits of 1 to 3), and each such assignment becomes a shortcut edge through
/// a wall. Such nodes are rarely among the state's nearest embeddings: over all candidates
/// seed 2 of that data has 7,867 of its 10 M states out of reach, with K = 8 2,072, with
/// K = 1 to 4 none. K = 1 is the nearest embedding alone (NN_in then equals NN_out); K = 2
/// keeps a directed choice between the two nearest.
template <ReachabilityModel M>
[[nodiscard]] NearestNodes nearest_nodes(const M& model, const Matrix<typename M::scalar_type>& emb,
                                         const Matrix<typename M::scalar_type>& nodes,
                                         bool directed = true, Index candidates = 0) {
  using S = typename M::scalar_type;
  GOFRESH_EXPECTS(nodes.cols() >= 1, "nearest_nodes: there are no nodes");
  GOFRESH_EXPECTS(candidates >= 0, cat("nearest_nodes: candidates must be >= 0, got ", candidates));
  const Index num_states = emb.cols();
  const Index n = nodes.cols();
  const bool restrict = candidates > 0 && candidates < n;
  NearestNodes nn;
  nn.out.resize(static_cast<std::size_t>(num_states));
  nn.in.resize(static_cast<std::size_t>(directed ? num_states : 0));
  const detail::NodeScorer<M> scorer(model, nodes);
  const Matrix<S> nodes_t = restrict ? Matrix<S>(nodes.transpose()) : Matrix<S>();
  const Vector<S> node_sq = nodes.colwise().squaredNorm().transpose();
  parallel_for_chunks(num_states, 2048, [&](Index, Index b, Index e) {
    RowVector<S> out(n);
    Vector<S> dist(restrict ? n : 0);
    std::vector<S> smallest;
    typename detail::NodeScorer<M>::StateKey key;
    for (Index s = b; s < e; ++s) {
      scorer.key_into(emb.col(s), key);
      S radius = 0;
      if (restrict) {
        // Squared distances up to the state's own norm, which does not change their order.
        dist.noalias() = nodes_t * emb.col(s);
        dist = node_sq - S(2) * dist;
        radius = detail::kth_smallest(dist, candidates, smallest);
      }
      for (const Direction d : {Direction::kOut, Direction::kIn}) {
        if (!directed && d == Direction::kIn) break;
        scorer.range(key, d, 0, n, out.data());
        if (restrict)
          out =
              (dist.transpose().array() <= radius).select(out, -std::numeric_limits<S>::infinity());
        // First maximum: a vectorised max, then a scan for its first position (Eigen's
        // maxCoeff(&index) and std::max_element are scalar, several times slower).
        const S top = out.maxCoeff();
        Index best = 0;
        while (best + 1 < n && !(out(best) >= top)) ++best;
        (d == Direction::kOut ? nn.out : nn.in)[static_cast<std::size_t>(s)] =
            static_cast<Vertex>(best);
      }
    }
  });
  if (!directed) nn.in = nn.out;
  return nn;
}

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
};

/// Makes the graph strongly connected as the reference does: while there is more than one
/// strongly connected component, the smallest (lowest label on ties) gets the single
/// best-logit edge out of it (to a node it cannot reach) or into it (from a node that cannot
/// reach it), the incoming one on ties; undirected graphs get the best edge both ways.
/// Reachability is one BFS per round instead of the reference's Floyd-Warshall.
template <ReachabilityModel M>
Connection connect_components(const M& model, const Matrix<typename M::scalar_type>& nodes,
                              EdgeSet& edges, bool directed = true) {
  using S = typename M::scalar_type;
  const auto n = static_cast<Vertex>(nodes.cols());
  Connection result;
  const NodeQuery<M> query(model, nodes);
  RowVector<S> scores;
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
    } best_out, best_in;
    for (const Vertex c : members) {
      query.logits(nodes.col(c), Direction::kOut, scores);
      for (Vertex m = 0; m < n; ++m)
        if (!reach_out[static_cast<std::size_t>(m)] && scores(m) > best_out.logit)
          best_out = {scores(m), c, m};
      if (!directed) continue;
      query.logits(nodes.col(c), Direction::kIn, scores);
      for (Vertex m = 0; m < n; ++m)
        if (!reach_in[static_cast<std::size_t>(m)] && scores(m) > best_in.logit)
          best_in = {scores(m), m, c};
    }
    if (!directed) {
      link(best_out.from, best_out.to);
      link(best_out.to, best_out.from);
      continue;
    }
    const Candidate& pick =
        best_in.from >= 0 && best_in.logit >= best_out.logit ? best_in : best_out;
    GOFRESH_ASSERT(pick.from >= 0);
    link(pick.from, pick.to);
  }
  return result;
}

/// Builds the graph memory (paper Algorithm 1): embed_states, select_nodes, nearest_nodes,
/// build_edges, connect_components, then all-pairs hop counts and next hops by one BFS per
/// node. `log` (optional) receives one line per stage.
/// @throws std::invalid_argument for a bad configuration or an empty dataset.
template <ReachabilityModel M>
[[nodiscard]] ReachabilityGraph build_graph(
    const M& model, const EpisodeDataset& data, const GraphBuilderConfig& config,
    const std::function<void(const std::string&)>& log = {}) {
  using detail::Clock;
  using detail::seconds_since;
  using detail::seconds_text;
  config.validate();
  GOFRESH_EXPECTS(!data.empty(), "build_graph: the dataset has no episodes");
  ReachabilityGraph result;
  result.directed = config.directed;
  GraphBuildStats& stats = result.stats;
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };

  auto t0 = Clock::now();
  const auto emb = embed_states(model, data);
  stats.seconds_embed = seconds_since(t0);
  say(cat("embedded ", data.num_states(), " states in ", seconds_text(stats.seconds_embed)));

  t0 = Clock::now();
  auto sel = select_nodes(model, emb, config);
  const auto n = static_cast<Vertex>(sel.states.size());
  stats.states_scanned = sel.scanned;
  stats.nodes_replaced = sel.replaced;
  stats.seconds_nodes = seconds_since(t0);
  say(cat("selected ", n, " nodes from ", sel.scanned, " states (", sel.replaced,
          " replacements) in ", seconds_text(stats.seconds_nodes)));

  t0 = Clock::now();
  NearestNodes nn =
      nearest_nodes(model, emb, sel.embeddings, config.directed, config.nearest_candidates);
  stats.seconds_nearest = seconds_since(t0);
  say(cat("nearest nodes of ", data.num_states(), " states in ",
          seconds_text(stats.seconds_nearest)));

  if (config.trajectory_consistent) {
    t0 = Clock::now();
    const TrajectoryConsistency tc = make_trajectory_consistent(data, nn, sel.states);
    stats.states_reassigned = tc.states_reassigned;
    stats.seconds_nearest += seconds_since(t0);
    say(cat(tc.states_reassigned, " nearest nodes of ", tc.nodes_with_foreign_visits,
            " nodes moved to agree with their trajectories (", tc.passes, " passes) in ",
            seconds_text(seconds_since(t0))));
  }

  t0 = Clock::now();
  EdgeSet edges = build_edges(data, nn, n, config);
  stats.transitions_used = edges.transitions_used;
  stats.seconds_edges = seconds_since(t0);
  say(cat(edges.adjacency.num_edges(), " edges from ", edges.transitions_used, " transitions in ",
          seconds_text(stats.seconds_edges)));

  t0 = Clock::now();
  const Connection joined = connect_components(model, sel.embeddings, edges, config.directed);
  stats.components_before_connection = joined.components_before;
  stats.connecting_edges = joined.edges_added;
  stats.seconds_connect = seconds_since(t0);
  say(cat(joined.components_before, " strongly connected components joined with ",
          joined.edges_added, " edges in ", seconds_text(stats.seconds_connect)));

  // Freeze: payloads, CSR topology, provenance aligned with the CSR edge order.
  std::vector<MemoryNode> payload(static_cast<std::size_t>(n));
  for (Vertex v = 0; v < n; ++v) {
    auto& node = payload[static_cast<std::size_t>(v)];
    node.state = sel.states[static_cast<std::size_t>(v)];
    node.observation = data.observation(node.state);
    node.embedding = sel.embeddings.col(v).template cast<float>();
  }
  CSRGraph csr(edges.adjacency);
  EdgeProvenance& prov = result.provenance;
  prov.offsets.assign(static_cast<std::size_t>(csr.num_edges()) + 1, 0);
  prov.transitions.reserve(edges.records.size());
  const auto& records = edges.records;
  std::size_t r = 0;
  std::int64_t edge = 0;
  for (Vertex u = 0; u < n; ++u)
    for (const Vertex v : csr.out_edges(u)) {
      while (r < records.size() &&
             (records[r].from < u || (records[r].from == u && records[r].to < v)))
        ++r;
      while (r < records.size() && records[r].from == u && records[r].to == v)
        prov.transitions.push_back(records[r++].transition);
      prov.offsets[static_cast<std::size_t>(++edge)] =
          static_cast<std::int64_t>(prov.transitions.size());
    }
  edges = EdgeSet{};
  result.graph = Graph<MemoryNode, CSRGraph>(std::move(payload), std::move(csr));
  result.nn_out = std::move(nn.out);
  result.nn_in = std::move(nn.in);

  t0 = Clock::now();
  result.paths = ShortestPaths<ReachabilityGraph::Hop>(result.graph.topology());
  stats.seconds_paths = seconds_since(t0);
  say(cat("all-pairs shortest paths over ", n, " nodes in ", seconds_text(stats.seconds_paths)));
  return result;
}

}  // namespace gofresh

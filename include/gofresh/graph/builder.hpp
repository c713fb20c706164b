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

/// Graph construction settings. Defaults scan every state and every transition (the
/// reference subsamples 1% of each for the maze: node_ratio = edge_ratio = 0.01).
struct GraphBuilderConfig {
  Index capacity = 1000;
  NodeOverflow overflow = NodeOverflow::kReplaceRandom;
  double node_ratio = 1.0;  ///< fraction of states considered as nodes (Bernoulli per state)
  double edge_ratio = 1.0;  ///< fraction of transitions that create edges
  double threshold = 0.0;   ///< a node is "close" if its logit exceeds this (0 = sigmoid 0.5)
  bool directed = true;     ///< false: the undirected ablation (NN_in = NN_out, two-way edges)
  /// 0 (the paper's and the reference's rule): NN_out and NN_in are the argmax of R over all
  /// nodes. K > 0: the argmax over the K nodes nearest to the state in embedding space
  /// (Euclidean), which guards against a comparator that scores some distant pairs as
  /// reachable (see nearest_nodes).
  Index nearest_candidates = 0;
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
/// be non-metric, and a trained one can score a few far-apart pairs as reachable: on the
/// paper's U-maze data, 0.2% of the states get a nearest node out of reach (more than 6 units
/// away, mostly in another room, with logits of 1 to 3), all at embedding distances that no
/// correct assignment reaches, and each such assignment becomes a shortcut edge through a wall.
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

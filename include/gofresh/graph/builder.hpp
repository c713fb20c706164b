/// @file
/// Building the GO-FRESH graph memory from a dataset and a reachability model (paper
/// Algorithm 1; reference sections 2.5-2.10).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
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
  std::uint64_t seed = 0;   ///< subsampling and replacement draws

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    GOFRESH_EXPECTS(capacity >= 1 && capacity < 65535,
                    cat("GraphBuilderConfig: capacity must be in [1, 65534], got ", capacity));
    GOFRESH_EXPECTS(node_ratio > 0 && node_ratio <= 1,
                    cat("GraphBuilderConfig: node_ratio must be in (0, 1], got ", node_ratio));
    GOFRESH_EXPECTS(edge_ratio > 0 && edge_ratio <= 1,
                    cat("GraphBuilderConfig: edge_ratio must be in (0, 1], got ", edge_ratio));
  }
};

namespace detail {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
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
    StateKey k{e, {}, {}};
    if constexpr (kRanged) {
      k.out = prepared_->first_layer(e, Direction::kOut);
      k.in = prepared_->first_layer(e, Direction::kIn);
    }
    return k;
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

/// Builds the graph memory.
///
/// 1. Embeds every dataset state once.
/// 2. Node selection: scans states in dataset order (a `node_ratio` Bernoulli subsample) and
///    adds a state iff R(s -> n) <= threshold and R(n -> s) <= threshold for every current
///    node n (the first state always). The scan has sequential semantics but runs in parallel:
///    each chunk of states is tested against the nodes at the chunk's start (stopping at the
///    first close node), then resolved in order against the nodes the chunk itself added or
///    replaced, so the result is exactly that of the sequential scan, on any thread count.
/// 3. NN_out(s) = argmax_n R(s -> n) and NN_in(s) = argmax_n R(n -> s) for every state.
/// 4. Edges: per used transition (s_t, s_t+1), NN_in(s_t) -> NN_out(s_t),
///    NN_in(s_t+1) -> NN_out(s_t+1) and NN_in(s_t) -> NN_out(s_t+1), self-loops dropped, each
///    remembering the transitions that created it.
/// 5. Strong connectivity: while there is more than one strongly connected component, the
///    smallest (lowest label on ties) gets the single best-logit edge in or out of it (the
///    incoming one on ties), as the reference, with reachability by BFS instead of
///    Floyd-Warshall.
/// 6. All-pairs hop counts and next hops by one BFS per node.
///
/// `log` (optional) receives one line per stage.
/// @throws std::invalid_argument for a bad configuration, an empty dataset or a model whose
/// input size does not match the observations.
template <ReachabilityModel M>
[[nodiscard]] ReachabilityGraph build_graph(
    const M& model, const EpisodeDataset& data, const GraphBuilderConfig& config,
    const std::function<void(const std::string&)>& log = {}) {
  using S = typename M::scalar_type;
  using detail::Clock;
  config.validate();
  GOFRESH_EXPECTS(!data.empty(), "build_graph: the dataset has no episodes");
  ReachabilityGraph result;
  result.directed = config.directed;
  GraphBuildStats& stats = result.stats;
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };
  const Index num_states = data.num_states();
  const Rng base(config.seed);

  // 1. Embeddings, in chunks so any dataset size works.
  auto t0 = Clock::now();
  Matrix<S> emb;
  {
    constexpr Index kChunk = 1 << 16;
    for (Index b = 0; b < num_states; b += kChunk) {
      const Index n = std::min(kChunk, num_states - b);
      const Matrix<S> obs = data.observations().middleCols(b, n).template cast<S>();
      const Matrix<S> e = model.embed(obs);
      if (b == 0) emb.resize(e.rows(), num_states);
      emb.middleCols(b, n) = e;
    }
  }
  stats.seconds_embed = detail::seconds_since(t0);
  say(cat("embedded ", num_states, " states in ", stats.seconds_embed, " s"));

  // 2. Node selection.
  t0 = Clock::now();
  const auto threshold = static_cast<S>(config.threshold);
  std::vector<Index> node_state;          // dataset state of each node slot
  std::vector<std::uint32_t> generation;  // bumped when a slot is replaced
  Rng replace_rng = base.split(1);
  const Rng node_rng = base.split(2);
  constexpr Index kBlock = 256;  // nodes tested per early-exit step
  // Is embedding k close to a node of `nodes` (columns [0, count))? Returns a witness or -1.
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
  {
    Index chunk = 64;  // grows geometrically: early chunks add many nodes
    std::vector<Index> witness;
    std::vector<std::uint32_t> witness_generation;
    std::vector<char> considered;
    for (Index begin = 0; begin < num_states;
         begin += chunk, chunk = std::min<Index>(chunk * 2, 1 << 15)) {
      const Index end = std::min(num_states, begin + chunk);
      const Index count = static_cast<Index>(node_state.size());
      const Matrix<S> snapshot = nodes.leftCols(count);
      const detail::NodeScorer<M> scorer(model, snapshot);
      witness.assign(static_cast<std::size_t>(end - begin), -1);
      witness_generation.assign(witness.size(), 0);
      considered.assign(witness.size(), 0);
      // Subsampling draws: one stream per chunk of 4096 states, fixed by position.
      constexpr Index kDraw = 4096;
      for (Index s = begin; s < end; ++s) {
        if (config.node_ratio >= 1.0) {
          considered[static_cast<std::size_t>(s - begin)] = 1;
        } else {
          Rng r = node_rng.split(static_cast<std::uint64_t>(s / kDraw))
                      .split(static_cast<std::uint64_t>(s % kDraw));
          considered[static_cast<std::size_t>(s - begin)] = bernoulli(r, config.node_ratio) ? 1 : 0;
        }
      }
      if (count > 0) {
        parallel_for_chunks(end - begin, 512, [&](Index, Index b, Index e) {
          std::vector<S> scratch;
          Index hint = -1;
          for (Index i = b; i < e; ++i) {
            if (!considered[static_cast<std::size_t>(i)]) continue;
            const Vector<S> v = emb.col(begin + i);
            const Index w = close_to(scorer, v, count, hint, scratch);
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
        ++stats.states_scanned;
        const Index s = begin + i;
        const Index w = witness[static_cast<std::size_t>(i)];
        if (w >= 0 && generation[static_cast<std::size_t>(w)] ==
                          witness_generation[static_cast<std::size_t>(i)])
          continue;  // its witness is still a node: not novel
        const Vector<S> v = emb.col(s);
        bool novel;
        if (w >= 0) {
          // The witness was replaced: test against all current nodes.
          const Matrix<S> now = nodes.leftCols(static_cast<Index>(node_state.size()));
          const detail::NodeScorer<M> full(model, now);
          novel = close_to(full, v, now.cols(), -1, scratch) < 0;
        } else if (!changed.empty()) {
          Matrix<S> fresh(nodes.rows(), static_cast<Index>(changed.size()));
          for (std::size_t k = 0; k < changed.size(); ++k)
            fresh.col(static_cast<Index>(k)) = nodes.col(changed[k]);
          const detail::NodeScorer<M> partial(model, fresh);
          novel = close_to(partial, v, fresh.cols(), -1, scratch) < 0;
        } else {
          novel = true;
        }
        if (!novel) continue;
        Index slot;
        if (static_cast<Index>(node_state.size()) < config.capacity) {
          slot = static_cast<Index>(node_state.size());
          node_state.push_back(s);
          generation.push_back(0);
        } else if (config.overflow == NodeOverflow::kReplaceRandom) {
          slot = uniform_int(replace_rng, 0, config.capacity - 1);
          node_state[static_cast<std::size_t>(slot)] = s;
          ++generation[static_cast<std::size_t>(slot)];
          ++stats.nodes_replaced;
        } else {
          continue;
        }
        nodes.col(slot) = v;
        if (std::find(changed.begin(), changed.end(), slot) == changed.end())
          changed.push_back(slot);
      }
    }
  }
  const auto n = static_cast<Vertex>(node_state.size());
  nodes.conservativeResize(Eigen::NoChange, n);
  stats.seconds_nodes = detail::seconds_since(t0);
  say(cat("selected ", n, " nodes from ", stats.states_scanned, " states (", stats.nodes_replaced,
          " replacements) in ", stats.seconds_nodes, " s"));

  // 3. Nearest nodes of every state.
  t0 = Clock::now();
  result.nn_out.resize(static_cast<std::size_t>(num_states));
  result.nn_in.resize(static_cast<std::size_t>(num_states));
  {
    const detail::NodeScorer<M> scorer(model, nodes);
    parallel_for_chunks(num_states, 2048, [&](Index, Index b, Index e) {
      std::vector<S> out(static_cast<std::size_t>(n));
      for (Index s = b; s < e; ++s) {
        const auto key = scorer.key(emb.col(s));
        for (const Direction d : {Direction::kOut, Direction::kIn}) {
          if (!config.directed && d == Direction::kIn) break;
          scorer.range(key, d, 0, n, out.data());
          const auto best = std::max_element(out.begin(), out.end()) - out.begin();
          (d == Direction::kOut ? result.nn_out : result.nn_in)[static_cast<std::size_t>(s)] =
              static_cast<Vertex>(best);
        }
      }
    });
    if (!config.directed) result.nn_in = result.nn_out;
  }
  stats.seconds_nearest = detail::seconds_since(t0);
  say(cat("nearest nodes of ", num_states, " states in ", stats.seconds_nearest, " s"));

  // 4. Edges with provenance: (from, to, transition), gathered per chunk, then bucketed by
  // `from` and sorted, which keeps the result independent of the thread count.
  t0 = Clock::now();
  struct EdgeRecord {
    Vertex from, to;
    std::int64_t transition;
  };
  const Index num_transitions = data.num_transitions();
  constexpr Index kEdgeChunk = 1 << 15;
  const Index edge_chunks = (num_transitions + kEdgeChunk - 1) / kEdgeChunk;
  std::vector<std::vector<EdgeRecord>> per_chunk(static_cast<std::size_t>(edge_chunks));
  std::vector<Index> used(static_cast<std::size_t>(edge_chunks), 0);
  const Rng edge_rng = base.split(3);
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
        add(result.nn_in[s0], result.nn_out[s0]);
        add(result.nn_in[s1], result.nn_out[s1]);
        add(result.nn_in[s0], result.nn_out[s1]);
      } else {
        add(result.nn_out[s0], result.nn_out[s1]);
        add(result.nn_out[s1], result.nn_out[s0]);
      }
    }
  });
  for (const Index u : used) stats.transitions_used += u;
  // Bucket by `from`, then sort each bucket by (to, transition).
  std::vector<std::int64_t> bucket(static_cast<std::size_t>(n) + 1, 0);
  for (const auto& chunk : per_chunk)
    for (const auto& r : chunk) ++bucket[static_cast<std::size_t>(r.from) + 1];
  for (std::size_t i = 1; i < bucket.size(); ++i) bucket[i] += bucket[i - 1];
  std::vector<EdgeRecord> records(static_cast<std::size_t>(bucket.back()));
  {
    std::vector<std::int64_t> fill(bucket.begin(), bucket.end() - 1);
    for (auto& chunk : per_chunk) {
      for (const auto& r : chunk)
        records[static_cast<std::size_t>(fill[static_cast<std::size_t>(r.from)]++)] = r;
      std::vector<EdgeRecord>().swap(chunk);
    }
  }
  parallel_for(n, [&](Index u) {
    std::sort(records.begin() + bucket[static_cast<std::size_t>(u)],
              records.begin() + bucket[static_cast<std::size_t>(u) + 1],
              [](const EdgeRecord& a, const EdgeRecord& b) {
                return a.to != b.to ? a.to < b.to : a.transition < b.transition;
              });
  });
  AdjacencyList adjacency(n), reverse(n);
  for (std::size_t i = 0; i < records.size(); ++i)
    if (i == 0 || records[i].from != records[i - 1].from || records[i].to != records[i - 1].to) {
      adjacency.add_edge(records[i].from, records[i].to);
      reverse.add_edge(records[i].to, records[i].from);
    }
  stats.seconds_edges = detail::seconds_since(t0);
  say(cat(adjacency.num_edges(), " edges from ", stats.transitions_used, " transitions in ",
          stats.seconds_edges, " s"));

  // 5. Strong connectivity.
  t0 = Clock::now();
  {
    const NodeQuery<M> query(model, nodes);
    RowVector<S> scores;
    bool first = true;
    while (n > 1) {
      // Undirected graphs have two-way edges, so their SCCs are the connected components.
      const Components comps = strongly_connected_components(adjacency);
      if (first) stats.components_before_connection = comps.count;
      first = false;
      if (comps.count <= 1) break;
      std::vector<Index> size(static_cast<std::size_t>(comps.count), 0);
      for (const Vertex l : comps.label) ++size[static_cast<std::size_t>(l)];
      const auto smallest =
          static_cast<Vertex>(std::min_element(size.begin(), size.end()) - size.begin());
      std::vector<Vertex> members;
      for (Vertex v = 0; v < n; ++v)
        if (comps.label[static_cast<std::size_t>(v)] == smallest) members.push_back(v);
      const std::vector<char> reach_out = reachable_from(adjacency, members.front());
      const std::vector<char> reach_in = reachable_from(reverse, members.front());
      struct Candidate {
        S logit = -std::numeric_limits<S>::infinity();
        Vertex from = -1, to = -1;
      } best_out, best_in;
      for (const Vertex c : members) {
        query.logits(nodes.col(c), Direction::kOut, scores);
        for (Vertex m = 0; m < n; ++m)
          if (!reach_out[static_cast<std::size_t>(m)] && scores(m) > best_out.logit)
            best_out = {scores(m), c, m};
        if (!config.directed) continue;
        query.logits(nodes.col(c), Direction::kIn, scores);
        for (Vertex m = 0; m < n; ++m)
          if (!reach_in[static_cast<std::size_t>(m)] && scores(m) > best_in.logit)
            best_in = {scores(m), m, c};
      }
      if (!config.directed) {
        adjacency.add_edge(best_out.from, best_out.to);
        adjacency.add_edge(best_out.to, best_out.from);
        reverse.add_edge(best_out.to, best_out.from);
        reverse.add_edge(best_out.from, best_out.to);
        stats.connecting_edges += 2;
        continue;
      }
      const Candidate& pick =
          best_in.from >= 0 && best_in.logit >= best_out.logit ? best_in : best_out;
      GOFRESH_ASSERT(pick.from >= 0);
      adjacency.add_edge(pick.from, pick.to);
      reverse.add_edge(pick.to, pick.from);
      ++stats.connecting_edges;
    }
    if (n == 1) stats.components_before_connection = 1;
  }
  stats.seconds_connect = detail::seconds_since(t0);
  say(cat(stats.components_before_connection, " strongly connected components joined with ",
          stats.connecting_edges, " edges in ", stats.seconds_connect, " s"));

  // Freeze: nodes, CSR topology, provenance aligned with the CSR edge order.
  std::vector<MemoryNode> payload(static_cast<std::size_t>(n));
  for (Vertex v = 0; v < n; ++v) {
    auto& node = payload[static_cast<std::size_t>(v)];
    node.state = node_state[static_cast<std::size_t>(v)];
    node.observation = data.observation(node.state);
    node.embedding = nodes.col(v).template cast<float>();
  }
  CSRGraph csr(adjacency);
  EdgeProvenance& prov = result.provenance;
  prov.offsets.assign(static_cast<std::size_t>(csr.num_edges()) + 1, 0);
  prov.transitions.reserve(records.size());
  {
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
  }
  std::vector<EdgeRecord>().swap(records);
  result.graph = Graph<MemoryNode, CSRGraph>(std::move(payload), std::move(csr));

  // 6. All-pairs shortest paths.
  t0 = Clock::now();
  result.paths = ShortestPaths<ReachabilityGraph::Hop>(result.graph.topology());
  stats.seconds_paths = detail::seconds_since(t0);
  say(cat("all-pairs shortest paths over ", n, " nodes in ", stats.seconds_paths, " s"));
  return result;
}

}  // namespace gofresh

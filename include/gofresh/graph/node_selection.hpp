/// @file
/// Node selection, the first stage of the graph memory: the dataset states that become nodes
/// (paper Algorithm 1; RNetMemory.build in go_fresh/rnet/memory.py of facebookresearch/go-fresh).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/builder_config.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"

namespace gofresh {

/// Nodes chosen by select_nodes.
template <Scalar S>
struct NodeSelection {
  std::vector<Index> states;     ///< dataset state of each node
  Matrix<S> embeddings;          ///< one column per node
  Index scanned = 0;             ///< states considered (after subsampling)
  Index replaced = 0;            ///< overwrites of full-memory slots
  Index first_replacement = -1;  ///< the dataset state that first replaced a node (-1: none)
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
  // Is e close to one of the scorer's first `count` nodes (those not marked in `skip`, when
  // given)? Returns a witness or -1.
  auto close_to = [&](const NodeQuery<M>& scorer, const Vector<S>& e, Index count, Index hint,
                      std::vector<S>& scratch, const std::vector<char>* skip = nullptr) -> Index {
    const auto key = scorer.key(e);
    scratch.resize(static_cast<std::size_t>(kBlock));
    auto test = [&](Index b, Index end) -> Index {
      for (const Direction d : {Direction::kOut, Direction::kIn}) {
        if (!config.directed && d == Direction::kIn) continue;
        scorer.logits_range(key, d, b, end, scratch.data());
        for (Index i = 0; i < end - b; ++i)
          if (scratch[static_cast<std::size_t>(i)] > threshold &&
              (skip == nullptr || !(*skip)[static_cast<std::size_t>(b + i)]))
            return b + i;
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
  // Chunks grow geometrically: the first ones add many nodes. Once the memory is full they stay
  // short (kFullChunk): most novel states then replace a node, and every state of a chunk is
  // checked in order against the nodes its chunk changed, a set that grows with the chunk.
  constexpr Index kFullChunk = 512;
  for (Index begin = 0, chunk = 64; begin < num_states;) {
    if (static_cast<Index>(sel.states.size()) >= config.capacity)
      chunk = std::min(chunk, kFullChunk);
    const Index end = std::min(num_states, begin + chunk);
    const auto count = static_cast<Index>(sel.states.size());
    const Matrix<S> snapshot = nodes.leftCols(count);
    const NodeQuery<M> scorer(model, snapshot);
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
    // Resolve in order against what this chunk changed. The current nodes are the snapshot's
    // unchanged slots plus the changed slots' new states; the changed ones are scored by a query
    // built when needed and dropped at every slot write.
    std::vector<Index> changed;  // slots added or replaced during this chunk
    std::vector<char> is_changed(static_cast<std::size_t>(count), 0);  // snapshot slots
    std::optional<NodeQuery<M>> fresh;
    std::vector<S> scratch;
    auto close_to_changed = [&](const Vector<S>& v) {
      if (changed.empty()) return false;
      if (!fresh) {
        Matrix<S> m(nodes.rows(), static_cast<Index>(changed.size()));
        for (std::size_t k = 0; k < changed.size(); ++k)
          m.col(static_cast<Index>(k)) = nodes.col(changed[k]);
        fresh.emplace(model, std::move(m));
      }
      return close_to(*fresh, v, fresh->num_nodes(), -1, scratch) >= 0;
    };
    for (Index i = 0; i < end - begin; ++i) {
      if (!considered[static_cast<std::size_t>(i)]) continue;
      ++sel.scanned;
      const Index w = witness[static_cast<std::size_t>(i)];
      if (w >= 0 && generation[static_cast<std::size_t>(w)] ==
                        witness_generation[static_cast<std::size_t>(i)])
        continue;  // its witness is still a node: not novel
      const Vector<S> v = emb.col(begin + i);
      // A replaced witness: another unchanged snapshot node may still be close.
      bool novel = w < 0 || close_to(scorer, v, count, -1, scratch, &is_changed) < 0;
      novel = novel && !close_to_changed(v);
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
        if (sel.replaced == 1) sel.first_replacement = begin + i;
      } else {
        continue;
      }
      nodes.col(slot) = v;
      fresh.reset();
      if (std::find(changed.begin(), changed.end(), slot) == changed.end()) {
        changed.push_back(slot);
        if (slot < count) is_changed[static_cast<std::size_t>(slot)] = 1;
      }
    }
    begin = end;
    chunk = std::min<Index>(chunk * 2, Index{1} << 15);
  }
  nodes.conservativeResize(Eigen::NoChange, static_cast<Index>(sel.states.size()));
  sel.embeddings = std::move(nodes);
  return sel;
}

}  // namespace gofresh

/// @file
/// The ReachabilityModel concept: what the graph builder and the reward need from an RNet.
#pragma once

#include <concepts>

#include "gofresh/core/types.hpp"

namespace gofresh {

/// Direction of a one-against-many reachability query.
enum class Direction {
  kOut,  ///< R(state -> node): the node is reachable from the state
  kIn,   ///< R(node -> state): the state is reachable from the node
};

/// A learned (or hand-made) directed reachability score between states.
///
/// `embed(states)` maps a batch of observations (`obs_dim x n`, one per column; the model
/// picks the dimensions it uses) to embeddings (`embedding_dim x n`). `logits(from, to)` scores
/// each column pair: entry i is the logit of "to_i is reachable from from_i", positive meaning
/// more likely than not. The score need not be symmetric.
///
/// Semantic requirements: both calls are const, deterministic and thread-safe (the graph
/// builder calls them from several threads at once), and `logits` depends on each column pair
/// alone, not on the rest of the batch (inference mode: no batch statistics).
template <class M>
concept ReachabilityModel = requires(const M& model, const Matrix<typename M::scalar_type>& x) {
  typename M::scalar_type;
  requires Scalar<typename M::scalar_type>;
  { model.embed(x) } -> std::convertible_to<Matrix<typename M::scalar_type>>;
  { model.logits(x, x) } -> std::convertible_to<RowVector<typename M::scalar_type>>;
};

/// A ReachabilityModel with a fast one-against-many query: `prepare_nodes(node_embeddings)`
/// returns an object whose `logits(embedding, direction, out)` fills `out` (1 x num_nodes)
/// with R(embedding -> node) for Direction::kOut or R(node -> embedding) for Direction::kIn,
/// equal (up to rounding) to the generic path through `logits`.
template <class M>
concept FastReachabilityModel = ReachabilityModel<M> &&
    requires(const M& model, const Matrix<typename M::scalar_type>& nodes,
             const Vector<typename M::scalar_type>& e, RowVector<typename M::scalar_type>& out) {
  model.prepare_nodes(nodes);
  model.prepare_nodes(nodes).logits(e, Direction::kOut, out);
};

}  // namespace gofresh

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

/// A ReachabilityModel with a fast one-against-many query, through a few named hooks:
/// `prepare_nodes(node_embeddings)` returns an object (kept for the nodes' lifetime) with
///
/// - `state_key(e, direction)`: what the model precomputes of one state's embedding for a
///   direction (for the built-in FoldedRNet, the first comparator layer's share of the state);
/// - `logits_range(key, direction, begin, end, out)`: writes out[0 .. end - begin) = the logits
///   against nodes [begin, end): R(e -> node) for Direction::kOut, R(node -> e) for kIn.
///
/// Semantic requirements: the logits equal (up to rounding) those of the generic path through
/// `logits`; both hooks are const and thread-safe. NodeQuery, the graph builder and the
/// planner take this path for every model that offers it and the generic one otherwise.
template <class M>
concept FastReachabilityModel = ReachabilityModel<M> &&
    requires(const M& model, const Matrix<typename M::scalar_type>& nodes,
             const Vector<typename M::scalar_type>& e, typename M::scalar_type* out) {
  model.prepare_nodes(nodes);
  {
    model.prepare_nodes(nodes).state_key(e, Direction::kOut)
    } -> std::convertible_to<Vector<typename M::scalar_type>>;
  model.prepare_nodes(nodes).logits_range(model.prepare_nodes(nodes).state_key(e, Direction::kOut),
                                          Direction::kOut, Index{0}, Index{1}, out);
};

}  // namespace gofresh

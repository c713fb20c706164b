/// @file
/// The ReachabilityModel concept: what the graph builder and the reward need from an RNet.
#pragma once

#include <concepts>
#include <type_traits>
#include <utility>

#include "gofresh/core/types.hpp"

namespace gofresh {

/// Direction of a one-against-many reachability query.
enum class Direction {
  kOut,  ///< R(state -> node): the node is reachable from the state
  kIn,   ///< R(node -> state): the state is reachable from the node
};

namespace detail {

/// The scalar of an Eigen expression type (void for anything else).
template <class T>
struct scalar_of {
  using type = void;
};
template <class T>
requires requires { typename std::remove_cvref_t<T>::Scalar; }
struct scalar_of<T> {
  using type = typename std::remove_cvref_t<T>::Scalar;
};

}  // namespace detail

/// A learned (or hand-made) directed reachability score between states.
///
/// `embed(states)` maps a batch of observations (`obs_dim x n`, one per column; the model
/// picks the dimensions it uses) to embeddings (`embedding_dim x n`). `logits(from, to)` scores
/// each column pair of *embeddings* (what `embed` returned, not observations): entry i is the
/// logit of "to_i is reachable from from_i", positive meaning more likely than not. The score
/// need not be symmetric. Both take and return matrices of `scalar_type` (float or double).
///
/// Semantic requirements: both calls are const, deterministic and thread-safe (the graph
/// builder calls them from several threads at once), and `logits` depends on each column pair
/// alone, not on the rest of the batch (inference mode: no batch statistics).
///
/// To see which requirement a model misses, first in the compiler's output:
/// `static_assert(gofresh::check_reachability_model<MyModel>());`.
template <class M>
concept ReachabilityModel = requires(const M& model, const Matrix<typename M::scalar_type>& x) {
  typename M::scalar_type;
  requires Scalar<typename M::scalar_type>;
  { model.embed(x) } -> std::convertible_to<Matrix<typename M::scalar_type>>;
  { model.logits(x, x) } -> std::convertible_to<RowVector<typename M::scalar_type>>;
  // Matrices of another scalar convert silently in the checks above and fail deep inside.
  requires std::same_as < typename detail::scalar_of<decltype(model.embed(x))>::type,
  typename M::scalar_type > ;
  requires std::same_as < typename detail::scalar_of<decltype(model.logits(x, x))>::type,
  typename M::scalar_type > ;
};

/// Checks `M` against ReachabilityModel one requirement at a time, each failure a
/// static_assert that names what is missing; true when all hold.
template <class M>
constexpr bool check_reachability_model() {
  constexpr bool has_scalar = requires { typename M::scalar_type; };
  static_assert(has_scalar, "ReachabilityModel: M::scalar_type is missing (float or double)");
  if constexpr (has_scalar) {
    using S = typename M::scalar_type;
    static_assert(Scalar<S>, "ReachabilityModel: M::scalar_type must be float or double");
    constexpr bool embeds = requires(const M& m, const Matrix<S>& x) { m.embed(x); };
    static_assert(embeds,
                  "ReachabilityModel: embed(states) must be a const member function taking "
                  "Matrix<scalar_type> (obs_dim x n observations)");
    constexpr bool scores = requires(const M& m, const Matrix<S>& x) { m.logits(x, x); };
    static_assert(scores,
                  "ReachabilityModel: logits(from, to) must be a const member function taking two "
                  "Matrix<scalar_type> of embeddings (embedding_dim x n, what embed returns)");
    if constexpr (embeds && scores) {
      using E = decltype(std::declval<const M&>().embed(std::declval<const Matrix<S>&>()));
      using L = decltype(std::declval<const M&>().logits(std::declval<const Matrix<S>&>(),
                                                         std::declval<const Matrix<S>&>()));
      static_assert(std::same_as<typename detail::scalar_of<E>::type, S>,
                    "ReachabilityModel: embed must return a matrix of scalar_type (its scalar "
                    "differs)");
      static_assert(std::same_as<typename detail::scalar_of<L>::type, S>,
                    "ReachabilityModel: logits must return RowVector<scalar_type> (its scalar "
                    "differs: does it take or return matrices of another scalar?)");
      static_assert(std::convertible_to<L, RowVector<S>>,
                    "ReachabilityModel: logits must return a row vector, one logit per pair");
    }
  }
  return ReachabilityModel<M>;
}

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

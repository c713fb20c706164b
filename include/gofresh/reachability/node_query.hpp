/// @file
/// One-against-many reachability queries against a fixed set of node embeddings.
#pragma once

#include <algorithm>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/reachability/concepts.hpp"

namespace gofresh {

namespace detail {

template <class M>
concept OffersPreparedNodes = requires(const M& model, const Matrix<typename M::scalar_type>& n) {
  model.prepare_nodes(n);
};

template <class M, bool Fast = FastReachabilityModel<M>>
struct PreparedNodes {
  using type = int;  // unused: generic models have no prepared form
};
template <class M>
struct PreparedNodes<M, true> {
  using type = decltype(std::declval<const M&>().prepare_nodes(
      std::declval<const Matrix<typename M::scalar_type>&>()));
};

}  // namespace detail

/// Scores one state against the nodes, in either direction, through the model's fast path
/// (FastReachabilityModel) when it has one and through batched `logits` calls otherwise. The
/// one scorer of the library: the graph builder, the relabelers' node lookups and the planner
/// use it. Const and thread-safe: one NodeQuery serves all threads.
template <ReachabilityModel M>
class NodeQuery {
 public:
  using scalar_type = typename M::scalar_type;
  using S = scalar_type;
  /// Whether queries take the model's fast path.
  static constexpr bool kFast = FastReachabilityModel<M>;
  // A model that means to offer the fast path but misspells a hook must not silently get the
  // slow one.
  static_assert(kFast || !detail::OffersPreparedNodes<M>,
                "the model has prepare_nodes(), but its result lacks state_key(e, direction) "
                "-> Vector or logits_range(key, direction, begin, end, out): see "
                "FastReachabilityModel");

  /// What a query keeps of one state: its keys per direction (fast path) or its embedding.
  struct StateKey {
    Vector<S> e, out, in;
  };

  /// `nodes` holds one node embedding per column. The model must outlive the query.
  NodeQuery(const M& model, Matrix<S> nodes) : model_(&model), nodes_(std::move(nodes)) {
    if constexpr (kFast) prepared_.emplace(model.prepare_nodes(nodes_));
  }

  [[nodiscard]] Index num_nodes() const noexcept { return nodes_.cols(); }
  [[nodiscard]] const Matrix<S>& nodes() const noexcept { return nodes_; }

  /// Fills `key` for the embedding `e` (reusing its storage).
  template <class Derived>
  void key_into(const Eigen::MatrixBase<Derived>& e, StateKey& key) const {
    GOFRESH_EXPECTS(e.size() == nodes_.rows(), cat("NodeQuery: embedding has ", e.size(),
                                                   " entries, nodes have ", nodes_.rows()));
    if constexpr (kFast) {
      key.out = prepared_->state_key(e.derived().template cast<S>(), Direction::kOut);
      key.in = prepared_->state_key(e.derived().template cast<S>(), Direction::kIn);
    } else {
      // Entry by entry: a vectorised copy of a small fixed-size argument trips GCC's bounds
      // analysis.
      key.e.resize(e.size());
      for (Index i = 0; i < e.size(); ++i) key.e(i) = static_cast<S>(e(i));
    }
  }
  template <class Derived>
  [[nodiscard]] StateKey key(const Eigen::MatrixBase<Derived>& e) const {
    StateKey k;
    key_into(e, k);
    return k;
  }

  /// out[0 .. end - begin) = the logits of the keyed state against nodes [begin, end).
  void logits_range(const StateKey& key, Direction direction, Index begin, Index end,
                    S* out) const {
    if constexpr (kFast) {
      prepared_->logits_range(direction == Direction::kOut ? key.out : key.in, direction, begin,
                              end, out);
    } else {
      const Index len = end - begin;
      const Matrix<S> repeated = key.e.replicate(1, len);
      const auto block = nodes_.middleCols(begin, len);
      const RowVector<S> l = direction == Direction::kOut
                                 ? RowVector<S>(model_->logits(repeated, block))
                                 : RowVector<S>(model_->logits(block, repeated));
      std::copy(l.data(), l.data() + len, out);
    }
  }

  /// Fills `out` (resized to 1 x num_nodes) with the logits of `e` against every node.
  template <class Derived>
  void logits(const Eigen::MatrixBase<Derived>& e, Direction direction, RowVector<S>& out) const {
    const StateKey k = key(e);
    out.resize(num_nodes());
    logits_range(k, direction, 0, num_nodes(), out.data());
  }

  /// The generic path: the query embedding is replicated against all nodes and scored by
  /// `model.logits`. Available for every model (the fast path is checked against it).
  template <class Derived>
  void generic_logits(const Eigen::MatrixBase<Derived>& e, Direction direction,
                      RowVector<S>& out) const {
    const Matrix<S> repeated = e.derived().template cast<S>().replicate(1, nodes_.cols());
    out = direction == Direction::kOut ? RowVector<S>(model_->logits(repeated, nodes_))
                                       : RowVector<S>(model_->logits(nodes_, repeated));
  }

  /// The best node for `e`: argmax of the logits (the lowest index on ties) and its logit.
  template <class Derived>
  [[nodiscard]] std::pair<Index, S> best(const Eigen::MatrixBase<Derived>& e, Direction direction,
                                         RowVector<S>& scratch) const {
    logits(e, direction, scratch);
    Index arg = 0;
    const S value = num_nodes() > 0 ? scratch.maxCoeff(&arg) : -std::numeric_limits<S>::infinity();
    return {arg, value};
  }

 private:
  using Prepared = typename detail::PreparedNodes<M>::type;
  const M* model_;
  Matrix<S> nodes_;
  std::optional<Prepared> prepared_;
};

}  // namespace gofresh

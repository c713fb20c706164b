/// @file
/// One-against-many reachability queries against a fixed set of node embeddings.
#pragma once

#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/reachability/concepts.hpp"

namespace gofresh {

namespace detail {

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

/// Scores one state against every node, in either direction, through the model's fast path
/// when it has one (FastReachabilityModel) and through batched `logits` calls otherwise.
/// Const and thread-safe: one NodeQuery serves all threads.
template <ReachabilityModel M>
class NodeQuery {
 public:
  using scalar_type = typename M::scalar_type;
  using S = scalar_type;

  /// `nodes` holds one node embedding per column. The model must outlive the query.
  NodeQuery(const M& model, Matrix<S> nodes) : model_(&model), nodes_(std::move(nodes)) {
    if constexpr (FastReachabilityModel<M>) prepared_.emplace(model.prepare_nodes(nodes_));
  }

  [[nodiscard]] Index num_nodes() const noexcept { return nodes_.cols(); }
  [[nodiscard]] const Matrix<S>& nodes() const noexcept { return nodes_; }

  /// Fills `out` (resized to 1 x num_nodes) with the logits of `e` against every node.
  template <class Derived>
  void logits(const Eigen::MatrixBase<Derived>& e, Direction direction, RowVector<S>& out) const {
    GOFRESH_EXPECTS(e.size() == nodes_.rows(), cat("NodeQuery: embedding has ", e.size(),
                                                   " entries, nodes have ", nodes_.rows()));
    if constexpr (FastReachabilityModel<M>) {
      prepared_->logits(Vector<S>(e), direction, out);
    } else {
      generic_logits(e, direction, out);
    }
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

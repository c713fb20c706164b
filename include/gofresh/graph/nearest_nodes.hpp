/// @file
/// NN_out and NN_in of every dataset state: the nodes a state reaches and is reached from
/// (RNetMemory.compute_NN in go_fresh/rnet/memory.py of facebookresearch/go-fresh),
/// optionally among its nearest embeddings.
#pragma once

#include <algorithm>
#include <limits>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"

namespace gofresh {

namespace detail {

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

}  // namespace detail

/// Nearest nodes of every state (NN_in equals NN_out in the undirected case).
struct NearestNodes {
  std::vector<Vertex> out;  ///< argmax_n R(s -> n)
  std::vector<Vertex> in;   ///< argmax_n R(n -> s)
};

/// The builder's rule for the node of one embedding: the argmax of R over the `candidates`
/// nodes nearest to it in embedding space (all nodes at the K-th distance included; every node
/// for 0), the first maximum on ties. One chooser serves the builder (every dataset state) and
/// the planner (new states); it is const and thread-safe, each thread with its own Scratch.
template <ReachabilityModel M>
class NodeChooser {
 public:
  using S = typename M::scalar_type;

  /// Per-thread working memory.
  struct Scratch {
    typename NodeQuery<M>::StateKey key;
    RowVector<S> logits;
    Vector<S> dist;
    std::vector<S> smallest;
  };

  /// @throws std::invalid_argument without nodes or for negative candidates.
  NodeChooser(const M& model, const Matrix<S>& nodes, Index candidates)
      : query_(model, nodes), candidates_(candidates) {
    GOFRESH_EXPECTS(nodes.cols() >= 1, "nearest_nodes: there are no nodes");
    GOFRESH_EXPECTS(candidates >= 0,
                    cat("nearest_nodes: candidates must be >= 0, got ", candidates));
    restrict_ = candidates > 0 && candidates < nodes.cols();
    if (restrict_) {
      nodes_t_ = nodes.transpose();
      node_sq_ = nodes.colwise().squaredNorm().transpose();
    }
  }

  [[nodiscard]] const NodeQuery<M>& query() const noexcept { return query_; }

  /// NN_out of `e` and, if `directed`, NN_in (else `in` is left as it is).
  template <class Derived>
  void choose(const Eigen::MatrixBase<Derived>& e, bool directed, Vertex& out, Vertex& in,
              Scratch& s) const {
    const S radius = prepare(e, s);
    out = best(Direction::kOut, radius, s);
    if (directed) in = best(Direction::kIn, radius, s);
  }

  /// The node of `e` in one direction: NN_out for kOut, NN_in for kIn.
  template <class Derived>
  [[nodiscard]] Vertex choose(const Eigen::MatrixBase<Derived>& e, Direction direction,
                              Scratch& s) const {
    const S radius = prepare(e, s);
    return best(direction, radius, s);
  }

  /// The node of `e` in one direction by the same rule, among the nodes v with allowed[v] != 0
  /// only (the K nearest of those); -1 if none is allowed.
  /// @throws std::invalid_argument if `allowed` does not have one entry per node.
  template <class Derived>
  [[nodiscard]] Vertex choose_among(const Eigen::MatrixBase<Derived>& e, Direction direction,
                                    std::span<const char> allowed, Scratch& s) const {
    const Index n = query_.num_nodes();
    GOFRESH_EXPECTS(
        static_cast<Index>(allowed.size()) == n,
        cat("NodeChooser::choose_among: ", allowed.size(), " entries for ", n, " nodes"));
    if (std::find_if(allowed.begin(), allowed.end(), [](char a) { return a != 0; }) ==
        allowed.end())
      return -1;
    const S radius = prepare(e, s, allowed);
    return best(direction, radius, s, allowed);
  }

 private:
  // Keys `e` and, with candidates, measures its distances to the nodes (infinite to those not
  // `allowed`, when given); returns the K-th smallest (the candidates' radius).
  template <class Derived>
  S prepare(const Eigen::MatrixBase<Derived>& e, Scratch& s,
            std::span<const char> allowed = {}) const {
    query_.key_into(e, s.key);
    if (!restrict_) return 0;
    // Squared distances up to the state's own norm, which does not change their order.
    s.dist.noalias() = nodes_t_ * e.derived().template cast<S>();
    s.dist = node_sq_ - S(2) * s.dist;
    for (std::size_t v = 0; v < allowed.size(); ++v)
      if (!allowed[v]) s.dist(static_cast<Index>(v)) = std::numeric_limits<S>::infinity();
    return detail::kth_smallest(s.dist, candidates_, s.smallest);
  }

  // The argmax of the logits in `d` over the candidates (the first maximum), among the
  // `allowed` nodes when given.
  Vertex best(Direction d, S radius, Scratch& s, std::span<const char> allowed = {}) const {
    constexpr S kInf = std::numeric_limits<S>::infinity();
    const Index n = query_.num_nodes();
    s.logits.resize(n);
    query_.logits_range(s.key, d, 0, n, s.logits.data());
    for (std::size_t v = 0; v < allowed.size(); ++v)
      if (!allowed[v]) s.logits(static_cast<Index>(v)) = -kInf;
    if (restrict_) s.logits = (s.dist.transpose().array() <= radius).select(s.logits, -kInf);
    // First maximum: a vectorised max, then a scan for its first position (Eigen's
    // maxCoeff(&index) and std::max_element are scalar, several times slower).
    const S top = s.logits.maxCoeff();
    Index arg = 0;
    while (arg + 1 < n && !(s.logits(arg) >= top)) ++arg;
    return static_cast<Vertex>(arg);
  }

  NodeQuery<M> query_;
  Index candidates_;
  bool restrict_ = false;
  Matrix<S> nodes_t_;
  Vector<S> node_sq_;
};

/// NN_out(s) = argmax_n R(s -> n) and NN_in(s) = argmax_n R(n -> s) for every embedding,
/// through the model's fast path when it has one, in parallel chunks (memory stays bounded:
/// one row of logits per thread).
///
/// With `candidates` = K > 0 the argmax runs over the K nodes nearest to the state in
/// embedding space only (all nodes at the K-th distance included; see NodeChooser). A
/// comparator is free to be non-metric, and a trained one can score some far-apart pairs as
/// reachable ("the same spot of another room with a similar heading"); each such assignment
/// becomes a shortcut edge through a wall. Such nodes are rarely among the state's nearest
/// embeddings (examples/README.md, "The graph memory"). K = 1 is the nearest embedding alone
/// (NN_in then equals NN_out); K = 2 keeps a directed choice between the two nearest.
template <ReachabilityModel M>
[[nodiscard]] NearestNodes nearest_nodes(const M& model, const Matrix<typename M::scalar_type>& emb,
                                         const Matrix<typename M::scalar_type>& nodes,
                                         bool directed = true, Index candidates = 0) {
  const NodeChooser<M> chooser(model, nodes, candidates);
  const Index num_states = emb.cols();
  NearestNodes nn;
  nn.out.resize(static_cast<std::size_t>(num_states));
  nn.in.resize(static_cast<std::size_t>(num_states));
  parallel_for_chunks(num_states, 2048, [&](Index, Index b, Index e) {
    typename NodeChooser<M>::Scratch scratch;
    for (Index s = b; s < e; ++s) {
      const auto i = static_cast<std::size_t>(s);
      chooser.choose(emb.col(s), directed, nn.out[i], nn.in[i], scratch);
    }
  });
  if (!directed) nn.in = nn.out;
  return nn;
}

}  // namespace gofresh

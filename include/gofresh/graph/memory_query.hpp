/// @file
/// Queries of the graph memory for states it has never seen (a robot's live observation): the
/// nearest nodes in each direction, hops and the path between two states.
#pragma once

#include <optional>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/nearest_nodes.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/reachability/concepts.hpp"

namespace gofresh {

/// The nodes of one state: the node it reaches (NN_out, where a path from it starts) and the
/// node it is reached from (NN_in, where a path to it ends). Equal in an undirected memory.
struct StateNodes {
  Vertex out = -1;
  Vertex in = -1;
  friend bool operator==(const StateNodes&, const StateNodes&) = default;
};

/// Answers graph questions about arbitrary observations with the rule the memory was built
/// with: a state's nodes are the argmax of R over its `nearest_candidates` nearest node
/// embeddings (the memory's recorded setting unless given), so a dataset state gets the nodes
/// build_graph gave it before trajectory consistency (make_trajectory_consistent) moved any.
///
/// The distances are those of the GO-FRESH reward: d_g(s, g) = hops(NN_out(s), NN_in(g)).
/// Each query embeds its observations (one model call), scores them against every node and
/// reads the memory's next-hop table, O(1) per hop. Const and thread-safe after construction.
template <ReachabilityModel M, MemoryGraphStorage Storage = CSRGraph>
class MemoryQuery {
 public:
  using S = typename M::scalar_type;
  using memory_type = BasicReachabilityGraph<Storage>;

  /// @pre the memory and the model outlive the query, which keeps pointers to them (a temporary
  /// does not compile).
  /// @throws std::invalid_argument for an empty memory or negative candidates.
  MemoryQuery(const memory_type& memory, const M& model,
              std::optional<Index> nearest_candidates = {})
      : memory_(&memory),
        model_(&model),
        chooser_(model, memory.node_embeddings().template cast<S>(),
                 nearest_candidates.value_or(memory.nearest_candidates())) {}

  template <class G, class Mo>
  requires AnyTemporary<G, Mo> MemoryQuery(G&&, Mo&&, std::optional<Index> = {})
  = delete;

  [[nodiscard]] const memory_type& memory() const noexcept { return *memory_; }

  /// NN_out and NN_in of one observation.
  /// @throws std::invalid_argument if its size is not the model's input size.
  [[nodiscard]] StateNodes nodes_of(const Vector<float>& obs) const {
    const Matrix<S> emb = embed(obs);
    typename NodeChooser<M>::Scratch scratch;
    return choose(emb.col(0), scratch);
  }

  /// NN_out and NN_in of every column of `obs`, in parallel.
  [[nodiscard]] std::vector<StateNodes> nodes_of_each(const Matrix<float>& obs) const {
    check_size(obs.rows());
    const Matrix<S> emb = model_->embed(Matrix<S>(obs.template cast<S>()));
    std::vector<StateNodes> out(static_cast<std::size_t>(obs.cols()));
    parallel_for_chunks(obs.cols(), 256, [&](Index, Index b, Index e) {
      typename NodeChooser<M>::Scratch scratch;
      for (Index k = b; k < e; ++k) out[static_cast<std::size_t>(k)] = choose(emb.col(k), scratch);
    });
    return out;
  }

  /// d_g(from, to) = hops(NN_out(from), NN_in(to)); empty when the memory has no such path.
  [[nodiscard]] std::optional<Index> hops(const Vector<float>& from,
                                          const Vector<float>& to) const {
    const auto [a, b] = ends(from, to);
    if (!memory_->paths.reachable(a, b)) return std::nullopt;
    return static_cast<Index>(memory_->paths.hops(a, b));
  }

  /// The nodes of a shortest path from NN_out(from) to NN_in(to), both included; empty when
  /// there is none.
  [[nodiscard]] std::vector<Vertex> path(const Vector<float>& from, const Vector<float>& to) const {
    const auto [a, b] = ends(from, to);
    return memory_->paths.path(a, b);
  }

 private:
  void check_size(Index rows) const {
    const Index n = memory_->num_nodes() > 0 ? memory_->graph.node(0).observation.size() : 0;
    GOFRESH_EXPECTS(rows == n, cat("MemoryQuery: an observation of size ", rows,
                                   " for a memory of observations of size ", n));
  }

  Matrix<S> embed(const Vector<float>& obs) const {
    check_size(obs.size());
    return model_->embed(Matrix<S>(obs.template cast<S>()));
  }

  template <class Derived>
  StateNodes choose(const Eigen::MatrixBase<Derived>& e,
                    typename NodeChooser<M>::Scratch& scratch) const {
    StateNodes n;
    chooser_.choose(e, memory_->directed, n.out, n.in, scratch);
    if (!memory_->directed) n.in = n.out;
    return n;
  }

  // NN_out(from) and NN_in(to), both embedded in one model call.
  std::pair<Vertex, Vertex> ends(const Vector<float>& from, const Vector<float>& to) const {
    check_size(from.size());
    check_size(to.size());
    Matrix<S> both(from.size(), 2);
    both.col(0) = from.template cast<S>();
    both.col(1) = to.template cast<S>();
    const Matrix<S> emb = model_->embed(both);
    typename NodeChooser<M>::Scratch scratch;
    const Vertex a = chooser_.choose(emb.col(0), Direction::kOut, scratch);
    const Vertex b =
        chooser_.choose(emb.col(1), memory_->directed ? Direction::kIn : Direction::kOut, scratch);
    return {a, b};
  }

  const memory_type* memory_;
  const M* model_;
  NodeChooser<M> chooser_;
};

}  // namespace gofresh

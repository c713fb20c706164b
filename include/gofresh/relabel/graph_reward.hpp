/// @file
/// The GO-FRESH relabeler: graph and RNet rewards with sub-goal and edge augmentation (paper
/// section "Distance function for policy training" and Algorithm 2;
/// go_fresh/replay_buffer_filler.py of facebookresearch/go-fresh).
#pragma once

#include <cmath>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/relabel/concepts.hpp"

namespace gofresh {

/// Which reward terms GO-FRESH uses (the paper's ablations).
enum class GoFreshReward {
  kGraphAndRNet,  ///< -d_g + w (sigmoid(rho / T) - 1): the method (reference "graph_sig")
  kGraphOnly,     ///< -d_g (reference "graph")
  kRNetOnly,      ///< w (sigmoid(rho / T) - 1), no graph
  kRNetLogit,     ///< the raw logit rho (reference "rnet")
};

/// The kinds of slot GoFreshRelabeler writes.
struct GoFreshSlot {
  static constexpr SlotKind kMain = SlotKind::kMain;  ///< the transition, the sampled goal
  static constexpr SlotKind kSubgoal{1};              ///< the same transition, a path node as goal
  static constexpr SlotKind kEdge{2};  ///< a transition behind a path edge, original goal
};

/// GO-FRESH relabeling settings; defaults are the reference's maze ("ours") values.
struct GoFreshConfig {
  GoFreshReward reward = GoFreshReward::kGraphAndRNet;
  double reward_scale = 0.1;  ///< c: maze 0.1, pusher 0.01, walker 0.5
  double rnet_weight = 1.0;   ///< w: 1, or 100 for the pusher
  double temperature = 1.0;   ///< T
  bool subgoals = true;       ///< sub-goal augmentation
  bool edges = true;          ///< edge augmentation
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const GoFreshConfig& c, F&& f) {
  f("reward", c.reward);
  f("reward_scale", c.reward_scale);
  f("rnet_weight", c.rnet_weight);
  f("temperature", c.temperature);
  f("subgoals", c.subgoals);
  f("edges", c.edges);
}

/// GO-FRESH relabeler over a dataset, its graph memory, the dataset's embeddings and the
/// reachability model that made them.
///
/// Per sample: a transition (s, a, s') and a goal g, both uniform over the dataset, written
/// with reward c (-d_g(s', g) + w (sigmoid(R(s' -> g) / T) - 1)) and no terminal state. With
/// sub-goals, the same transition once more for every node m on the shortest path
/// P = path(NN_out(s'), NN_in(g)) (both ends included), with m's observation as goal and
/// d_g = hops(NN_out(s'), m). With edges, for each edge (p_j, p_j+1) of P that has dataset
/// transitions behind it, one of them chosen uniformly, with the original goal g and
/// d_g = hops(p_j+1, NN_in(g)): the path node's distance, not that of the chosen transition's
/// own next state, as the reference does. The RNet term is computed for all slots at once in
/// finish(). The graph terms are stored unscaled until then.
template <ReachabilityModel M, MemoryGraphStorage Storage = CSRGraph>
class GoFreshRelabeler {
 public:
  using S = typename M::scalar_type;
  using memory_type = BasicReachabilityGraph<Storage>;

  /// `embeddings` are the model's embeddings of every dataset state (feat x num_states).
  /// @pre `data`, `graph`, `model` and `embeddings` outlive the relabeler, which keeps pointers
  /// to them (a temporary does not compile).
  /// @throws std::invalid_argument if the sizes disagree or the settings are invalid.
  GoFreshRelabeler(const EpisodeDataset& data, const memory_type& graph, const M& model,
                   const Matrix<S>& embeddings, GoFreshConfig config)
      : data_(&data), graph_(&graph), model_(&model), emb_(&embeddings), config_(config) {
    GOFRESH_EXPECTS(embeddings.cols() == data.num_states(),
                    cat("GoFreshRelabeler: ", embeddings.cols(), " embeddings for ",
                        data.num_states(), " states"));
    GOFRESH_EXPECTS(static_cast<Index>(graph.nn_out.size()) == data.num_states(),
                    cat("GoFreshRelabeler: the graph's nearest nodes cover ", graph.nn_out.size(),
                        " states, the dataset has ", data.num_states()));
    GOFRESH_EXPECTS(config.temperature > 0,
                    cat("GoFreshConfig: temperature must be > 0, got ", config.temperature));
    GOFRESH_EXPECTS(!data.empty(), "GoFreshRelabeler: the dataset has no episodes");
  }

  template <class D, class G, class Mo, class E>
  requires AnyTemporary<D, G, Mo, E> GoFreshRelabeler(D&&, G&&, Mo&&, E&&, GoFreshConfig = {})
  = delete;

  [[nodiscard]] const GoFreshConfig& config() const noexcept { return config_; }

  /// Writes one sample's slots (main, then sub-goals, then edges). The reward field holds the
  /// graph distance until finish().
  void sample(Rng& rng, SlotWriter& writer) const {
    const std::int64_t t = detail::sample_transition(*data_, rng);
    const std::int64_t s = data_->transition_state(t);
    const std::int64_t g = detail::sample_state(*data_, rng);
    const bool use_graph = config_.reward == GoFreshReward::kGraphAndRNet ||
                           config_.reward == GoFreshReward::kGraphOnly;
    const Vertex from = graph_->nn_out[static_cast<std::size_t>(s + 1)];
    const Vertex to = graph_->nn_in[static_cast<std::size_t>(g)];
    const auto hops = [&](Vertex a, Vertex b) {
      return static_cast<float>(graph_->paths.hops(a, b));
    };
    if (!writer.write({s, s + 1, g, use_graph ? hops(from, to) : 0.f, false, GoFreshSlot::kMain},
                      t))
      return;
    if (!use_graph || !(config_.subgoals || config_.edges)) return;
    const std::vector<Vertex> path = graph_->paths.path(from, to);
    if (config_.subgoals)
      for (const Vertex m : path) {
        const std::int64_t goal = graph_->graph.node(m).state;
        if (!writer.write({s, s + 1, goal, hops(from, m), false, GoFreshSlot::kSubgoal}, t)) return;
      }
    if (config_.edges) {
      for (std::size_t j = 0; j + 1 < path.size(); ++j) {
        const auto behind = graph_->transitions_behind(path[j], path[j + 1]);
        if (behind.empty()) continue;  // added to connect the graph: no transition behind it
        const std::int64_t e = behind[static_cast<std::size_t>(
            uniform_int(rng, 0, static_cast<Index>(behind.size()) - 1))];
        const std::int64_t es = data_->transition_state(e);
        if (!writer.write({es, es + 1, g, hops(path[j + 1], to), false, GoFreshSlot::kEdge}, e))
          return;
      }
    }
  }

  /// Turns the stored graph distances into final rewards, adding the RNet term computed in
  /// batches: r = c (-d_g + w (sigmoid(R(s' -> goal) / T) - 1)).
  void finish(ReplayBuffer& buffer) {
    const Index n = buffer.capacity();
    const bool use_rnet = config_.reward != GoFreshReward::kGraphOnly;
    const auto c = static_cast<float>(config_.reward_scale);
    const auto w = config_.rnet_weight;
    const auto temp = config_.temperature;
    parallel_for_chunks(n, 4096, [&](Index, Index b, Index e) {
      RowVector<S> logits;
      if (use_rnet) {
        Matrix<S> from(emb_->rows(), e - b), to(emb_->rows(), e - b);
        for (Index i = b; i < e; ++i) {
          from.col(i - b) = emb_->col(buffer.slot(i).next_state);
          to.col(i - b) = emb_->col(buffer.slot(i).goal);
        }
        logits = model_->logits(from, to);
      }
      for (Index i = b; i < e; ++i) {
        Slot& slot = buffer.slot(i);
        double r = -static_cast<double>(slot.reward);
        if (use_rnet) {
          const double rho = static_cast<double>(logits(i - b));
          if (config_.reward == GoFreshReward::kRNetLogit)
            r += rho;
          else
            r += w * (1.0 / (1.0 + std::exp(-rho / temp)) - 1.0);
        }
        slot.reward = c * static_cast<float>(r);
      }
    });
  }

 private:
  const EpisodeDataset* data_;
  const memory_type* graph_;
  const M* model_;
  const Matrix<S>* emb_;
  GoFreshConfig config_;
};

}  // namespace gofresh

/// @file
/// The goal-conditioned actor and twin critic of the paper's appendix (go_fresh/model.py of
/// facebookresearch/go-fresh): separate observation and goal heads feeding a ReLU trunk.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/activations.hpp"
#include "gofresh/nn/chunked_form.hpp"
#include "gofresh/nn/linear.hpp"
#include "gofresh/nn/mlp.hpp"
#include "gofresh/nn/parameter.hpp"
#include "gofresh/rl/concepts.hpp"
#include "gofresh/rl/tanh_gaussian.hpp"

namespace gofresh {

/// Sizes of the goal-conditioned networks; defaults are the paper's.
struct GoalNetworkConfig {
  Index obs_dim = 0;
  Index goal_dim = 0;  ///< 0: the same as obs_dim
  Index act_dim = 0;
  Index head_hidden = 64;    ///< width of the heads' hidden layers
  Index head_layers = 3;     ///< Linear layers per head (Tanh between them)
  Index head_features = 16;  ///< output size of each head
  Index hidden = 256;        ///< width of the trunk's hidden layers
  Index trunk_layers = 2;    ///< hidden ReLU layers of the trunk
  TanhGaussianConfig gaussian{};
  /// The first `relative_goal_dims` goal entries enter the goal head less the observation's
  /// same entries (the goal as an offset, e.g. the position part of a pose); 0, the paper's
  /// networks, gives the goal head the absolute goal. The observation head is unchanged, so no
  /// information is lost: the offset helps a policy generalise short-range skill across places.
  Index relative_goal_dims = 0;

  [[nodiscard]] Index goal_size() const noexcept { return goal_dim > 0 ? goal_dim : obs_dim; }

  /// @throws std::invalid_argument naming the first invalid field.
  void validate() const {
    GOFRESH_EXPECTS(obs_dim > 0, cat("GoalNetworkConfig: obs_dim must be > 0, got ", obs_dim));
    GOFRESH_EXPECTS(goal_dim >= 0, cat("GoalNetworkConfig: goal_dim must be >= 0, got ", goal_dim));
    GOFRESH_EXPECTS(act_dim > 0, cat("GoalNetworkConfig: act_dim must be > 0, got ", act_dim));
    GOFRESH_EXPECTS(head_hidden > 0 && head_layers >= 1 && head_features > 0,
                    cat("GoalNetworkConfig: invalid head (hidden ", head_hidden, ", layers ",
                        head_layers, ", features ", head_features, ")"));
    GOFRESH_EXPECTS(
        hidden > 0 && trunk_layers >= 1,
        cat("GoalNetworkConfig: invalid trunk (hidden ", hidden, ", layers ", trunk_layers, ")"));
    GOFRESH_EXPECTS(gaussian.log_std_min < gaussian.log_std_max,
                    cat("GoalNetworkConfig: log_std range [", gaussian.log_std_min, ", ",
                        gaussian.log_std_max, "] is empty"));
    GOFRESH_EXPECTS(relative_goal_dims >= 0 && relative_goal_dims <= obs_dim &&
                        relative_goal_dims <= goal_size(),
                    cat("GoalNetworkConfig: relative_goal_dims must be in [0, min(obs_dim, "
                        "goal_dim)] = [0, ",
                        std::min(obs_dim, goal_size()), "], got ", relative_goal_dims));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp); `gaussian` is itself a
/// config with for_each_field.
template <class F>
void for_each_field(const GoalNetworkConfig& c, F&& f) {
  f("obs_dim", c.obs_dim);
  f("goal_dim", c.goal_dim);
  f("act_dim", c.act_dim);
  f("head_hidden", c.head_hidden);
  f("head_layers", c.head_layers);
  f("head_features", c.head_features);
  f("hidden", c.hidden);
  f("trunk_layers", c.trunk_layers);
  f("gaussian", c.gaussian);
  f("relative_goal_dims", c.relative_goal_dims);
}

namespace detail {

// A head: head_layers Linear layers with Tanh between them, xavier-uniform init.
template <Scalar S>
nn::MLP<S, nn::Tanh> make_head(Index in, const GoalNetworkConfig& c, Rng& rng) {
  return nn::MLP<S, nn::Tanh>(
      {.input_dim = in,
       .hidden = std::vector<Index>(static_cast<std::size_t>(c.head_layers - 1), c.head_hidden),
       .output_dim = c.head_features,
       .init = nn::Init::kXavierUniform},
      rng);
}

// Columns [c0, c0 + n) of the goal head's input: the goal, its first `k` entries less the
// observation's (GoalNetworkConfig::relative_goal_dims). With k = 0 the goal itself is read.
template <Scalar S, class D1, class D2>
void head_goal_chunk(nn::MLP<S, nn::Tanh>& head, Index k, const Eigen::MatrixBase<D1>& obs,
                     const Eigen::MatrixBase<D2>& goal, Matrix<S>& offset, Index c0, Index n) {
  if (k == 0) return head.forward_chunk(goal, c0, n);
  offset.middleCols(c0, n) = goal.middleCols(c0, n);
  offset.middleCols(c0, n).topRows(k) -= obs.middleCols(c0, n).topRows(k);
  head.forward_chunk(offset, c0, n);
}

}  // namespace detail

/// The paper's Gaussian policy: obs and goal heads (3-layer Tanh MLPs, 64 hidden, 16
/// features), their concatenation through a 256-256 ReLU trunk, then a mean and a log-std
/// layer; actions are tanh-squashed (TanhGaussianSample). Every Linear has xavier-uniform
/// weights and zero biases.
template <Scalar S>
class GaussianActor {
 public:
  using scalar_type = S;

  GaussianActor() = default;

  /// @throws std::invalid_argument for invalid sizes.
  GaussianActor(const GoalNetworkConfig& config, Rng& rng)
      : config_(config), sample_(config.gaussian) {
    config.validate();
    obs_head_ = detail::make_head<S>(config.obs_dim, config, rng);
    goal_head_ = detail::make_head<S>(config.goal_size(), config, rng);
    trunk_ =
        nn::MLP<S, nn::ReLU>({.input_dim = 2 * config.head_features,
                              .hidden = std::vector<Index>(
                                  static_cast<std::size_t>(config.trunk_layers - 1), config.hidden),
                              .output_dim = config.hidden,
                              .init = nn::Init::kXavierUniform},
                             rng);
    mean_ = nn::Linear<S>(config.hidden, config.act_dim, rng, nn::Init::kXavierUniform);
    log_std_ = nn::Linear<S>(config.hidden, config.act_dim, rng, nn::Init::kXavierUniform);
  }

  [[nodiscard]] const GoalNetworkConfig& config() const noexcept { return config_; }
  [[nodiscard]] Index act_dim() const noexcept { return config_.act_dim; }

  /// Deterministic action tanh(mean) (`act_dim x n`).
  template <class D1, class D2>
  const Matrix<S>& act(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal) {
    begin_trunk(obs, goal);
    mean_.begin_forward(trunk_out());
    deterministic_.resize(act_dim(), obs.cols());
    nn::for_each_batch_chunk(obs.cols(), [&](Index, Index c0, Index n) {
      trunk_chunk(obs, goal, c0, n);
      mean_.forward_chunk(c0, n);
      deterministic_.middleCols(c0, n) = mean_.output().middleCols(c0, n).array().tanh().matrix();
    });
    return deterministic_;
  }

  /// Reparameterised sample from standard-normal `noise` (`act_dim x n`); keeps `noise` by
  /// reference until backward.
  void sample(const Matrix<S>& obs, const Matrix<S>& goal, const Matrix<S>& noise) {
    begin_sample(obs, goal, noise);
    nn::for_each_batch_chunk(obs.cols(), [&](Index, Index c0, Index n) { sample_chunk(c0, n); });
  }

  [[nodiscard]] const Matrix<S>& action() const noexcept { return sample_.action(); }
  [[nodiscard]] const RowVector<S>& log_prob() const noexcept { return sample_.log_prob(); }
  /// Mean and (unclamped) log-std of the last forward.
  [[nodiscard]] const Matrix<S>& mean() const noexcept { return mean_.output(); }
  [[nodiscard]] const Matrix<S>& raw_log_std() const noexcept { return log_std_.output(); }

  /// Accumulates the parameter gradients of a loss with derivatives `d_action` and
  /// `d_log_prob` at the last sample.
  void backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    begin_backward(d_action, d_log_prob);
    nn::for_each_batch_chunk(d_action.cols(),
                             [&](Index c, Index c0, Index n) { backward_chunk(c, c0, n); });
    nn::reduce_all(*this);
  }

  /// @name Chunked form (see ChunkedActor)
  /// @{
  /// Starts a sample; keeps its arguments by reference until the backward.
  void begin_sample(const Matrix<S>& obs, const Matrix<S>& goal, const Matrix<S>& noise) {
    GOFRESH_EXPECTS(noise.rows() == act_dim() && noise.cols() == obs.cols(),
                    cat("GaussianActor::sample: noise is ", noise.rows(), " x ", noise.cols(),
                        ", expected ", act_dim(), " x ", obs.cols()));
    begin_trunk(obs, goal);
    obs_ = &obs;
    goal_ = &goal;
    mean_.begin_forward(trunk_out());
    log_std_.begin_forward(trunk_out());
    sample_.begin_forward(mean_.output(), log_std_.output(), noise);
  }
  /// Columns [c0, c0 + n) of the sample.
  void sample_chunk(Index c0, Index n) {
    trunk_chunk(*obs_, *goal_, c0, n);
    mean_.forward_chunk(c0, n);
    log_std_.forward_chunk(c0, n);
    sample_.forward_chunk(c0, n);
  }
  /// Starts a backward of the last sample; keeps its arguments by reference.
  void begin_backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    const Index n = d_action.cols();
    sample_.begin_backward(d_action, d_log_prob);
    mean_.begin_backward(sample_.mean_grad(), true);
    log_std_.begin_backward(sample_.log_std_grad(), true);
    trunk_grad_.resize(config_.hidden, n);
    trunk_act_.begin_backward(config_.hidden, n);
    trunk_.begin_backward(trunk_act_.input_grad(), true);
    d_obs_.resize(config_.head_features, n);
    d_goal_.resize(config_.head_features, n);
    obs_head_.begin_backward(d_obs_, false);
    goal_head_.begin_backward(d_goal_, false);
  }
  /// Chunk `c` (columns [c0, c0 + n)) of the backward.
  void backward_chunk(Index c, Index c0, Index n) {
    sample_.backward_chunk(c0, n);
    mean_.backward_chunk(c, c0, n);
    log_std_.backward_chunk(c, c0, n);
    // dL/d(trunk output) = mean's input gradient + log-std's, then through the trunk's last ReLU.
    trunk_grad_.middleCols(c0, n) =
        mean_.input_grad().middleCols(c0, n) + log_std_.input_grad().middleCols(c0, n);
    trunk_act_.backward_chunk(trunk_grad_, c0, n);
    trunk_.backward_chunk(c, c0, n);
    const Index f = config_.head_features;
    d_obs_.middleCols(c0, n) = trunk_.input_grad().middleCols(c0, n).topRows(f);
    d_goal_.middleCols(c0, n) = trunk_.input_grad().middleCols(c0, n).bottomRows(f);
    obs_head_.backward_chunk(c, c0, n);
    goal_head_.backward_chunk(c, c0, n);
  }
  /// Work items that sum the chunks' parameter-gradient partials (any thread, any order).
  [[nodiscard]] Index reduce_items() const noexcept {
    return obs_head_.reduce_items() + goal_head_.reduce_items() + trunk_.reduce_items() +
           mean_.reduce_items() + log_std_.reduce_items();
  }
  void reduce_item(Index k) {
    nn::reduce_item_of(k, obs_head_, goal_head_, trunk_, mean_, log_std_);
  }
  /// @}

  [[nodiscard]] std::vector<nn::Parameter<S>> parameters() {
    std::vector<nn::Parameter<S>> out;
    nn::append_prefixed(out, obs_head_.parameters(), "obs_head");
    nn::append_prefixed(out, goal_head_.parameters(), "goal_head");
    nn::append_prefixed(out, trunk_.parameters(), "trunk");
    nn::append_prefixed(out, mean_.parameters(), "mean");
    nn::append_prefixed(out, log_std_.parameters(), "log_std");
    return out;
  }
  [[nodiscard]] std::vector<nn::Buffer<S>> buffers() { return {}; }

 private:
  // The heads, their concatenation and the ReLU trunk: begin_trunk, then trunk_chunk for each
  // batch chunk.
  template <class D1, class D2>
  void begin_trunk(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal) {
    GOFRESH_EXPECTS(obs.cols() == goal.cols(), cat("GaussianActor: ", obs.cols(),
                                                   " observations but ", goal.cols(), " goals"));
    const Index n = obs.cols();
    obs_head_.begin_forward(obs);
    goal_head_.begin_forward(goal);
    if (config_.relative_goal_dims > 0) goal_offset_.resize(goal.rows(), n);
    features_.resize(2 * config_.head_features, n);
    trunk_.begin_forward(features_);
    trunk_act_.begin_forward(trunk_.output_dim(), n);
  }
  template <class D1, class D2>
  void trunk_chunk(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal, Index c0,
                   Index n) {
    obs_head_.forward_chunk(obs, c0, n);
    detail::head_goal_chunk(goal_head_, config_.relative_goal_dims, obs, goal, goal_offset_, c0, n);
    const Index f = config_.head_features;
    features_.middleCols(c0, n).topRows(f) = obs_head_.output().middleCols(c0, n);
    features_.middleCols(c0, n).bottomRows(f) = goal_head_.output().middleCols(c0, n);
    trunk_.forward_chunk(features_, c0, n);
    trunk_act_.forward_chunk(trunk_.output(), c0, n);
  }
  [[nodiscard]] const Matrix<S>& trunk_out() const noexcept { return trunk_act_.output(); }
  GoalNetworkConfig config_;
  nn::MLP<S, nn::Tanh> obs_head_, goal_head_;
  nn::MLP<S, nn::ReLU> trunk_;
  nn::ReLU<S> trunk_act_;
  nn::Linear<S> mean_, log_std_;
  TanhGaussianSample<S> sample_;
  const Matrix<S>* obs_ = nullptr;
  const Matrix<S>* goal_ = nullptr;
  Matrix<S> features_, trunk_grad_, d_obs_, d_goal_, deterministic_;
  Matrix<S> goal_offset_;  // the goal head's input with relative_goal_dims > 0
};

/// The paper's twin critic: obs and goal heads shared by two Q trunks, each
/// [f_obs, f_goal, a] -> 256 -> ReLU -> 256 -> ReLU -> 1; xavier-uniform weights, zero biases.
template <Scalar S>
class TwinCritic {
 public:
  using scalar_type = S;

  TwinCritic() = default;

  /// @throws std::invalid_argument for invalid sizes.
  TwinCritic(const GoalNetworkConfig& config, Rng& rng) : config_(config) {
    config.validate();
    obs_head_ = detail::make_head<S>(config.obs_dim, config, rng);
    goal_head_ = detail::make_head<S>(config.goal_size(), config, rng);
    const nn::MLPConfig trunk{
        .input_dim = 2 * config.head_features + config.act_dim,
        .hidden = std::vector<Index>(static_cast<std::size_t>(config.trunk_layers), config.hidden),
        .output_dim = 1,
        .init = nn::Init::kXavierUniform};
    q_[0] = nn::MLP<S, nn::ReLU>(trunk, rng);
    q_[1] = nn::MLP<S, nn::ReLU>(trunk, rng);
  }

  [[nodiscard]] const GoalNetworkConfig& config() const noexcept { return config_; }
  [[nodiscard]] Index act_dim() const noexcept { return config_.act_dim; }

  /// Q_1 and Q_2 (`2 x n`) of a batch.
  template <class D1, class D2, class D3>
  const Matrix<S>& forward(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& action,
                           const Eigen::MatrixBase<D3>& goal) {
    begin_forward(obs, action, goal);
    nn::for_each_batch_chunk(
        obs.cols(), [&](Index, Index c0, Index n) { forward_chunk(obs, action, goal, c0, n); });
    return q_out_;
  }

  /// Accumulates parameter gradients for dL/dQ (`2 x n`) at the last forward.
  void backward(const Matrix<S>& dq) {
    begin_backward(dq);
    nn::for_each_batch_chunk(dq.cols(),
                             [&](Index c, Index c0, Index n) { backward_chunk(c, c0, n); });
    nn::reduce_all(*this);
  }

  /// dL/daction (`act_dim x n`) for dL/dQ at the last forward; parameter gradients untouched.
  const Matrix<S>& action_gradient(const Matrix<S>& dq) {
    begin_action_gradient(dq);
    nn::for_each_batch_chunk(dq.cols(),
                             [&](Index, Index c0, Index n) { action_gradient_chunk(c0, n); });
    return d_action_;
  }

  /// @name Chunked form (see ChunkedCritic)
  /// @{
  /// Starts a forward; forward_chunk then reads the same batch.
  /// @throws std::invalid_argument if the batch's shapes disagree.
  template <class D1, class D2, class D3>
  void begin_forward(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& action,
                     const Eigen::MatrixBase<D3>& goal) {
    GOFRESH_EXPECTS(obs.cols() == goal.cols() && action.cols() == obs.cols(),
                    cat("TwinCritic: ", obs.cols(), " observations, ", action.cols(),
                        " actions and ", goal.cols(), " goals"));
    GOFRESH_EXPECTS(action.rows() == act_dim(),
                    cat("TwinCritic: actions have ", action.rows(), " rows, expected ", act_dim()));
    const Index n = obs.cols();
    obs_head_.begin_forward(obs);
    goal_head_.begin_forward(goal);
    if (config_.relative_goal_dims > 0) goal_offset_.resize(goal.rows(), n);
    input_.resize(2 * config_.head_features + act_dim(), n);
    q_[0].begin_forward(input_);
    q_[1].begin_forward(input_);
    q_out_.resize(2, n);
  }
  /// Columns [c0, c0 + n) of Q_1 and Q_2.
  template <class D1, class D2, class D3>
  void forward_chunk(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& action,
                     const Eigen::MatrixBase<D3>& goal, Index c0, Index n) {
    obs_head_.forward_chunk(obs, c0, n);
    detail::head_goal_chunk(goal_head_, config_.relative_goal_dims, obs, goal, goal_offset_, c0, n);
    const Index f = config_.head_features;
    auto in = input_.middleCols(c0, n);
    in.topRows(f) = obs_head_.output().middleCols(c0, n);
    in.middleRows(f, f) = goal_head_.output().middleCols(c0, n);
    in.bottomRows(act_dim()) = action.middleCols(c0, n);
    for (std::size_t j = 0; j < 2; ++j) {
      q_[j].forward_chunk(input_, c0, n);
      q_out_.row(static_cast<Index>(j)).segment(c0, n) = q_[j].output().middleCols(c0, n);
    }
  }
  /// Q_1 and Q_2 of the last forward.
  [[nodiscard]] const Matrix<S>& output() const noexcept { return q_out_; }
  /// Starts a backward of dL/dQ `dq` (kept by reference until the last reduce_item).
  void begin_backward(const Matrix<S>& dq) {
    GOFRESH_ASSERT(dq.rows() == 2 && dq.cols() == q_out_.cols());
    begin_back(dq);
    for (std::size_t j = 0; j < 2; ++j) q_[j].begin_backward(dq_row_[j], true);
    const Index f = config_.head_features;
    d_obs_.resize(f, dq.cols());
    d_goal_.resize(f, dq.cols());
    obs_head_.begin_backward(d_obs_, false);
    goal_head_.begin_backward(d_goal_, false);
  }
  /// Chunk `c` (columns [c0, c0 + n)) of the backward.
  void backward_chunk(Index c, Index c0, Index n) {
    for (std::size_t j = 0; j < 2; ++j) {
      dq_row_[j].middleCols(c0, n) = dq_->row(static_cast<Index>(j)).segment(c0, n);
      q_[j].backward_chunk(c, c0, n);
    }
    const Index f = config_.head_features;
    const auto d_input =
        q_[0].input_grad().middleCols(c0, n) + q_[1].input_grad().middleCols(c0, n);
    d_obs_.middleCols(c0, n) = d_input.topRows(f);
    d_goal_.middleCols(c0, n) = d_input.middleRows(f, f);
    obs_head_.backward_chunk(c, c0, n);
    goal_head_.backward_chunk(c, c0, n);
  }
  /// Work items that sum the chunks' parameter-gradient partials (any thread, any order).
  [[nodiscard]] Index reduce_items() const noexcept {
    return obs_head_.reduce_items() + goal_head_.reduce_items() + q_[0].reduce_items() +
           q_[1].reduce_items();
  }
  void reduce_item(Index k) { nn::reduce_item_of(k, obs_head_, goal_head_, q_[0], q_[1]); }
  /// Starts dL/daction of dL/dQ `dq` (kept by reference) at the last forward.
  void begin_action_gradient(const Matrix<S>& dq) {
    GOFRESH_ASSERT(dq.rows() == 2 && dq.cols() == q_out_.cols());
    begin_back(dq);
    for (std::size_t j = 0; j < 2; ++j) q_[j].begin_input_gradient(dq_row_[j]);
    d_action_.resize(act_dim(), dq.cols());
  }
  /// Columns [c0, c0 + n) of dL/daction.
  void action_gradient_chunk(Index c0, Index n) {
    for (std::size_t j = 0; j < 2; ++j) {
      dq_row_[j].middleCols(c0, n) = dq_->row(static_cast<Index>(j)).segment(c0, n);
      q_[j].input_gradient_chunk(c0, n);
    }
    const Index a = act_dim();
    d_action_.middleCols(c0, n) = q_[0].input_grad().middleCols(c0, n).bottomRows(a) +
                                  q_[1].input_grad().middleCols(c0, n).bottomRows(a);
  }
  /// dL/daction of the last action gradient.
  [[nodiscard]] const Matrix<S>& action_grad() const noexcept { return d_action_; }
  /// @}

  [[nodiscard]] std::vector<nn::Parameter<S>> parameters() {
    std::vector<nn::Parameter<S>> out;
    nn::append_prefixed(out, obs_head_.parameters(), "obs_head");
    nn::append_prefixed(out, goal_head_.parameters(), "goal_head");
    nn::append_prefixed(out, q_[0].parameters(), "q1");
    nn::append_prefixed(out, q_[1].parameters(), "q2");
    return out;
  }
  [[nodiscard]] std::vector<nn::Buffer<S>> buffers() { return {}; }

 private:
  void begin_back(const Matrix<S>& dq) {
    dq_ = &dq;
    for (auto& r : dq_row_) r.resize(1, dq.cols());
  }

  GoalNetworkConfig config_;
  nn::MLP<S, nn::Tanh> obs_head_, goal_head_;
  std::array<nn::MLP<S, nn::ReLU>, 2> q_;
  const Matrix<S>* dq_ = nullptr;
  std::array<Matrix<S>, 2> dq_row_;  // dL/dQ_k as the trunks' 1 x n output gradients
  Matrix<S> input_, q_out_, d_obs_, d_goal_, d_action_;
  Matrix<S> goal_offset_;  // the goal head's input with relative_goal_dims > 0
};

static_assert(Actor<GaussianActor<float>>);
static_assert(Critic<TwinCritic<float>>);
static_assert(ChunkedActor<GaussianActor<float>>);
static_assert(ChunkedCritic<TwinCritic<float>>);

}  // namespace gofresh

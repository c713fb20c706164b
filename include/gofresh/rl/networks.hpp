/// @file
/// The goal-conditioned actor and twin critic of the paper's appendix (reference section
/// 2.12): separate observation and goal heads feeding a ReLU trunk.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/activations.hpp"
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
  }
};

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

// Stacks blocks of rows: out = [a; b] (or [a; b; c]).
template <Scalar S>
void stack_rows(Matrix<S>& out, const Matrix<S>& a, const Matrix<S>& b) {
  out.resize(a.rows() + b.rows(), a.cols());
  out.topRows(a.rows()) = a;
  out.bottomRows(b.rows()) = b;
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
    trunk_forward(obs, goal);
    const Matrix<S>& mean = mean_.forward(trunk_out());
    deterministic_.resize(mean.rows(), mean.cols());
    nn::for_each_batch_chunk(mean.cols(), [&](Index, Index c0, Index n) {
      deterministic_.middleCols(c0, n) = mean.middleCols(c0, n).array().tanh().matrix();
    });
    return deterministic_;
  }

  /// Reparameterised sample from standard-normal `noise` (`act_dim x n`); keeps `noise` by
  /// reference until backward.
  void sample(const Matrix<S>& obs, const Matrix<S>& goal, const Matrix<S>& noise) {
    GOFRESH_EXPECTS(noise.rows() == act_dim() && noise.cols() == obs.cols(),
                    cat("GaussianActor::sample: noise is ", noise.rows(), " x ", noise.cols(),
                        ", expected ", act_dim(), " x ", obs.cols()));
    trunk_forward(obs, goal);
    sample_.forward(mean_.forward(trunk_out()), log_std_.forward(trunk_out()), noise);
  }

  [[nodiscard]] const Matrix<S>& action() const noexcept { return sample_.action(); }
  [[nodiscard]] const RowVector<S>& log_prob() const noexcept { return sample_.log_prob(); }
  /// Mean and (unclamped) log-std of the last forward.
  [[nodiscard]] const Matrix<S>& mean() const noexcept { return mean_.output(); }
  [[nodiscard]] const Matrix<S>& raw_log_std() const noexcept { return log_std_.output(); }

  /// Accumulates the parameter gradients of a loss with derivatives `d_action` and
  /// `d_log_prob` at the last sample.
  void backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    sample_.backward(d_action, d_log_prob);
    // dL/d(trunk output) = mean's input gradient + log-std's, then through the trunk's last
    // ReLU: both on each chunk of the log-std layer's backward, in its parallel loop.
    const Matrix<S>& d_mean = mean_.backward(sample_.mean_grad(), true);
    trunk_grad_.resize(d_mean.rows(), d_mean.cols());
    trunk_act_.begin_backward(d_mean.rows(), d_mean.cols());
    log_std_.backward(
        sample_.log_std_grad(), true, [&](const Matrix<S>& d_log_std, Index c0, Index n) {
          trunk_grad_.middleCols(c0, n) = d_mean.middleCols(c0, n) + d_log_std.middleCols(c0, n);
          trunk_act_.backward_chunk(trunk_grad_, c0, n);
        });
    const Matrix<S>& d_features = trunk_.backward(trunk_act_.input_grad(), true);
    const Index f = config_.head_features;
    d_head_ = d_features.topRows(f);
    obs_head_.backward(d_head_);
    d_head_ = d_features.bottomRows(f);
    goal_head_.backward(d_head_);
  }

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
  template <class D1, class D2>
  void trunk_forward(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal) {
    GOFRESH_EXPECTS(obs.cols() == goal.cols(), cat("GaussianActor: ", obs.cols(),
                                                   " observations but ", goal.cols(), " goals"));
    detail::stack_rows(features_, obs_head_.forward(obs), goal_head_.forward(goal));
    // The trunk's last ReLU runs on each chunk of its last product, in the same loop.
    trunk_act_.begin_forward(trunk_.output_dim(), features_.cols());
    trunk_.forward(features_, [this](const Matrix<S>& y, Index c0, Index n) {
      trunk_act_.forward_chunk(y, c0, n);
    });
  }
  [[nodiscard]] const Matrix<S>& trunk_out() const noexcept { return trunk_act_.output(); }

  GoalNetworkConfig config_;
  nn::MLP<S, nn::Tanh> obs_head_, goal_head_;
  nn::MLP<S, nn::ReLU> trunk_;
  nn::ReLU<S> trunk_act_;
  nn::Linear<S> mean_, log_std_;
  TanhGaussianSample<S> sample_;
  Matrix<S> features_, trunk_grad_, d_head_, deterministic_;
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
    GOFRESH_EXPECTS(obs.cols() == goal.cols() && action.cols() == obs.cols(),
                    cat("TwinCritic: ", obs.cols(), " observations, ", action.cols(),
                        " actions and ", goal.cols(), " goals"));
    GOFRESH_EXPECTS(action.rows() == act_dim(),
                    cat("TwinCritic: actions have ", action.rows(), " rows, expected ", act_dim()));
    const Index f = config_.head_features;
    input_.resize(2 * f + act_dim(), obs.cols());
    input_.topRows(f) = obs_head_.forward(obs);
    input_.middleRows(f, f) = goal_head_.forward(goal);
    input_.bottomRows(act_dim()) = action;
    q_out_.resize(2, obs.cols());
    q_out_.row(0) = q_[0].forward(input_);
    q_out_.row(1) = q_[1].forward(input_);
    return q_out_;
  }

  /// Accumulates parameter gradients for dL/dQ (`2 x n`) at the last forward.
  void backward(const Matrix<S>& dq) {
    GOFRESH_ASSERT(dq.rows() == 2 && dq.cols() == q_out_.cols());
    dq_row_ = dq.row(0);
    d_input_ = q_[0].backward(dq_row_, true);
    dq_row_ = dq.row(1);
    d_input_ += q_[1].backward(dq_row_, true);
    const Index f = config_.head_features;
    d_head_ = d_input_.topRows(f);
    obs_head_.backward(d_head_);
    d_head_ = d_input_.middleRows(f, f);
    goal_head_.backward(d_head_);
  }

  /// dL/daction (`act_dim x n`) for dL/dQ at the last forward; parameter gradients untouched.
  const Matrix<S>& action_gradient(const Matrix<S>& dq) {
    GOFRESH_ASSERT(dq.rows() == 2 && dq.cols() == q_out_.cols());
    dq_row_ = dq.row(0);
    d_input_ = q_[0].input_gradient(dq_row_);
    dq_row_ = dq.row(1);
    d_input_ += q_[1].input_gradient(dq_row_);
    d_action_ = d_input_.bottomRows(act_dim());
    return d_action_;
  }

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
  GoalNetworkConfig config_;
  nn::MLP<S, nn::Tanh> obs_head_, goal_head_;
  std::array<nn::MLP<S, nn::ReLU>, 2> q_;
  Matrix<S> input_, q_out_, d_input_, d_head_, d_action_;
  Matrix<S> dq_row_;
};

static_assert(Actor<GaussianActor<float>>);
static_assert(Critic<TwinCritic<float>>);

}  // namespace gofresh

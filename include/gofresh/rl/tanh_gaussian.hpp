/// @file
/// The tanh-squashed Gaussian of SAC's policy: sampling, log-density and their gradients
/// (Haarnoja et al., 2018, appendix C).
#pragma once

#include <cmath>
#include <numbers>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/batch_parallel.hpp"

namespace gofresh {

/// Constants of the squashed Gaussian, as the reference's Gaussian policy.
struct TanhGaussianConfig {
  double log_std_min = -20.0;  ///< log sigma is clamped to [log_std_min, log_std_max]
  double log_std_max = 2.0;
  double epsilon = 1e-6;  ///< log(1 - tanh(u)^2 + epsilon) keeps the log-det finite at |a| = 1
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const TanhGaussianConfig& c, F&& f) {
  f("log_std_min", c.log_std_min);
  f("log_std_max", c.log_std_max);
  f("epsilon", c.epsilon);
}

namespace detail {

// One action entry's log-density term: log N(u) with z = (u - mean) / sigma, minus the
// squashing's log-det, log(1 - a^2 + epsilon) with a = tanh(u).
template <Scalar S>
S tanh_gaussian_term(S z, S log_std, S a, S epsilon) {
  const S half_log_2pi = static_cast<S>(0.5 * std::log(2 * std::numbers::pi));
  return -S(0.5) * z * z - log_std - half_log_2pi - std::log(S(1) - a * a + epsilon);
}

}  // namespace detail

/// Log-density of a = tanh(u) under u ~ N(mean, exp(log_std)^2) (log_std already clamped),
/// summed over action dimensions: sum_j log N(u_j) - log(1 - tanh(u_j)^2 + epsilon).
/// Shapes: `act_dim x n` in, `1 x n` out.
template <Scalar S>
[[nodiscard]] RowVector<S> tanh_gaussian_log_prob(const Matrix<S>& mean, const Matrix<S>& log_std,
                                                  const Matrix<S>& u, double epsilon = 1e-6) {
  GOFRESH_EXPECTS(mean.rows() == u.rows() && mean.cols() == u.cols() &&
                      log_std.rows() == u.rows() && log_std.cols() == u.cols(),
                  "tanh_gaussian_log_prob: mean, log_std and u must have the same shape");
  RowVector<S> out = RowVector<S>::Zero(u.cols());
  for (Index k = 0; k < u.cols(); ++k)
    for (Index j = 0; j < u.rows(); ++j)
      out(k) +=
          detail::tanh_gaussian_term((u(j, k) - mean(j, k)) / std::exp(log_std(j, k)),
                                     log_std(j, k), std::tanh(u(j, k)), static_cast<S>(epsilon));
  return out;
}

/// A reparameterised batch of squashed-Gaussian samples, with what the backward pass needs.
///
/// Forward: log_std = clamp(raw_log_std), u = mean + exp(log_std) * noise, action = tanh(u),
/// log_prob as tanh_gaussian_log_prob. Backward maps dL/daction and dL/dlog_prob to dL/dmean
/// and dL/draw_log_std through the reparameterisation (the clamp passes gradient inside its
/// range only, as torch.clamp).
template <Scalar S>
class TanhGaussianSample {
 public:
  explicit TanhGaussianSample(TanhGaussianConfig config = {}) : config_(config) {}

  /// Draws the batch from given standard-normal `noise` (`act_dim x n`).
  void forward(const Matrix<S>& mean, const Matrix<S>& raw_log_std, const Matrix<S>& noise) {
    begin_forward(mean, raw_log_std, noise);
    nn::for_each_batch_chunk(noise.cols(), [&](Index, Index c0, Index m) { forward_chunk(c0, m); });
  }

  /// @name Chunked form
  /// forward() and backward() as a `begin_` call on one thread, then the `_chunk` call for
  /// every batch chunk (any thread, disjoint columns), for a caller that runs a whole network
  /// on each chunk in one parallel loop (see nn::Linear). The arguments of a `begin_` call are
  /// kept by reference; their columns must be ready when a chunk reads them.
  /// @{
  void begin_forward(const Matrix<S>& mean, const Matrix<S>& raw_log_std, const Matrix<S>& noise) {
    GOFRESH_ASSERT(mean.rows() == noise.rows() && mean.cols() == noise.cols());
    GOFRESH_ASSERT(raw_log_std.rows() == noise.rows() && raw_log_std.cols() == noise.cols());
    const Index n = noise.cols();
    mean_ = &mean;
    noise_ = &noise;
    raw_log_std_ = &raw_log_std;
    log_std_.resize(noise.rows(), n);
    std_.resize(noise.rows(), n);
    action_.resize(noise.rows(), n);
    log_prob_.resize(n);
  }
  /// Columns [c0, c0 + m) of the sample.
  void forward_chunk(Index c0, Index m) {
    const auto lo = static_cast<S>(config_.log_std_min);
    const auto hi = static_cast<S>(config_.log_std_max);
    const auto eps = static_cast<S>(config_.epsilon);
    const Matrix<S>& noise = *noise_;
    log_std_.middleCols(c0, m) = raw_log_std_->middleCols(c0, m).cwiseMax(lo).cwiseMin(hi);
    std_.middleCols(c0, m) = log_std_.middleCols(c0, m).array().exp().matrix();
    action_.middleCols(c0, m) = (mean_->middleCols(c0, m).array() +
                                 std_.middleCols(c0, m).array() * noise.middleCols(c0, m).array())
                                    .tanh()
                                    .matrix();
    // (u - mean) / sigma is the noise itself: log N(u) = -e^2/2 - log sigma - log(2 pi)/2.
    // Scalar loop: GCC 12 warns inside Eigen's AVX-512 packet log.
    for (Index k = c0; k < c0 + m; ++k) {
      S lp = 0;
      for (Index j = 0; j < action_.rows(); ++j)
        lp += detail::tanh_gaussian_term(noise(j, k), log_std_(j, k), action_(j, k), eps);
      log_prob_(k) = lp;
    }
  }
  void begin_backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    GOFRESH_ASSERT(d_action.rows() == action_.rows() && d_action.cols() == action_.cols());
    GOFRESH_ASSERT(d_log_prob.cols() == action_.cols());
    d_action_ = &d_action;
    d_log_prob_ = &d_log_prob;
    d_mean_.resize(action_.rows(), action_.cols());
    d_log_std_.resize(action_.rows(), action_.cols());
  }
  /// Columns [c0, c0 + m) of dL/dmean and dL/draw_log_std.
  void backward_chunk(Index c0, Index m) {
    const auto lo = static_cast<S>(config_.log_std_min);
    const auto hi = static_cast<S>(config_.log_std_max);
    const auto eps = static_cast<S>(config_.epsilon);
    const auto a = action_.middleCols(c0, m).array();
    const auto one_minus = S(1) - a.square();
    const auto dlp = d_log_prob_->middleCols(c0, m).replicate(action_.rows(), 1).array();
    // d tanh(u)/du = 1 - a^2; d[-log(1 - a^2 + eps)]/du = 2 a (1 - a^2) / (1 - a^2 + eps).
    const auto du = d_action_->middleCols(c0, m).array() * one_minus +
                    dlp * S(2) * a * one_minus / (one_minus + eps);
    d_mean_.middleCols(c0, m) = du.matrix();
    const auto raw = raw_log_std_->middleCols(c0, m).array();
    const auto inside = (raw >= lo && raw <= hi).template cast<S>();
    // u = mean + exp(ls) e; the density's -log sigma term adds -dL/dlog_prob.
    d_log_std_.middleCols(c0, m) =
        (inside * (du * std_.middleCols(c0, m).array() * noise_->middleCols(c0, m).array() - dlp))
            .matrix();
  }
  /// @}

  /// `act_dim x n` squashed actions of the last forward.
  [[nodiscard]] const Matrix<S>& action() const noexcept { return action_; }
  /// `1 x n` log-densities of the last forward.
  [[nodiscard]] const RowVector<S>& log_prob() const noexcept { return log_prob_; }

  /// Turns dL/daction (`act_dim x n`) and dL/dlog_prob (`1 x n`) into dL/dmean and
  /// dL/draw_log_std (read with mean_grad() and log_std_grad()).
  void backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    begin_backward(d_action, d_log_prob);
    nn::for_each_batch_chunk(action_.cols(),
                             [&](Index, Index c0, Index m) { backward_chunk(c0, m); });
  }

  [[nodiscard]] const Matrix<S>& mean_grad() const noexcept { return d_mean_; }
  [[nodiscard]] const Matrix<S>& log_std_grad() const noexcept { return d_log_std_; }
  [[nodiscard]] const TanhGaussianConfig& config() const noexcept { return config_; }

 private:
  TanhGaussianConfig config_;
  const Matrix<S>* mean_ = nullptr;
  const Matrix<S>* noise_ = nullptr;
  const Matrix<S>* raw_log_std_ = nullptr;
  const Matrix<S>* d_action_ = nullptr;
  const RowVector<S>* d_log_prob_ = nullptr;
  Matrix<S> log_std_, std_, action_, d_mean_, d_log_std_;
  RowVector<S> log_prob_;
};

}  // namespace gofresh

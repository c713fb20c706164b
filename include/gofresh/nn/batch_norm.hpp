/// @file
/// Batch normalisation over the batch dimension, with PyTorch's BatchNorm1d semantics.
#pragma once

#include <cmath>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

/// Per-feature affine map y = scale .* x + shift; what an inference-mode BatchNorm reduces to.
template <Scalar S>
struct Affine {
  Vector<S> scale;
  Vector<S> shift;
};

/// Settings of BatchNorm1d; defaults are PyTorch's.
struct BatchNormConfig {
  double momentum = 0.1;
  double eps = 1e-5;
};

/// BatchNorm1d on `features x batch` inputs.
///
/// Training mode normalises with the batch mean and biased variance and updates the running
/// statistics as running = (1 - momentum) running + momentum batch, using the unbiased batch
/// variance, exactly as PyTorch. Evaluation mode normalises with the running statistics.
template <Scalar S>
class BatchNorm1d {
 public:
  using scalar_type = S;

  BatchNorm1d() = default;

  /// @throws std::invalid_argument for a non-positive size, momentum outside [0, 1] or eps <= 0.
  explicit BatchNorm1d(Index features, BatchNormConfig config = {})
      : config_(config),
        gamma_(Matrix<S>::Ones(features, 1)),
        beta_(Matrix<S>::Zero(features, 1)),
        dgamma_(Matrix<S>::Zero(features, 1)),
        dbeta_(Matrix<S>::Zero(features, 1)),
        running_mean_(Matrix<S>::Zero(features, 1)),
        running_var_(Matrix<S>::Ones(features, 1)) {
    GOFRESH_EXPECTS(features > 0, cat("BatchNorm1d: features must be positive, got ", features));
    GOFRESH_EXPECTS(config.momentum >= 0 && config.momentum <= 1,
                    cat("BatchNorm1d: momentum must be in [0, 1], got ", config.momentum));
    GOFRESH_EXPECTS(config.eps > 0, cat("BatchNorm1d: eps must be positive, got ", config.eps));
  }

  [[nodiscard]] Index features() const noexcept { return gamma_.rows(); }

  /// Normalises `x`; in training mode also updates the running statistics.
  /// @pre x.rows() == features(); in training mode x.cols() > 1 (as PyTorch requires)
  const Matrix<S>& forward(const Matrix<S>& x) {
    GOFRESH_ASSERT(x.rows() == features());
    const Index n = x.cols();
    x_ = &x;
    y_.resize(features(), n);
    if (training_) {
      GOFRESH_EXPECTS(n > 1,
                      cat("BatchNorm1d: training needs more than 1 sample per batch, got ", n));
      const S inv_n = S(1) / static_cast<S>(n);
      mean_.noalias() = x.rowwise().sum() * inv_n;
      xhat_.resize(features(), n);
      xhat_ = x.colwise() - mean_;
      var_.noalias() = xhat_.array().square().rowwise().sum().matrix() * inv_n;
      inv_std_ = (var_.array() + static_cast<S>(config_.eps)).rsqrt().matrix();
      xhat_ = inv_std_.asDiagonal() * xhat_;
      batch_size_ = n;
      update_running_statistics(running_mean_, running_var_);
      y_ = (gamma_.col(0).asDiagonal() * xhat_).colwise() + beta_.col(0);
    } else {
      batch_size_ = 0;
      inv_std_ = (running_var_.col(0).array() + static_cast<S>(config_.eps)).rsqrt().matrix();
      scale_ = gamma_.col(0).cwiseProduct(inv_std_);
      shift_ = beta_.col(0) - scale_.cwiseProduct(running_mean_.col(0));
      y_ = (scale_.asDiagonal() * x).colwise() + shift_;
    }
    return y_;
  }
  const Matrix<S>& forward(Matrix<S>&&) = delete;

  /// Accumulates dL/dgamma and dL/dbeta and returns dL/dx for the last forward. In training mode
  /// the gradient flows through the batch statistics.
  const Matrix<S>& backward(const Matrix<S>& dy) {
    const Index n = dy.cols();
    GOFRESH_ASSERT(x_ != nullptr && x_->cols() == n);
    dx_.resize(features(), n);
    if (training_) {
      sum_dy_.noalias() = dy.rowwise().sum();
      sum_dy_xhat_.noalias() = dy.cwiseProduct(xhat_).rowwise().sum();
      dbeta_.col(0) += sum_dy_;
      dgamma_.col(0) += sum_dy_xhat_;
      // dx = gamma inv_std (dy - mean(dy) - xhat mean(dy xhat)), per feature.
      const S inv_n = S(1) / static_cast<S>(n);
      scale_ = gamma_.col(0).cwiseProduct(inv_std_);
      sum_dy_ *= inv_n;
      sum_dy_xhat_ *= inv_n;
      dx_ = scale_.asDiagonal() * ((dy.colwise() - sum_dy_) - sum_dy_xhat_.asDiagonal() * xhat_);
    } else {
      // Eval mode is the affine map y = gamma xhat + beta with xhat = (x - rm) inv_std.
      dbeta_.col(0) += dy.rowwise().sum();
      dgamma_.col(0) += (dy.cwiseProduct((x_->colwise() - running_mean_.col(0))).rowwise().sum())
                            .cwiseProduct(inv_std_);
      dx_ = scale_.asDiagonal() * dy;
    }
    return dx_;
  }

  /// Redoes the running-statistics update of the last training-mode forward as if the running
  /// statistics had been `before`'s when it ran: running = (1 - momentum) before.running +
  /// momentum batch. This lets two passes that must update the statistics one after the other
  /// (the Siamese RNet's two sides) run at the same time from the same starting statistics.
  /// @pre the last forward was in training mode; `before` has as many features
  void rebase_running_statistics(const BatchNorm1d& before) {
    GOFRESH_EXPECTS(batch_size_ > 1,
                    "BatchNorm1d::rebase_running_statistics: no training forward to redo");
    GOFRESH_EXPECTS(before.features() == features(),
                    cat("BatchNorm1d::rebase_running_statistics: ", before.features(),
                        " features in the layer given, ", features(), " here"));
    update_running_statistics(before.running_mean_, before.running_var_);
  }

  void set_training(bool training) noexcept { training_ = training; }
  [[nodiscard]] bool is_training() const noexcept { return training_; }

  /// The affine map this layer computes in evaluation mode:
  /// scale = gamma / sqrt(running_var + eps), shift = beta - scale .* running_mean.
  [[nodiscard]] Affine<S> fold() const {
    Affine<S> a;
    a.scale =
        gamma_.col(0).array() * (running_var_.col(0).array() + static_cast<S>(config_.eps)).rsqrt();
    a.shift = beta_.col(0) - a.scale.cwiseProduct(running_mean_.col(0));
    return a;
  }

  [[nodiscard]] std::vector<Parameter<S>> parameters() {
    return {{&gamma_, &dgamma_, "weight"}, {&beta_, &dbeta_, "bias"}};
  }
  [[nodiscard]] std::vector<Buffer<S>> buffers() {
    return {{&running_mean_, "running_mean"}, {&running_var_, "running_var"}};
  }

  [[nodiscard]] const Matrix<S>& gamma() const noexcept { return gamma_; }
  [[nodiscard]] Matrix<S>& gamma() noexcept { return gamma_; }
  [[nodiscard]] const Matrix<S>& beta() const noexcept { return beta_; }
  [[nodiscard]] Matrix<S>& beta() noexcept { return beta_; }
  [[nodiscard]] const Matrix<S>& running_mean() const noexcept { return running_mean_; }
  [[nodiscard]] Matrix<S>& running_mean() noexcept { return running_mean_; }
  [[nodiscard]] const Matrix<S>& running_var() const noexcept { return running_var_; }
  [[nodiscard]] Matrix<S>& running_var() noexcept { return running_var_; }
  [[nodiscard]] const BatchNormConfig& config() const noexcept { return config_; }

 private:
  // running = (1 - m) from + m batch statistics of the last training forward (unbiased
  // variance, as PyTorch).
  void update_running_statistics(const Matrix<S>& from_mean, const Matrix<S>& from_var) {
    const auto m = static_cast<S>(config_.momentum);
    const S unbias = static_cast<S>(batch_size_) / static_cast<S>(batch_size_ - 1);
    running_mean_.col(0) = (S(1) - m) * from_mean.col(0) + m * mean_;
    running_var_.col(0) = (S(1) - m) * from_var.col(0) + (m * unbias) * var_;
  }

  BatchNormConfig config_;
  Index batch_size_ = 0;  // of the last training-mode forward
  Matrix<S> gamma_, beta_, dgamma_, dbeta_, running_mean_, running_var_;  // features x 1
  bool training_ = true;
  const Matrix<S>* x_ = nullptr;
  Vector<S> mean_, var_, inv_std_, scale_, shift_, sum_dy_, sum_dy_xhat_;
  Matrix<S> xhat_, y_, dx_;
};

/// A do-nothing normalisation slot, for MLPs without normalisation. Costs nothing.
template <Scalar S>
class NoNorm {
 public:
  using scalar_type = S;
  NoNorm() = default;
  explicit NoNorm(Index, BatchNormConfig = {}) {}
  const Matrix<S>& forward(const Matrix<S>& x) { return x; }
  const Matrix<S>& forward(Matrix<S>&&) = delete;
  const Matrix<S>& backward(const Matrix<S>& dy) { return dy; }
  void set_training(bool) noexcept {}
  [[nodiscard]] bool is_training() const noexcept { return true; }
  [[nodiscard]] std::vector<Parameter<S>> parameters() { return {}; }
  [[nodiscard]] std::vector<Buffer<S>> buffers() { return {}; }
};

}  // namespace gofresh::nn

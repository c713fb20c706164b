/// @file
/// Fully connected layer y = W x + b.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/gemm.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

/// Weight initialisation schemes.
enum class Init {
  /// PyTorch's nn.Linear default: W and b ~ U(-1/sqrt(in), 1/sqrt(in)).
  kPyTorchDefault,
  /// Xavier/Glorot uniform with gain 1, W ~ U(-a, a), a = sqrt(6 / (in + out)); b = 0.
  kXavierUniform,
};

/// Fully connected layer: `out x batch` = W (`out x in`) * x (`in x batch`) + b.
template <Scalar S>
class Linear {
 public:
  using scalar_type = S;

  Linear() = default;

  /// @throws std::invalid_argument if a dimension is not positive.
  Linear(Index in_dim, Index out_dim, Rng& rng, Init init = Init::kPyTorchDefault)
      : w_(out_dim, in_dim), b_(out_dim, 1) {
    GOFRESH_EXPECTS(in_dim > 0 && out_dim > 0,
                    cat("Linear: dimensions must be positive, got in=", in_dim, " out=", out_dim));
    reset_parameters(rng, init);
  }

  /// Draws new parameters with the given scheme.
  void reset_parameters(Rng& rng, Init init) {
    const double fan_in = static_cast<double>(in_dim());
    const double fan_out = static_cast<double>(out_dim());
    const double a = init == Init::kXavierUniform ? std::sqrt(6.0 / (fan_in + fan_out))
                                                  : 1.0 / std::sqrt(fan_in);
    // Row-major draw order, as PyTorch fills its (out, in) weight.
    for (Index i = 0; i < w_.rows(); ++i)
      for (Index j = 0; j < w_.cols(); ++j) w_(i, j) = uniform<S>(rng, S(-a), S(a));
    if (init == Init::kXavierUniform) {
      b_.setZero();
    } else {
      for (Index i = 0; i < b_.rows(); ++i) b_(i, 0) = uniform<S>(rng, S(-a), S(a));
    }
    dw_.setZero(w_.rows(), w_.cols());
    db_.setZero(b_.rows(), 1);
  }

  [[nodiscard]] Index in_dim() const noexcept { return w_.cols(); }
  [[nodiscard]] Index out_dim() const noexcept { return w_.rows(); }

  /// Computes W x + b. Keeps a reference to `x` for backward.
  /// @pre x.rows() == in_dim()
  const Matrix<S>& forward(const Matrix<S>& x) { return forward(x, kNoEpilogue); }
  const Matrix<S>& forward(Matrix<S>&&) = delete;  // backward needs x to outlive the call

  /// As forward(x), then `then(output(), first_col, num_cols)` on each batch chunk right after
  /// its product, by the thread that computed it (to apply the next element-wise layer while
  /// the chunk is in cache; chunks as for_each_batch_chunk cuts them).
  template <class Epilogue>
  const Matrix<S>& forward(const Matrix<S>& x, Epilogue&& then) {
    GOFRESH_ASSERT(x.rows() == in_dim());
    x_ = &x;
    y_.resize(out_dim(), x.cols());
    for_each_batch_chunk(x.cols(), [&](Index, Index c0, Index n) {
      // Starting from the bias saves the zero-fill that a plain product assignment does.
      y_.middleCols(c0, n).colwise() = b_.col(0);
      gemm_add(y_.middleCols(c0, n), w_, x.middleCols(c0, n));
      then(std::as_const(y_), c0, n);
    });
    return y_;
  }
  template <class Epilogue>
  const Matrix<S>& forward(Matrix<S>&&, Epilogue&&) = delete;

  /// Accumulates dL/dW and dL/db and returns dL/dx for the last forward.
  const Matrix<S>& backward(const Matrix<S>& dy) { return backward(dy, true); }

  /// As backward(dy), computing dL/dx only if `input_grad` (the returned matrix is then empty).
  const Matrix<S>& backward(const Matrix<S>& dy, bool input_grad) {
    return backward(dy, input_grad, kNoEpilogue);
  }

  /// As backward(dy, input_grad), then `then(dx, first_col, num_cols)` on each chunk of dL/dx
  /// right after its product (only if `input_grad`).
  template <class Epilogue>
  const Matrix<S>& backward(const Matrix<S>& dy, bool input_grad, Epilogue&& then) {
    GOFRESH_ASSERT(x_ != nullptr && dy.rows() == out_dim() && dy.cols() == x_->cols());
    const Matrix<S>& x = *x_;
    // dW = dy x^T reduces over the batch: each column chunk computes its partial product, then
    // the partials are summed in chunk order, so the result does not depend on the thread count.
    const Index chunks = num_batch_chunks(x.cols());
    parts_w_.resize(static_cast<std::size_t>(chunks));
    if (input_grad) dx_.resize(in_dim(), x.cols());
    for_each_batch_chunk(x.cols(), [&](Index c, Index c0, Index n) {
      Matrix<S>& part = parts_w_[static_cast<std::size_t>(c)];
      part.resize(out_dim(), in_dim());
      gemm_assign(part, dy.middleCols(c0, n), x.middleCols(c0, n).transpose());
      if (input_grad) {
        gemm_assign(dx_.middleCols(c0, n), w_.transpose(), dy.middleCols(c0, n));
        then(std::as_const(dx_), c0, n);
      }
    });
    // The partial products in chunk order, a block of dW's columns per work item.
    parallel_for_chunks(dw_.cols(), kReduceColumns, [&](Index, Index b, Index e) {
      auto block = dw_.middleCols(b, e - b);
      for (const auto& part : parts_w_) block += part.middleCols(b, e - b);
    });
    db_.col(0) += dy.rowwise().sum();
    return input_grad ? dx_ : empty_;
  }

  /// dL/dx for the last forward without touching the parameter gradients (for a network that
  /// is differentiated with respect to its input only, e.g. a critic in the actor's loss).
  const Matrix<S>& input_gradient(const Matrix<S>& dy) { return input_gradient(dy, kNoEpilogue); }

  /// As input_gradient(dy), then `then(dx, first_col, num_cols)` on each chunk of the result.
  template <class Epilogue>
  const Matrix<S>& input_gradient(const Matrix<S>& dy, Epilogue&& then) {
    GOFRESH_ASSERT(x_ != nullptr && dy.rows() == out_dim() && dy.cols() == x_->cols());
    dx_.resize(in_dim(), dy.cols());
    for_each_batch_chunk(dy.cols(), [&](Index, Index c0, Index n) {
      gemm_assign(dx_.middleCols(c0, n), w_.transpose(), dy.middleCols(c0, n));
      then(std::as_const(dx_), c0, n);
    });
    return dx_;
  }

  /// Output of the last forward.
  [[nodiscard]] const Matrix<S>& output() const noexcept { return y_; }

  void set_training(bool) noexcept {}
  [[nodiscard]] bool is_training() const noexcept { return true; }

  [[nodiscard]] std::vector<Parameter<S>> parameters() {
    return {{&w_, &dw_, "weight"}, {&b_, &db_, "bias"}};
  }
  [[nodiscard]] std::vector<Buffer<S>> buffers() { return {}; }

  [[nodiscard]] Matrix<S>& weight() noexcept { return w_; }
  [[nodiscard]] const Matrix<S>& weight() const noexcept { return w_; }
  /// Bias as an `out x 1` matrix.
  [[nodiscard]] Matrix<S>& bias() noexcept { return b_; }
  [[nodiscard]] const Matrix<S>& bias() const noexcept { return b_; }
  [[nodiscard]] const Matrix<S>& weight_grad() const noexcept { return dw_; }
  [[nodiscard]] const Matrix<S>& bias_grad() const noexcept { return db_; }

 private:
  static constexpr auto kNoEpilogue = [](const Matrix<S>&, Index, Index) {};
  // Columns of dW per work item when summing the per-chunk partial products.
  static constexpr Index kReduceColumns = 64;

  Matrix<S> w_, b_, dw_, db_;
  const Matrix<S>* x_ = nullptr;
  Matrix<S> y_, dx_, empty_;
  std::vector<Matrix<S>> parts_w_;  // per-chunk weight-gradient partials
};

}  // namespace gofresh::nn

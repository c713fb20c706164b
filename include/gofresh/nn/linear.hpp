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
#include "gofresh/nn/chunked_form.hpp"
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
    begin_forward(x);
    for_each_batch_chunk(x.cols(), [&](Index, Index c0, Index n) {
      forward_chunk(c0, n);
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
    begin_backward(dy, input_grad);
    for_each_batch_chunk(dy.cols(), [&](Index c, Index c0, Index n) {
      backward_chunk(c, c0, n);
      if (input_grad) then(std::as_const(dx_), c0, n);
    });
    reduce_all(*this);
    return input_grad ? dx_ : empty_;
  }

  /// dL/dx for the last forward without touching the parameter gradients (for a network that
  /// is differentiated with respect to its input only, e.g. a critic in the actor's loss).
  const Matrix<S>& input_gradient(const Matrix<S>& dy) { return input_gradient(dy, kNoEpilogue); }

  /// As input_gradient(dy), then `then(dx, first_col, num_cols)` on each chunk of the result.
  template <class Epilogue>
  const Matrix<S>& input_gradient(const Matrix<S>& dy, Epilogue&& then) {
    begin_input_gradient(dy);
    for_each_batch_chunk(dy.cols(), [&](Index, Index c0, Index n) {
      input_gradient_chunk(c0, n);
      then(std::as_const(dx_), c0, n);
    });
    return dx_;
  }

  /// @name Chunked form
  /// For a caller that runs a whole network on each batch chunk inside one parallel loop
  /// (chunks as for_each_batch_chunk cuts them): a `begin_` call on one thread, then the
  /// `_chunk` call for every chunk (any thread, disjoint columns), in the order forward,
  /// backward or input gradient as above. The backward then needs every `reduce_item(k)`,
  /// k < reduce_items() (any thread, any order), to sum the chunks' weight-gradient partials in
  /// chunk order into dL/dW and dL/db. The same operations on the same values as the calls
  /// above, so the results are the same to the bit.
  /// @{
  /// Starts a forward of `x`, kept by reference until the backward.
  void begin_forward(const Matrix<S>& x) {
    GOFRESH_ASSERT(x.rows() == in_dim());
    x_ = &x;
    y_.resize(out_dim(), x.cols());
  }
  void begin_forward(Matrix<S>&&) = delete;
  /// Columns [c0, c0 + n) of the output.
  void forward_chunk(Index c0, Index n) {
    // Starting from the bias saves the zero-fill that a plain product assignment does.
    y_.middleCols(c0, n).colwise() = b_.col(0);
    gemm_add(y_.middleCols(c0, n), w_, x_->middleCols(c0, n));
  }
  /// Starts a backward of dL/dy `dy` (kept by reference until the last reduce_item), with
  /// dL/dx if `input_grad`.
  void begin_backward(const Matrix<S>& dy, bool input_grad) {
    GOFRESH_ASSERT(x_ != nullptr && dy.rows() == out_dim() && dy.cols() == x_->cols());
    dy_ = &dy;
    input_grad_ = input_grad;
    parts_w_.resize(static_cast<std::size_t>(num_batch_chunks(dy.cols())));
    if (input_grad) dx_.resize(in_dim(), dy.cols());
  }
  void begin_backward(Matrix<S>&&, bool) = delete;
  /// Chunk `c` (columns [c0, c0 + n)): its weight-gradient partial, and its columns of dL/dx.
  void backward_chunk(Index c, Index c0, Index n) {
    // dW = dy x^T reduces over the batch: each chunk computes its partial product, and
    // reduce_item sums them in chunk order, so the result does not depend on the thread count.
    Matrix<S>& part = parts_w_[static_cast<std::size_t>(c)];
    part.resize(out_dim(), in_dim());
    gemm_assign(part, dy_->middleCols(c0, n), x_->middleCols(c0, n).transpose());
    if (input_grad_) gemm_assign(dx_.middleCols(c0, n), w_.transpose(), dy_->middleCols(c0, n));
  }
  /// Work items of the backward's reduction: a block of dW's columns each, then dL/db.
  [[nodiscard]] Index reduce_items() const noexcept {
    return (in_dim() + kReduceColumns - 1) / kReduceColumns + 1;
  }
  void reduce_item(Index k) {
    const Index b = k * kReduceColumns;
    if (b >= in_dim()) {
      db_.col(0) += dy_->rowwise().sum();
      return;
    }
    auto block = dw_.middleCols(b, std::min(kReduceColumns, in_dim() - b));
    for (const auto& part : parts_w_) block += part.middleCols(b, block.cols());
  }
  /// Starts dL/dx of dL/dy `dy` for the last forward, parameter gradients untouched.
  void begin_input_gradient(const Matrix<S>& dy) {
    GOFRESH_ASSERT(x_ != nullptr && dy.rows() == out_dim() && dy.cols() == x_->cols());
    dy_ = &dy;
    dx_.resize(in_dim(), dy.cols());
  }
  void begin_input_gradient(Matrix<S>&&) = delete;
  /// Columns [c0, c0 + n) of dL/dx.
  void input_gradient_chunk(Index c0, Index n) {
    gemm_assign(dx_.middleCols(c0, n), w_.transpose(), dy_->middleCols(c0, n));
  }
  /// dL/dx of the last backward (with input_grad) or input gradient.
  [[nodiscard]] const Matrix<S>& input_grad() const noexcept { return dx_; }
  /// @}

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
  const Matrix<S>* dy_ = nullptr;
  bool input_grad_ = false;
  Matrix<S> y_, dx_, empty_;
  std::vector<Matrix<S>> parts_w_;  // per-chunk weight-gradient partials
};

}  // namespace gofresh::nn

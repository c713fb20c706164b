/// @file
/// Element-wise activation layers.
#pragma once

#include <vector>

#include "gofresh/core/types.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

namespace detail {

/// Shared plumbing of the parameter-free element-wise layers; `Op` gives f(x) and f'(x) from y.
template <Scalar S, class Op>
class Elementwise {
 public:
  using scalar_type = S;

  const Matrix<S>& forward(const Matrix<S>& x) {
    begin_forward(x.rows(), x.cols());
    for_each_batch_chunk(x.cols(), [&](Index, Index c0, Index n) { forward_chunk(x, c0, n); });
    return y_;
  }
  const Matrix<S>& forward(Matrix<S>&&) = delete;

  const Matrix<S>& backward(const Matrix<S>& dy) {
    begin_backward(dy.rows(), dy.cols());
    for_each_batch_chunk(dy.cols(), [&](Index, Index c0, Index n) { backward_chunk(dy, c0, n); });
    return dx_;
  }

  /// The chunked form, for a layer that applies this one to each chunk of its own output while
  /// the chunk is still in cache (MLP fuses it into the Linear before it): begin_forward, then
  /// forward_chunk for every chunk of the batch (any thread, disjoint columns); the same for
  /// backward, after a forward of the same batch.
  void begin_forward(Index rows, Index cols) { y_.resize(rows, cols); }
  /// Columns [c0, c0 + n) of the output from those of `x`.
  void forward_chunk(const Matrix<S>& x, Index c0, Index n) {
    y_.middleCols(c0, n) = Op::value(x.middleCols(c0, n).array()).matrix();
  }
  void begin_backward(Index rows, Index cols) { dx_.resize(rows, cols); }
  /// Columns [c0, c0 + n) of dL/dx from those of `dy`.
  void backward_chunk(const Matrix<S>& dy, Index c0, Index n) {
    dx_.middleCols(c0, n) =
        Op::backward(dy.middleCols(c0, n).array(), y_.middleCols(c0, n).array()).matrix();
  }
  /// dL/dx of the last backward.
  [[nodiscard]] const Matrix<S>& input_grad() const noexcept { return dx_; }

  void set_training(bool) noexcept {}
  [[nodiscard]] bool is_training() const noexcept { return true; }
  [[nodiscard]] std::vector<Parameter<S>> parameters() { return {}; }
  [[nodiscard]] std::vector<Buffer<S>> buffers() { return {}; }
  /// Output of the last forward.
  [[nodiscard]] const Matrix<S>& output() const noexcept { return y_; }

 private:
  Matrix<S> y_, dx_;
};

// value(x) = f(x); backward(dy, y) = dy .* f'(x) written in terms of y = f(x).
struct TanhOp {
  static auto value(const auto& x) { return x.tanh(); }
  static auto backward(const auto& dy, const auto& y) { return dy * (1 - y.square()); }
};

struct ReLUOp {
  static auto value(const auto& x) { return x.max(0); }
  static auto backward(const auto& dy, const auto& y) { return (y > 0).select(dy, 0); }
};

}  // namespace detail

/// Hyperbolic tangent, y = tanh(x).
template <Scalar S>
class Tanh : public detail::Elementwise<S, detail::TanhOp> {};

/// Rectifier, y = max(x, 0); the derivative at 0 is taken as 0, as in PyTorch.
template <Scalar S>
class ReLU : public detail::Elementwise<S, detail::ReLUOp> {};

}  // namespace gofresh::nn

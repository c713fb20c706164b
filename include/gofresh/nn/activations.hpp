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
    y_.resize(x.rows(), x.cols());
    for_each_batch_chunk(x.cols(), [&](Index, Index c0, Index n) {
      y_.middleCols(c0, n) = Op::value(x.middleCols(c0, n).array()).matrix();
    });
    return y_;
  }
  const Matrix<S>& forward(Matrix<S>&&) = delete;

  const Matrix<S>& backward(const Matrix<S>& dy) {
    dx_.resize(dy.rows(), dy.cols());
    for_each_batch_chunk(dy.cols(), [&](Index, Index c0, Index n) {
      dx_.middleCols(c0, n) =
          Op::backward(dy.middleCols(c0, n).array(), y_.middleCols(c0, n).array()).matrix();
    });
    return dx_;
  }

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

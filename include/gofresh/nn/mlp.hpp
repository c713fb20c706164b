/// @file
/// Multi-layer perceptron composed at compile time from a normalisation and an activation.
#pragma once

#include <concepts>
#include <string>
#include <type_traits>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/activations.hpp"
#include "gofresh/nn/batch_norm.hpp"
#include "gofresh/nn/linear.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

/// Sizes and initialisation of an MLP.
struct MLPConfig {
  Index input_dim = 0;
  std::vector<Index> hidden;  ///< width of each hidden layer; may be empty (a single Linear)
  Index output_dim = 0;
  Init init = Init::kPyTorchDefault;
  BatchNormConfig batch_norm{};  ///< used when the MLP's Norm is BatchNorm1d
};

/// (Linear -> Norm -> Activation) for each hidden width, then a final Linear.
///
/// `Norm` is BatchNorm1d or NoNorm, `Activation` is Tanh or ReLU (or any layer template of the
/// same shape). This is the shape of every network in GO-FRESH: the RNet encoder
/// `MLP<S, Tanh, BatchNorm1d>`, its comparator `MLP<S, ReLU, BatchNorm1d>` and SAC's trunks
/// `MLP<S, ReLU>`.
template <Scalar S, template <class> class Activation, template <class> class Norm = NoNorm>
class MLP {
 public:
  using scalar_type = S;

  MLP() = default;

  /// @throws std::invalid_argument for a non-positive dimension.
  MLP(const MLPConfig& config, Rng& rng) : config_(config) {
    GOFRESH_EXPECTS(config.input_dim > 0,
                    cat("MLP: input_dim must be positive, got ", config.input_dim));
    GOFRESH_EXPECTS(config.output_dim > 0,
                    cat("MLP: output_dim must be positive, got ", config.output_dim));
    Index in = config.input_dim;
    for (std::size_t i = 0; i < config.hidden.size(); ++i) {
      const Index h = config.hidden[i];
      GOFRESH_EXPECTS(h > 0, cat("MLP: hidden[", i, "] must be positive, got ", h));
      linear_.emplace_back(in, h, rng, config.init);
      norm_.emplace_back(h, config.batch_norm);
      act_.emplace_back();
      in = h;
    }
    linear_.emplace_back(in, config.output_dim, rng, config.init);
  }

  [[nodiscard]] Index input_dim() const noexcept { return config_.input_dim; }
  [[nodiscard]] Index output_dim() const noexcept { return config_.output_dim; }
  [[nodiscard]] const MLPConfig& config() const noexcept { return config_; }

  /// Runs the network on a batch (`input_dim x batch`); the input is copied, so any block
  /// expression may be passed. Returns `output_dim x batch`.
  template <class Derived>
  const Matrix<S>& forward(const Eigen::MatrixBase<Derived>& x) {
    return forward(x, [](const Matrix<S>&, Index, Index) {});
  }

  /// As forward(x), then `then(output(), first_col, num_cols)` on each batch chunk of the
  /// output right after its product (see Linear::forward), e.g. to apply an activation.
  template <class Derived, class Epilogue>
  const Matrix<S>& forward(const Eigen::MatrixBase<Derived>& x, Epilogue&& then) {
    GOFRESH_EXPECTS(x.rows() == input_dim(),
                    cat("MLP: input has ", x.rows(), " rows, expected ", input_dim()));
    input_ = x;
    const Matrix<S>* h = &input_;
    for (std::size_t i = 0; i < act_.size(); ++i) {
      if constexpr (kFused) {
        // The activation runs on each chunk of the product right after it, while it is in
        // cache, in the same parallel loop: the same operations on the same values.
        act_[i].begin_forward(linear_[i].out_dim(), h->cols());
        linear_[i].forward(*h, [&a = act_[i]](const Matrix<S>& y, Index c0, Index n) {
          a.forward_chunk(y, c0, n);
        });
        h = &act_[i].output();
      } else {
        h = &linear_[i].forward(*h);
        h = &norm_[i].forward(*h);
        h = &act_[i].forward(*h);
      }
    }
    return linear_.back().forward(*h, then);
  }

  /// Back-propagates dL/dy of the last forward, accumulating parameter gradients. Returns
  /// dL/dx if `input_grad`, otherwise an empty matrix (saving the first layer's product).
  const Matrix<S>& backward(const Matrix<S>& dy, bool input_grad = false) {
    if constexpr (kFused) {
      const Matrix<S>& g = back_through_hidden(
          dy, [](Linear<S>& l, const Matrix<S>& d, auto&& then) { l.backward(d, true, then); });
      return linear_[0].backward(g, input_grad);
    } else {
      const Matrix<S>* g = &linear_.back().backward(dy, !act_.empty() || input_grad);
      for (std::size_t i = act_.size(); i-- > 0;) {
        g = &act_[i].backward(*g);
        g = &norm_[i].backward(*g);
        g = &linear_[i].backward(*g, i > 0 || input_grad);
      }
      return *g;
    }
  }

  /// dL/dx for the last forward, leaving the parameter gradients alone. Only for networks
  /// without BatchNorm in training mode, whose input gradient needs its batch statistics.
  const Matrix<S>& input_gradient(const Matrix<S>& dy) {
    static_assert(std::is_same_v<Norm<S>, NoNorm<S>>,
                  "MLP::input_gradient: only for networks without normalisation");
    if constexpr (!kFused) {
      const Matrix<S>* g = &linear_.back().input_gradient(dy);
      for (std::size_t i = act_.size(); i-- > 0;) {
        g = &act_[i].backward(*g);
        g = &linear_[i].input_gradient(*g);
      }
      return *g;
    } else {
      const Matrix<S>& g = back_through_hidden(
          dy, [](Linear<S>& l, const Matrix<S>& d, auto&& then) { l.input_gradient(d, then); });
      return linear_[0].input_gradient(g);
    }
  }

  /// Output of the last forward.
  [[nodiscard]] const Matrix<S>& output() const { return linear_.back().output(); }

  void set_training(bool training) {
    for (auto& n : norm_) n.set_training(training);
    training_ = training;
  }
  [[nodiscard]] bool is_training() const noexcept { return training_; }

  /// Parameters in layer order, named "<layer>.<name>" (layer i counts Linear, Norm and
  /// Activation modules in sequence, like PyTorch's nn.Sequential).
  [[nodiscard]] std::vector<Parameter<S>> parameters() {
    std::vector<Parameter<S>> out;
    for_each_module(
        [&](auto& m, const std::string& prefix) { append_prefixed(out, m.parameters(), prefix); });
    return out;
  }

  [[nodiscard]] std::vector<Buffer<S>> buffers() {
    std::vector<Buffer<S>> out;
    for_each_module(
        [&](auto& m, const std::string& prefix) { append_prefixed(out, m.buffers(), prefix); });
    return out;
  }

  /// Number of hidden blocks.
  [[nodiscard]] std::size_t num_hidden() const noexcept { return act_.size(); }
  [[nodiscard]] Linear<S>& linear(std::size_t i) { return linear_.at(i); }
  [[nodiscard]] const Linear<S>& linear(std::size_t i) const { return linear_.at(i); }
  [[nodiscard]] Norm<S>& norm(std::size_t i) { return norm_.at(i); }
  [[nodiscard]] const Norm<S>& norm(std::size_t i) const { return norm_.at(i); }

 private:
  template <class F>
  void for_each_module(F&& f) {
    int k = 0;
    for (std::size_t i = 0; i < act_.size(); ++i) {
      f(linear_[i], std::to_string(k++));
      if constexpr (!std::is_same_v<Norm<S>, NoNorm<S>>) f(norm_[i], std::to_string(k++));
      f(act_[i], std::to_string(k++));
    }
    f(linear_.back(), std::to_string(k));
  }

  // dL/d(output of the first Linear) from dL/dy, the fused way: for each Linear after the first,
  // last to first, `step(linear, its dy, then)` runs its backward or input gradient with `then`
  // applying the activation before it to each chunk of the result.
  template <class Step>
  const Matrix<S>& back_through_hidden(const Matrix<S>& dy, Step&& step) {
    const Matrix<S>* g = &dy;
    for (std::size_t i = act_.size(); i > 0; --i) {
      auto& a = act_[i - 1];
      a.begin_backward(linear_[i].in_dim(), g->cols());
      step(linear_[i], *g,
           [&a](const Matrix<S>& dx, Index c0, Index n) { a.backward_chunk(dx, c0, n); });
      g = &a.input_grad();
    }
    return *g;
  }

  // Without normalisation, and with an activation that offers the chunked form (Tanh, ReLU),
  // each activation runs inside the parallel loop of the Linear next to it.
  static constexpr bool kFused =
      std::is_same_v<Norm<S>, NoNorm<S>> && requires(Activation<S> & a, const Matrix<S>& m) {
    a.begin_forward(Index{1}, Index{1});
    a.forward_chunk(m, Index{0}, Index{1});
    a.begin_backward(Index{1}, Index{1});
    a.backward_chunk(m, Index{0}, Index{1});
    { a.input_grad() } -> std::same_as<const Matrix<S>&>;
  };

  MLPConfig config_;
  std::vector<Linear<S>> linear_;
  std::vector<Norm<S>> norm_;
  std::vector<Activation<S>> act_;
  Matrix<S> input_;
  bool training_ = true;
};

}  // namespace gofresh::nn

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
#include "gofresh/nn/chunked_form.hpp"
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

  /// Whether the network has the chunked form below: without normalisation, and with an
  /// activation that has the chunked form (Tanh, ReLU). Such a network also runs each forward
  /// and backward as one parallel loop over the batch chunks.
  static constexpr bool kChunked =
      std::is_same_v<Norm<S>, NoNorm<S>> && requires(Activation<S> & a, const Matrix<S>& m) {
    a.begin_forward(Index{1}, Index{1});
    a.forward_chunk(m, Index{0}, Index{1});
    a.begin_backward(Index{1}, Index{1});
    a.backward_chunk(m, Index{0}, Index{1});
    { a.input_grad() } -> std::same_as<const Matrix<S>&>;
  };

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
  /// Multiply-adds of the linear layers' forward pass per batch column.
  [[nodiscard]] Index multiply_adds_per_column() const noexcept {
    Index total = 0;
    for (const auto& l : linear_) total += l.in_dim() * l.out_dim();
    return total;
  }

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
    if constexpr (kChunked) {
      // The whole network on each chunk in one parallel loop, each activation right after the
      // product before it while the chunk is in cache: the same operations on the same values.
      begin_forward(x);
      for_each_batch_chunk(x.cols(), [&](Index, Index c0, Index n) {
        forward_chunk(x, c0, n);
        then(output(), c0, n);
      });
      return output();
    } else {
      GOFRESH_EXPECTS(x.rows() == input_dim(),
                      cat("MLP: input has ", x.rows(), " rows, expected ", input_dim()));
      input_ = x;
      const Matrix<S>* h = &input_;
      for (std::size_t i = 0; i < act_.size(); ++i) {
        h = &linear_[i].forward(*h);
        h = &norm_[i].forward(*h);
        h = &act_[i].forward(*h);
      }
      return linear_.back().forward(*h, then);
    }
  }

  /// Back-propagates dL/dy of the last forward, accumulating parameter gradients. Returns
  /// dL/dx if `input_grad`, otherwise an empty matrix (saving the first layer's product).
  const Matrix<S>& backward(const Matrix<S>& dy, bool input_grad = false) {
    if constexpr (kChunked) {
      begin_backward(dy, input_grad);
      for_each_batch_chunk(dy.cols(),
                           [&](Index c, Index c0, Index n) { backward_chunk(c, c0, n); });
      reduce_all(*this);
      return input_grad ? this->input_grad() : empty_;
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
    if constexpr (kChunked) {
      begin_input_gradient(dy);
      for_each_batch_chunk(dy.cols(),
                           [&](Index, Index c0, Index n) { input_gradient_chunk(c0, n); });
      return input_grad();
    } else {
      const Matrix<S>* g = &linear_.back().input_gradient(dy);
      for (std::size_t i = act_.size(); i-- > 0;) {
        g = &act_[i].backward(*g);
        g = &linear_[i].input_gradient(*g);
      }
      return *g;
    }
  }

  /// @name Chunked form
  /// Without normalisation, and with an activation that has the chunked form (Tanh, ReLU): the
  /// calls of Linear's chunked form, for the whole network (see Linear). A `begin_` call on one
  /// thread, then the `_chunk` call for every batch chunk (any thread, disjoint columns); a
  /// backward then needs every `reduce_item(k)`, k < reduce_items(). Lets a caller run several
  /// networks on each chunk inside one parallel loop.
  /// @{
  /// Starts a forward of the batch `x` (`input_dim x cols`), which forward_chunk then reads.
  /// @throws std::invalid_argument if `x` has the wrong number of rows.
  template <class Derived>
  void begin_forward(const Eigen::MatrixBase<Derived>& x) requires kChunked {
    GOFRESH_EXPECTS(x.rows() == input_dim(),
                    cat("MLP: input has ", x.rows(), " rows, expected ", input_dim()));
    const Index cols = x.cols();
    input_.resize(input_dim(), cols);
    const Matrix<S>* h = &input_;
    for (std::size_t i = 0; i < act_.size(); ++i) {
      linear_[i].begin_forward(*h);
      act_[i].begin_forward(linear_[i].out_dim(), cols);
      h = &act_[i].output();
    }
    linear_.back().begin_forward(*h);
  }
  /// Columns [c0, c0 + n) of the output, from those of `x` (the batch given to begin_forward).
  template <class Derived>
  void forward_chunk(const Eigen::MatrixBase<Derived>& x, Index c0, Index n) requires kChunked {
    input_.middleCols(c0, n) = x.middleCols(c0, n);
    for (std::size_t i = 0; i < act_.size(); ++i) {
      linear_[i].forward_chunk(c0, n);
      act_[i].forward_chunk(linear_[i].output(), c0, n);
    }
    linear_.back().forward_chunk(c0, n);
  }
  /// Starts a backward of dL/dy `dy` (kept by reference until the last reduce_item), with
  /// dL/dx if `input_grad`.
  void begin_backward(const Matrix<S>& dy, bool input_grad) requires kChunked {
    begin_back(dy, [input_grad](Linear<S>& l, const Matrix<S>& d, bool first) {
      l.begin_backward(d, !first || input_grad);
    });
  }
  void begin_backward(Matrix<S>&&, bool) = delete;
  /// Chunk `c` (columns [c0, c0 + n)) of the backward.
  void backward_chunk(Index c, Index c0, Index n) requires kChunked {
    chunk_back(c0, n, [c](Linear<S>& l, Index b, Index m) { l.backward_chunk(c, b, m); });
  }
  /// Work items of the backward's reduction (each Linear's, in layer order).
  [[nodiscard]] Index reduce_items() const noexcept requires kChunked {
    Index k = 0;
    for (const auto& l : linear_) k += l.reduce_items();
    return k;
  }
  void reduce_item(Index k) requires kChunked {
    for (auto& l : linear_) {
      if (k < l.reduce_items()) return l.reduce_item(k);
      k -= l.reduce_items();
    }
  }
  /// Starts dL/dx of dL/dy `dy` (kept by reference) for the last forward, parameter
  /// gradients untouched.
  void begin_input_gradient(const Matrix<S>& dy) requires kChunked {
    begin_back(dy, [](Linear<S>& l, const Matrix<S>& d, bool) { l.begin_input_gradient(d); });
  }
  void begin_input_gradient(Matrix<S>&&) = delete;
  /// Columns [c0, c0 + n) of the input gradient.
  void input_gradient_chunk(Index c0, Index n) requires kChunked {
    chunk_back(c0, n, [](Linear<S>& l, Index b, Index m) { l.input_gradient_chunk(b, m); });
  }
  /// dL/dx of the last backward (with input_grad) or input gradient.
  [[nodiscard]] const Matrix<S>& input_grad() const noexcept requires kChunked {
    return linear_[0].input_grad();
  }
  /// @}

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

  // Sets up a backward pass, last layer to first: `begin(linear, its dy, is_first)`, each
  // hidden layer's dy being the input gradient of the activation after it.
  template <class Begin>
  void begin_back(const Matrix<S>& dy, Begin&& begin) {
    const Matrix<S>* g = &dy;
    for (std::size_t i = act_.size(); i > 0; --i) {
      begin(linear_[i], *g, false);
      act_[i - 1].begin_backward(linear_[i].in_dim(), dy.cols());
      g = &act_[i - 1].input_grad();
    }
    begin(linear_[0], *g, true);
  }

  // One chunk of a backward pass, last layer to first: `step(linear, c0, n)`, then the
  // activation before it on the chunk of its input gradient.
  template <class Step>
  void chunk_back(Index c0, Index n, Step&& step) {
    for (std::size_t i = act_.size(); i > 0; --i) {
      step(linear_[i], c0, n);
      act_[i - 1].backward_chunk(linear_[i].input_grad(), c0, n);
    }
    step(linear_[0], c0, n);
  }

  MLPConfig config_;
  std::vector<Linear<S>> linear_;
  std::vector<Norm<S>> norm_;
  std::vector<Activation<S>> act_;
  Matrix<S> input_, empty_;
  bool training_ = true;
};

}  // namespace gofresh::nn

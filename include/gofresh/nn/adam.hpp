/// @file
/// Adam optimiser with PyTorch's semantics (torch.optim.Adam, non-amsgrad).
#pragma once

#include <cmath>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

/// Adam hyper-parameters; defaults are PyTorch's.
struct AdamConfig {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  /// L2 penalty added to the gradient (g += weight_decay * theta), as torch.optim.Adam does;
  /// not AdamW's decoupled decay.
  double weight_decay = 0.0;
};

/// Adam over a fixed list of parameters (Kingma & Ba, 2015).
///
/// Per step t: g = grad + wd theta; m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
/// theta -= (lr / (1 - b1^t)) m / (sqrt(v) / sqrt(1 - b2^t) + eps), the exact order of
/// operations of PyTorch's implementation.
template <Scalar S>
class Adam {
 public:
  Adam() = default;

  /// @throws std::invalid_argument for a negative learning rate, betas outside [0, 1), a
  /// non-positive eps or a negative weight decay.
  Adam(std::vector<Parameter<S>> params, AdamConfig config)
      : params_(std::move(params)), config_(config) {
    GOFRESH_EXPECTS(config.lr >= 0, cat("Adam: lr must be >= 0, got ", config.lr));
    GOFRESH_EXPECTS(config.beta1 >= 0 && config.beta1 < 1,
                    cat("Adam: beta1 must be in [0, 1), got ", config.beta1));
    GOFRESH_EXPECTS(config.beta2 >= 0 && config.beta2 < 1,
                    cat("Adam: beta2 must be in [0, 1), got ", config.beta2));
    GOFRESH_EXPECTS(config.eps > 0, cat("Adam: eps must be > 0, got ", config.eps));
    GOFRESH_EXPECTS(config.weight_decay >= 0,
                    cat("Adam: weight_decay must be >= 0, got ", config.weight_decay));
    for (const auto& p : params_) {
      m_.push_back(Matrix<S>::Zero(p.value->rows(), p.value->cols()));
      v_.push_back(Matrix<S>::Zero(p.value->rows(), p.value->cols()));
    }
    slices_ = parameter_slices(params_);
    for (const auto& p : params_) elements_ += p.value->size();
  }

  /// Applies one update from the current gradients (which are left as they are).
  void step() {
    ++t_;
    const auto b1 = static_cast<S>(config_.beta1);
    const auto b2 = static_cast<S>(config_.beta2);
    const auto wd = static_cast<S>(config_.weight_decay);
    const auto eps = static_cast<S>(config_.eps);
    const double bias1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
    const double bias2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
    const auto step_size = static_cast<S>(config_.lr / bias1);
    const auto sqrt_bias2 = static_cast<S>(std::sqrt(bias2));
    // Element-wise, so the slices can go to any thread; a small network's update (the maze
    // RNet's 6 k parameters: 2.6 us on one thread, 6.4 us on two) stays on the caller.
    const auto update = [&](Index k) {
      const ParameterSlice& sl = slices_[static_cast<std::size_t>(k)];
      auto theta = slice_of(*params_[sl.index].value, sl);
      auto g = slice_of(*params_[sl.index].grad, sl);
      auto m = slice_of(m_[sl.index], sl);
      auto v = slice_of(v_[sl.index], sl);
      if (wd != S(0)) {
        m = b1 * m + (S(1) - b1) * (g + wd * theta);
        v = b2 * v + (S(1) - b2) * (g + wd * theta).square();
      } else {
        m = b1 * m + (S(1) - b1) * g;
        v = b2 * v + (S(1) - b2) * g.square();
      }
      theta -= step_size * m / (v.sqrt() / sqrt_bias2 + eps);
    };
    const auto n = static_cast<Index>(slices_.size());
    if (elements_ < kParallelFrom)
      for (Index k = 0; k < n; ++k) update(k);
    else
      parallel_for(n, update);
  }

  /// Zeroes the gradients of the optimised parameters.
  void zero_grad() { nn::zero_grad(params_); }

  [[nodiscard]] const AdamConfig& config() const noexcept { return config_; }
  /// Changes the learning rate (e.g. for a schedule).
  void set_lr(double lr) {
    GOFRESH_EXPECTS(lr >= 0, cat("Adam: lr must be >= 0, got ", lr));
    config_.lr = lr;
  }
  [[nodiscard]] long long steps() const noexcept { return t_; }

  /// Writes the step count and moment estimates.
  void save(ByteWriter& out) const {
    out.write<std::int64_t>(t_);
    out.write<std::uint64_t>(m_.size());
    for (std::size_t i = 0; i < m_.size(); ++i) {
      out.write_matrix(m_[i]);
      out.write_matrix(v_[i]);
    }
  }

  /// Restores what save() wrote.
  /// @throws IoError if the optimiser state does not match these parameters.
  void load(ByteReader& in) {
    const auto t = in.read<std::int64_t>("adam.step");
    if (t < 0) in.fail("adam.step", cat("negative step count ", t));
    const auto n = in.read<std::uint64_t>("adam.count");
    if (n != m_.size()) in.fail("adam.count", cat(n, " moment pairs, expected ", m_.size()));
    for (std::size_t i = 0; i < m_.size(); ++i) {
      in.read_matrix_into(m_[i], "adam.m." + params_[i].name);
      in.read_matrix_into(v_[i], "adam.v." + params_[i].name);
    }
    t_ = t;
  }

 private:
  // Parameters below which step() runs on the calling thread.
  static constexpr Index kParallelFrom = 16'384;

  std::vector<Parameter<S>> params_;
  AdamConfig config_;
  std::vector<Matrix<S>> m_, v_;
  std::vector<ParameterSlice> slices_;
  Index elements_ = 0;
  long long t_ = 0;
};

}  // namespace gofresh::nn

/// @file
/// Self-supervised training of the Siamese RNet (paper, "Reachability network";
/// go_fresh/rnet/utils.py of facebookresearch/go-fresh).
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/nn/adam.hpp"
#include "gofresh/reachability/pair_sampler.hpp"
#include "gofresh/reachability/rnet.hpp"

namespace gofresh {

/// Optimisation settings; defaults are the reference's maze run (lr 1e-3, 100 epochs of
/// 500,000 pairs, 100,000 validation pairs, batch 512, weight decay 1e-5).
struct RNetTrainerConfig {
  double lr = 1e-3;
  double weight_decay = 1e-5;
  Index batch_size = 512;
  Index epochs = 100;
  Index train_pairs = 500000;  ///< per epoch
  Index val_pairs = 100000;    ///< per epoch
  std::uint64_t seed = 0;
  /// Flush subnormal floats to zero while training (see core/floating_point.hpp): Adam's
  /// moments of parameters whose gradients vanish otherwise fall into x86's slow subnormal
  /// path. The caller's mode is restored on return.
  bool flush_denormals = true;

  /// @throws std::invalid_argument naming the first bad field.
  void validate() const {
    GOFRESH_EXPECTS(lr > 0, cat("RNetTrainerConfig: lr must be > 0, got ", lr));
    GOFRESH_EXPECTS(weight_decay >= 0,
                    cat("RNetTrainerConfig: weight_decay must be >= 0, got ", weight_decay));
    GOFRESH_EXPECTS(
        batch_size >= 2,
        cat("RNetTrainerConfig: batch_size must be >= 2 (BatchNorm), got ", batch_size));
    GOFRESH_EXPECTS(epochs >= 1, cat("RNetTrainerConfig: epochs must be >= 1, got ", epochs));
    GOFRESH_EXPECTS(train_pairs >= batch_size,
                    cat("RNetTrainerConfig: train_pairs must be >= batch_size, got ", train_pairs));
    GOFRESH_EXPECTS(val_pairs >= 0,
                    cat("RNetTrainerConfig: val_pairs must be >= 0, got ", val_pairs));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const RNetTrainerConfig& c, F&& f) {
  f("lr", c.lr);
  f("weight_decay", c.weight_decay);
  f("batch_size", c.batch_size);
  f("epochs", c.epochs);
  f("train_pairs", c.train_pairs);
  f("val_pairs", c.val_pairs);
  f("seed", c.seed);
  f("flush_denormals", c.flush_denormals);
}

/// Metrics of one training epoch.
struct RNetEpoch {
  Index epoch = 0;
  double train_loss = 0;      ///< mean BCE over the epoch's training batches
  double val_loss = NAN;      ///< mean BCE on the validation pairs (evaluation mode)
  double val_accuracy = NAN;  ///< fraction of validation pairs with (logit > 0) == label
  double seconds = 0;
};

namespace detail {

// Gathers the observations of a batch of pairs into `from` and `to` (obs_dim x B).
template <Scalar S>
void gather_pairs(const EpisodeDataset& data, const std::vector<StatePair>& pairs, Index begin,
                  Index count, Matrix<S>& from, Matrix<S>& to, RowVector<S>& labels) {
  from.resize(data.obs_dim(), count);
  to.resize(data.obs_dim(), count);
  labels.resize(count);
  for (Index k = 0; k < count; ++k) {
    const StatePair& p = pairs[static_cast<std::size_t>(begin + k)];
    from.col(k) = data.observation(p.from).template cast<S>();
    to.col(k) = data.observation(p.to).template cast<S>();
    labels(k) = p.positive ? S(1) : S(0);
  }
}

// Mean binary cross-entropy with logits (numerically stable form) and its gradient.
template <Scalar S>
double bce_with_logits(const RowVector<S>& logits, const RowVector<S>& labels, RowVector<S>* grad) {
  double loss = 0;
  const auto n = static_cast<double>(logits.size());
  if (grad != nullptr) grad->resize(logits.size());
  for (Index i = 0; i < logits.size(); ++i) {
    const double x = static_cast<double>(logits(i));
    const double y = static_cast<double>(labels(i));
    loss += std::max(x, 0.0) - x * y + std::log1p(std::exp(-std::abs(x)));
    if (grad != nullptr) (*grad)(i) = static_cast<S>((1.0 / (1.0 + std::exp(-x)) - y) / n);
  }
  return loss / n;
}

}  // namespace detail

/// Trains `net` on pairs from `sampler` and returns the per-epoch metrics. Each epoch draws
/// `train_pairs` fresh training pairs (in parallel, deterministically from the seed), takes
/// Adam steps on BCE-with-logits over batches of `batch_size`, then measures validation loss
/// and accuracy in evaluation mode on `val_pairs` fresh validation pairs (skipped when the
/// sampler has no validation episodes). The network is left in evaluation mode.
/// @throws std::runtime_error when the loss stops being finite (data a float network cannot
/// train on); the network is then unusable.
/// `on_epoch` (optional) sees each epoch's metrics as they come.
template <Scalar S>
std::vector<RNetEpoch> train_rnet(SiameseRNet<S>& net, const EpisodeDataset& data,
                                  const PairSampler& sampler, const RNetTrainerConfig& config,
                                  const std::function<void(const RNetEpoch&)>& on_epoch = {}) {
  config.validate();
  const ScopedFlushDenormals fp(config.flush_denormals);
  GOFRESH_EXPECTS(data.obs_dim() == net.config().obs_dim,
                  cat("train_rnet: dataset observations have ", data.obs_dim(),
                      " dimensions, the RNet expects ", net.config().obs_dim));
  nn::Adam<S> adam(net.parameters(), {.lr = config.lr, .weight_decay = config.weight_decay});
  Rng rng(config.seed);
  std::vector<RNetEpoch> history;
  Matrix<S> from, to;
  RowVector<S> labels, grad;
  for (Index epoch = 0; epoch < config.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    RNetEpoch m;
    m.epoch = epoch;
    net.set_training(true);
    // One random stream per training batch.
    const auto pairs =
        sampler.sample_many(rng, config.train_pairs, Split::kTrain, config.batch_size);
    const Index batches = config.train_pairs / config.batch_size;  // drop the ragged tail
    double loss_sum = 0;
    for (Index b = 0; b < batches; ++b) {
      detail::gather_pairs(data, pairs, b * config.batch_size, config.batch_size, from, to, labels);
      adam.zero_grad();
      const RowVector<S>& logits = net.forward(from, to);
      const double loss = detail::bce_with_logits(logits, labels, &grad);
      if (!std::isfinite(loss))
        throw std::runtime_error(cat("train_rnet: the loss became ", loss, " at epoch ", epoch,
                                     ", batch ", b, " (observations as large as ",
                                     data.observations().cwiseAbs().maxCoeff(),
                                     " overflow a float network; rescale the data)"));
      loss_sum += loss;
      net.backward(grad);
      adam.step();
    }
    m.train_loss = loss_sum / static_cast<double>(batches);
    net.set_training(false);
    if (config.val_pairs > 0 && sampler.validation_episodes() > 0) {
      const auto val =
          sampler.sample_many(rng, config.val_pairs, Split::kValidation, config.batch_size);
      double val_loss = 0;
      Index correct = 0;
      for (Index b0 = 0; b0 < config.val_pairs; b0 += config.batch_size) {
        const Index n = std::min(config.batch_size, config.val_pairs - b0);
        detail::gather_pairs(data, val, b0, n, from, to, labels);
        const RowVector<S>& logits = net.forward(from, to);
        val_loss += detail::bce_with_logits<S>(logits, labels, nullptr) * static_cast<double>(n);
        for (Index i = 0; i < n; ++i)
          correct += ((logits(i) > S(0)) == (labels(i) > S(0.5))) ? 1 : 0;
      }
      m.val_loss = val_loss / static_cast<double>(config.val_pairs);
      m.val_accuracy = static_cast<double>(correct) / static_cast<double>(config.val_pairs);
    }
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    history.push_back(m);
    if (on_epoch) on_epoch(m);
  }
  net.set_training(false);
  return history;
}

}  // namespace gofresh

/// @file
/// The offline training loop of GO-FRESH and its baselines (go_fresh/main.py of
/// facebookresearch/go-fresh): per epoch, refill the replay buffer with a relabeler, run SAC
/// updates, evaluate now and then, and checkpoint so a run can resume exactly.
#pragma once

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/clock.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/replay_buffer.hpp"
#include "gofresh/relabel/concepts.hpp"
#include "gofresh/rl/evaluation.hpp"
#include "gofresh/rl/sac.hpp"

namespace gofresh {

/// Offline training settings; defaults are the reference's.
struct OfflineTrainerConfig {
  Index epochs = 1001;
  Index updates_per_epoch = 1000;
  Index batch_size = 2048;
  Index eval_interval = 10;  ///< evaluate after epochs 0, k, 2k, ... and the last; 0: last only
  std::uint64_t seed = 0;    ///< refills and minibatches

  /// @throws std::invalid_argument naming the first invalid field.
  void validate() const {
    GOFRESH_EXPECTS(epochs >= 1, cat("OfflineTrainerConfig: epochs must be >= 1, got ", epochs));
    GOFRESH_EXPECTS(
        updates_per_epoch >= 1,
        cat("OfflineTrainerConfig: updates_per_epoch must be >= 1, got ", updates_per_epoch));
    GOFRESH_EXPECTS(batch_size >= 1,
                    cat("OfflineTrainerConfig: batch_size must be >= 1, got ", batch_size));
    GOFRESH_EXPECTS(eval_interval >= 0,
                    cat("OfflineTrainerConfig: eval_interval must be >= 0, got ", eval_interval));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const OfflineTrainerConfig& c, F&& f) {
  f("epochs", c.epochs);
  f("updates_per_epoch", c.updates_per_epoch);
  f("batch_size", c.batch_size);
  f("eval_interval", c.eval_interval);
  f("seed", c.seed);
}

/// Thrown when an epoch's SAC updates end in non-finite losses: training diverged (too large
/// a learning rate, entropy weight or reward scale). The trainer stays at that epoch; the last
/// checkpoint saved before it holds the last good state.
class TrainingDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What one epoch did.
struct EpochReport {
  Index epoch = 0;
  SACMetrics mean;  ///< update metrics averaged over the epoch
  double seconds_fill = 0;
  double seconds_updates = 0;
  std::optional<EvaluationResult> eval;
};

/// Archive kind of trainer checkpoints.
inline constexpr std::string_view kTrainerKind = "gofresh.rl.offline_trainer";
inline constexpr std::uint32_t kTrainerVersion = 1;

/// What OfflineTrainer needs of an agent: one update on a minibatch, returning its metrics, and
/// its whole state written to and read from a checkpoint. SAC<Actor, Critic> is one.
///
/// Semantic requirements: `load` after `save` restores a state from which the same updates give
/// the same results bit for bit (resumed runs equal uninterrupted ones).
template <class A>
concept OfflineAgent = requires(A& agent, const TransitionBatch<typename A::S>& batch,
                                ByteWriter& out, ByteReader& in) {
  typename A::S;
  requires Scalar<typename A::S>;
  { agent.update(batch) } -> std::convertible_to<SACMetrics>;
  agent.save(out);
  agent.load(in);
};

/// Runs epochs of offline SAC on a relabeled replay buffer.
///
/// Epoch e refills every slot of the buffer with `relabeler` from stream 2e of Rng(seed), then
/// runs `updates_per_epoch` updates on uniform minibatches from stream 2e + 1. The trainer's
/// state is therefore the epoch counter plus the agent, which is what a checkpoint holds.
/// `Agent` is a SAC, or any OfflineAgent.
template <OfflineAgent Agent, Relabeler R>
class OfflineTrainer {
 public:
  using S = typename Agent::S;

  /// @throws std::invalid_argument for an invalid config.
  OfflineTrainer(Agent& agent, R& relabeler, ReplayBuffer& buffer, OfflineTrainerConfig config)
      : agent_(&agent), relabeler_(&relabeler), buffer_(&buffer), config_(config) {
    config.validate();
  }

  [[nodiscard]] const OfflineTrainerConfig& config() const noexcept { return config_; }
  /// The next epoch to run.
  [[nodiscard]] Index epoch() const noexcept { return epoch_; }
  /// Whether every epoch has run.
  [[nodiscard]] bool done() const noexcept { return epoch_ >= config_.epochs; }
  /// Whether epoch `e` ends with an evaluation.
  [[nodiscard]] bool evaluates(Index e) const noexcept {
    return e == config_.epochs - 1 || (config_.eval_interval > 0 && e % config_.eval_interval == 0);
  }

  /// Runs the next epoch; `evaluate(agent)` returns an EvaluationResult and is called when the
  /// epoch is an evaluation epoch.
  /// @pre !done()
  /// @throws TrainingDiverged when the epoch's losses are not finite (the epoch is not counted).
  template <class Evaluate>
  EpochReport run_epoch(Evaluate&& evaluate) {
    EpochReport report = train_epoch();
    if (evaluates(epoch_)) report.eval = evaluate(*agent_);
    ++epoch_;
    return report;
  }

  /// Saves the epoch counter and the agent (versioned, checksummed, atomic), with the
  /// caller's `label` (see write_archive; label() of a checkpoint reads it back).
  void save(const std::filesystem::path& path, std::string_view label = {}) {
    ByteWriter out;
    out.write<std::int64_t>(epoch_);
    agent_->save(out);
    write_archive(path, kTrainerKind, kTrainerVersion, out, label);
  }

  /// The label a checkpoint was saved with.
  /// @throws IoError as load() does for a damaged or foreign file.
  [[nodiscard]] static std::string label(const std::filesystem::path& path) {
    return archive_label(path, kTrainerKind, kTrainerVersion);
  }

  /// Restores a checkpoint written by save() by a trainer of the same architecture.
  /// @throws IoError naming the file and what is wrong with it.
  void load(const std::filesystem::path& path) {
    auto archive = read_archive(path, kTrainerKind, kTrainerVersion);
    const auto e = archive.payload.template read<std::int64_t>("trainer.epoch");
    if (e < 0 || e > config_.epochs)
      archive.payload.fail("trainer.epoch", cat("epoch ", e, " outside [0, ", config_.epochs, "]"));
    agent_->load(archive.payload);
    archive.payload.expect_end();
    epoch_ = e;
  }

 private:
  EpochReport train_epoch();

  Agent* agent_;
  R* relabeler_;
  ReplayBuffer* buffer_;
  OfflineTrainerConfig config_;
  Index epoch_ = 0;
  TransitionBatch<S> batch_;
};

// The epoch's refill and updates: apart from run_epoch, which is a template of the caller's
// callback, and out of the class, so that a unit that sees gofresh::precompiled's `extern
// template` leaves them to the library.
template <OfflineAgent Agent, Relabeler R>
EpochReport OfflineTrainer<Agent, R>::train_epoch() {
  GOFRESH_EXPECTS(!done(), cat("OfflineTrainer: all ", config_.epochs, " epochs have run"));
  EpochReport report;
  report.epoch = epoch_;
  const Rng base(config_.seed);
  auto start = std::chrono::steady_clock::now();
  Rng fill_rng = base.split(2 * static_cast<std::uint64_t>(epoch_));
  fill(*relabeler_, *buffer_, fill_rng);
  report.seconds_fill = seconds_since(start);

  start = std::chrono::steady_clock::now();
  Rng batch_rng = base.split(2 * static_cast<std::uint64_t>(epoch_) + 1);
  for (Index u = 0; u < config_.updates_per_epoch; ++u) {
    buffer_->sample(batch_rng, config_.batch_size, batch_);
    report.mean += agent_->update(batch_);
  }
  report.mean /= static_cast<double>(config_.updates_per_epoch);
  report.seconds_updates = seconds_since(start);
  const SACMetrics& m = report.mean;
  if (!std::isfinite(m.critic_loss) || !std::isfinite(m.actor_loss) || !std::isfinite(m.q_mean) ||
      !std::isfinite(m.alpha))
    throw TrainingDiverged(cat("OfflineTrainer: the SAC updates of epoch ", epoch_,
                               " diverged (critic loss ", m.critic_loss, ", actor loss ",
                               m.actor_loss, ", mean Q ", m.q_mean, ", alpha ", m.alpha, ")"));
  return report;
}

}  // namespace gofresh

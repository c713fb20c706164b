/// @file
/// Soft Actor-Critic (Haarnoja et al., 2018) over pluggable goal-conditioned actor and critic
/// types, with the reference's update (go_fresh/sac.py of facebookresearch/go-fresh) and exact
/// checkpoints.
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <string_view>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/rng_io.hpp"
#include "gofresh/data/replay_buffer.hpp"
#include "gofresh/nn/adam.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/chunked_form.hpp"
#include "gofresh/nn/serialization.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh {

/// SAC hyper-parameters; defaults are the reference's maze "ours" values.
struct SACConfig {
  double gamma = 0.9;       ///< discount (maze ours 0.9, pusher/walker ours 0.95, baselines 0.99)
  double tau = 0.005;       ///< Polyak coefficient of the target critic, applied every update
  double alpha = 0.05;      ///< entropy weight (the initial value when auto-tuned)
  bool auto_alpha = false;  ///< tune alpha toward target_entropy (off in every paper config)
  /// Target entropy for auto-tuning; NaN selects -act_dim.
  double target_entropy = std::numeric_limits<double>::quiet_NaN();
  double lr = 3e-4;  ///< critic learning rate
  /// Policy learning rate; NaN uses lr (the reference ties them).
  double policy_lr = std::numeric_limits<double>::quiet_NaN();
  double alpha_lr = 3e-4;
  /// Multiplies the batch rewards. The relabelers already apply their reward scale c when
  /// they write the buffer, as the reference does, so this stays 1 for them.
  double reward_scale = 1.0;
  std::uint64_t seed = 0;  ///< stream of the policy noise
  /// Flush subnormal floats to zero during update() (see floating_point.hpp). Once the
  /// critic's gradients become tiny, Adam's second moments turn subnormal and updates run
  /// about 1.5x slower without it. Off reproduces IEEE arithmetic exactly.
  bool flush_denormals = true;

  /// @throws std::invalid_argument naming the first invalid field.
  void validate() const {
    GOFRESH_EXPECTS(gamma >= 0 && gamma <= 1,
                    cat("SACConfig: gamma must be in [0, 1], got ", gamma));
    GOFRESH_EXPECTS(tau >= 0 && tau <= 1, cat("SACConfig: tau must be in [0, 1], got ", tau));
    GOFRESH_EXPECTS(alpha > 0 || (!auto_alpha && alpha == 0),
                    cat("SACConfig: alpha must be > 0 (or 0 without auto-tuning), got ", alpha));
    GOFRESH_EXPECTS(lr > 0, cat("SACConfig: lr must be > 0, got ", lr));
    GOFRESH_EXPECTS(std::isnan(policy_lr) || policy_lr > 0,
                    cat("SACConfig: policy_lr must be > 0, got ", policy_lr));
    GOFRESH_EXPECTS(alpha_lr > 0, cat("SACConfig: alpha_lr must be > 0, got ", alpha_lr));
    GOFRESH_EXPECTS(std::isfinite(reward_scale),
                    cat("SACConfig: reward_scale must be finite, got ", reward_scale));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const SACConfig& c, F&& f) {
  f("gamma", c.gamma);
  f("tau", c.tau);
  f("alpha", c.alpha);
  f("auto_alpha", c.auto_alpha);
  f("target_entropy", c.target_entropy);
  f("lr", c.lr);
  f("policy_lr", c.policy_lr);
  f("alpha_lr", c.alpha_lr);
  f("reward_scale", c.reward_scale);
  f("seed", c.seed);
  f("flush_denormals", c.flush_denormals);
}

/// What one update measured (means over the batch).
struct SACMetrics {
  double critic_loss = 0;  ///< MSE(Q1, y) + MSE(Q2, y)
  double actor_loss = 0;   ///< mean(alpha log pi - min Q)
  double alpha = 0;
  double q_mean = 0;       ///< mean of Q1 on the batch
  double log_prob = 0;     ///< mean log pi of the policy's actions
  double target_mean = 0;  ///< mean of the critic target y

  /// Adds every field of `o` (to average over updates).
  SACMetrics& operator+=(const SACMetrics& o) noexcept {
    critic_loss += o.critic_loss;
    actor_loss += o.actor_loss;
    alpha += o.alpha;
    q_mean += o.q_mean;
    log_prob += o.log_prob;
    target_mean += o.target_mean;
    return *this;
  }
  /// Divides every field by `k`.
  SACMetrics& operator/=(double k) noexcept {
    critic_loss /= k;
    actor_loss /= k;
    alpha /= k;
    q_mean /= k;
    log_prob /= k;
    target_mean /= k;
    return *this;
  }
};

/// Archive kind of SAC checkpoints.
inline constexpr std::string_view kSACKind = "gofresh.rl.sac";
inline constexpr std::uint32_t kSACVersion = 1;

/// Soft Actor-Critic with clipped double-Q, composed from an Actor and a Critic type
/// (`SAC<GaussianActor<float>, TwinCritic<float>>` is the paper's agent).
///
/// One update on a batch (s, a, g, r, s', not_done):
/// 1. a' ~ pi(s', g); y = c r + not_done gamma (min(Q1', Q2')(s', a', g) - alpha log pi(a'));
///    with the target critic (no gradient through y);
/// 2. critic loss MSE(Q1, y) + MSE(Q2, y) (each a mean), one Adam step;
/// 3. a~ ~ pi(s, g); actor loss mean(alpha log pi(a~) - min(Q1, Q2)(s, a~, g)) with the
///    just-updated critic, one Adam step;
/// 4. optionally alpha: loss -log_alpha mean(log pi + target_entropy), one Adam step;
/// 5. target <- (1 - tau) target + tau critic.
/// All randomness comes from the agent's own stream, saved in checkpoints, so a resumed run
/// continues bit for bit. With a ChunkedActor and a ChunkedCritic (the paper's networks are
/// both), steps 1-3 run every network on each batch chunk in two parallel loops (seven loops per
/// update in all, against about a hundred with the plain calls), with the same results to the
/// bit.
template <Actor A, Critic C>
class SAC {
 public:
  using S = typename A::scalar_type;
  using actor_type = A;
  using critic_type = C;
  static_assert(std::is_same_v<S, typename C::scalar_type>,
                "SAC: the actor and the critic must use the same scalar type");

  /// Takes the freshly initialised networks; the target critic starts as a copy of `critic`.
  /// @throws std::invalid_argument for an invalid config.
  SAC(A actor, C critic, SACConfig config)
      : actor_(std::move(actor)),
        critic_(std::move(critic)),
        target_(critic_),
        config_(config),
        rng_(config.seed) {
    config.validate();
    const double policy_lr = std::isnan(config.policy_lr) ? config.lr : config.policy_lr;
    actor_opt_ = nn::Adam<S>(actor_.parameters(), {.lr = policy_lr});
    critic_opt_ = nn::Adam<S>(critic_.parameters(), {.lr = config.lr});
    log_alpha_ = Matrix<S>::Constant(1, 1, static_cast<S>(std::log(config.alpha)));
    log_alpha_grad_ = Matrix<S>::Zero(1, 1);
    alpha_opt_ =
        nn::Adam<S>({{&log_alpha_, &log_alpha_grad_, "log_alpha"}}, {.lr = config.alpha_lr});
    target_entropy_ = std::isnan(config.target_entropy) ? -static_cast<double>(actor_.act_dim())
                                                        : config.target_entropy;
  }

  // The alpha optimiser points at members; copies would alias them.
  SAC(const SAC&) = delete;
  SAC& operator=(const SAC&) = delete;

  [[nodiscard]] const SACConfig& config() const noexcept { return config_; }
  [[nodiscard]] A& actor() noexcept { return actor_; }
  [[nodiscard]] C& critic() noexcept { return critic_; }
  [[nodiscard]] C& target_critic() noexcept { return target_; }
  [[nodiscard]] double alpha() const noexcept {
    return config_.alpha == 0 ? 0.0 : std::exp(static_cast<double>(log_alpha_(0, 0)));
  }
  [[nodiscard]] long long updates() const noexcept { return updates_; }
  [[nodiscard]] Rng& rng() noexcept { return rng_; }

  /// Deterministic actions tanh(mu) for evaluation.
  template <class D1, class D2>
  const Matrix<S>& act(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal) {
    return actor_.act(obs, goal);
  }

  /// One gradient update of critic, actor (and alpha), then the target.
  /// @throws std::invalid_argument if the batch's shapes disagree.
  SACMetrics update(const TransitionBatch<S>& b);

  /// Appends the whole agent state: networks, target, optimisers, alpha, noise stream.
  void save(ByteWriter& out) {
    out.write<std::int64_t>(updates_);
    nn::write_module(out, actor_);
    nn::write_module(out, critic_);
    nn::write_module(out, target_);
    actor_opt_.save(out);
    critic_opt_.save(out);
    out.write_matrix(log_alpha_);
    alpha_opt_.save(out);
    write_rng(out, rng_);
  }

  /// Restores what save() wrote into an agent built with the same architecture. On error the
  /// agent is left partly loaded: load into a fresh agent and discard it if this throws.
  /// @throws IoError naming what does not match.
  void load(ByteReader& in) {
    const auto updates = in.read<std::int64_t>("sac.updates");
    if (updates < 0) in.fail("sac.updates", cat("negative update count ", updates));
    nn::read_module(in, actor_);
    nn::read_module(in, critic_);
    nn::read_module(in, target_);
    actor_opt_.load(in);
    critic_opt_.load(in);
    in.read_matrix_into(log_alpha_, "sac.log_alpha");
    alpha_opt_.load(in);
    rng_ = read_rng(in, "sac.rng");
    updates_ = updates;
  }

 private:
  // Steps 1-3 with the networks' plain calls.
  void plain_steps(const TransitionBatch<S>& b, S alpha, SACMetrics& m) {
    const Index n = b.obs.cols();
    // 1. Critic target from the target critic at the policy's next action.
    noise_.resize(actor_.act_dim(), n);
    fill_normal(rng_, noise_);
    actor_.sample(b.next_obs, b.goal, noise_);
    const Matrix<S>& q_next = target_.forward(b.next_obs, actor_.action(), b.goal);
    y_.resize(n);
    for (Index k = 0; k < n; ++k) target_column(b, q_next, alpha, k);
    // 2. Critic step.
    const Matrix<S>& q = critic_.forward(b.obs, b.action, b.goal);
    dq_.resize(2, n);
    for (Index k = 0; k < n; ++k) critic_loss_column(q, k);
    critic_opt_.zero_grad();
    critic_.backward(dq_);
    critic_opt_.step();
    critic_metrics(q, m);
    // 3. Actor step on the updated critic.
    fill_normal(rng_, noise_);
    actor_.sample(b.obs, b.goal, noise_);
    const Matrix<S>& q_pi = critic_.forward(b.obs, actor_.action(), b.goal);
    for (Index k = 0; k < n; ++k) actor_loss_column(q_pi, k);
    const Matrix<S>& d_action = critic_.action_gradient(dq_);
    d_log_prob_ = RowVector<S>::Constant(n, alpha * (S(1) / static_cast<S>(n)));
    actor_opt_.zero_grad();
    actor_.backward(d_action, d_log_prob_);
    actor_opt_.step();
    actor_metrics(q_pi, alpha, m);
  }

  // Steps 1-3 as two parallel loops over the batch chunks, each running every network on its
  // chunk (step 1 with step 2's forward and backward; step 3), plus the gradient reductions and
  // the optimisers' steps: the same operations as plain_steps on the same values.
  void chunked_steps(const TransitionBatch<S>& b, S alpha, SACMetrics& m) {
    const Index n = b.obs.cols();
    // Steps 1 and 2: the target and the critic's forward and backward, chunk by chunk.
    noise_.resize(actor_.act_dim(), n);
    fill_normal(rng_, noise_);
    actor_.begin_sample(b.next_obs, b.goal, noise_);
    target_.begin_forward(b.next_obs, actor_.action(), b.goal);
    critic_.begin_forward(b.obs, b.action, b.goal);
    y_.resize(n);
    dq_.resize(2, n);
    critic_.begin_backward(dq_);
    nn::for_each_batch_chunk(n, [&](Index c, Index c0, Index cols) {
      actor_.sample_chunk(c0, cols);
      target_.forward_chunk(b.next_obs, actor_.action(), b.goal, c0, cols);
      for (Index k = c0; k < c0 + cols; ++k) target_column(b, target_.output(), alpha, k);
      critic_.forward_chunk(b.obs, b.action, b.goal, c0, cols);
      for (Index k = c0; k < c0 + cols; ++k) critic_loss_column(critic_.output(), k);
      critic_.backward_chunk(c, c0, cols);
    });
    critic_opt_.zero_grad();
    nn::reduce_all(critic_);
    critic_opt_.step();
    critic_metrics(critic_.output(), m);

    // Step 3: the actor's sample and backward through the updated critic, chunk by chunk.
    fill_normal(rng_, noise_);
    actor_.begin_sample(b.obs, b.goal, noise_);
    critic_.begin_forward(b.obs, actor_.action(), b.goal);
    critic_.begin_action_gradient(dq_);
    d_log_prob_ = RowVector<S>::Constant(n, alpha * (S(1) / static_cast<S>(n)));
    actor_.begin_backward(critic_.action_grad(), d_log_prob_);
    nn::for_each_batch_chunk(n, [&](Index c, Index c0, Index cols) {
      actor_.sample_chunk(c0, cols);
      critic_.forward_chunk(b.obs, actor_.action(), b.goal, c0, cols);
      for (Index k = c0; k < c0 + cols; ++k) actor_loss_column(critic_.output(), k);
      critic_.action_gradient_chunk(c0, cols);
      actor_.backward_chunk(c, c0, cols);
    });
    actor_opt_.zero_grad();
    nn::reduce_all(actor_);
    actor_opt_.step();
    actor_metrics(critic_.output(), alpha, m);
  }

  // y_k = c r_k + not_done_k gamma (min(Q1', Q2') - alpha log pi(a'))_k.
  void target_column(const TransitionBatch<S>& b, const Matrix<S>& q_next, S alpha, Index k) {
    const S soft = std::min(q_next(0, k), q_next(1, k)) - alpha * actor_.log_prob()(k);
    y_(k) = static_cast<S>(config_.reward_scale) * b.reward(k) +
            b.not_done(k) * static_cast<S>(config_.gamma) * soft;
  }
  // dL/dQ of the critic loss MSE(Q1, y) + MSE(Q2, y) at column k.
  void critic_loss_column(const Matrix<S>& q, Index k) {
    const auto inv_n = S(1) / static_cast<S>(q.cols());
    for (Index j = 0; j < 2; ++j) dq_(j, k) = S(2) * (q(j, k) - y_(k)) * inv_n;
  }
  // dL/dQ of the actor loss -mean(min(Q1, Q2)) at column k: torch.min's gradient goes to the
  // minimum.
  void actor_loss_column(const Matrix<S>& q_pi, Index k) {
    const auto inv_n = S(1) / static_cast<S>(q_pi.cols());
    const bool first = q_pi(0, k) <= q_pi(1, k);
    dq_(0, k) = first ? -inv_n : S(0);
    dq_(1, k) = first ? S(0) : -inv_n;
  }
  void critic_metrics(const Matrix<S>& q, SACMetrics& m) const {
    double loss = 0;
    for (Index k = 0; k < q.cols(); ++k)
      for (Index j = 0; j < 2; ++j) {
        const double err = static_cast<double>(q(j, k) - y_(k));
        loss += err * err;
      }
    m.critic_loss = loss / static_cast<double>(q.cols());
    m.q_mean = static_cast<double>(q.row(0).mean());
    m.target_mean = static_cast<double>(y_.mean());
  }
  void actor_metrics(const Matrix<S>& q_pi, S alpha, SACMetrics& m) const {
    double loss = 0;
    for (Index k = 0; k < q_pi.cols(); ++k)
      loss += static_cast<double>(alpha * actor_.log_prob()(k) - std::min(q_pi(0, k), q_pi(1, k)));
    m.actor_loss = loss / static_cast<double>(q_pi.cols());
    m.log_prob = static_cast<double>(actor_.log_prob().mean());
  }

  A actor_;
  C critic_;
  C target_;
  SACConfig config_;
  nn::Adam<S> actor_opt_, critic_opt_, alpha_opt_;
  Matrix<S> log_alpha_, log_alpha_grad_;
  double target_entropy_ = 0;
  Rng rng_;
  long long updates_ = 0;
  Matrix<S> noise_, dq_;
  RowVector<S> y_, d_log_prob_;
};

// Defined out of the class, so not inline: a unit that sees SAC's `extern template` (with
// gofresh::precompiled) then leaves the whole update, with every network pass it reaches, to the
// library instead of instantiating it only to discard it.
template <Actor A, Critic C>
SACMetrics SAC<A, C>::update(const TransitionBatch<S>& b) {
  const ScopedFlushDenormals fp(config_.flush_denormals);
  const Index n = b.obs.cols();
  GOFRESH_EXPECTS(n > 0, "SAC::update: empty batch");
  GOFRESH_EXPECTS(b.next_obs.cols() == n && b.goal.cols() == n && b.action.cols() == n &&
                      b.reward.cols() == n && b.not_done.cols() == n,
                  "SAC::update: the batch's fields have different sizes");
  GOFRESH_EXPECTS(b.action.rows() == actor_.act_dim(),
                  cat("SAC::update: actions have ", b.action.rows(), " rows, the actor has ",
                      actor_.act_dim()));
  SACMetrics m;
  const auto alpha = static_cast<S>(this->alpha());
  m.alpha = static_cast<double>(alpha);
  if constexpr (ChunkedActor<A> && ChunkedCritic<C>)
    chunked_steps(b, alpha, m);
  else
    plain_steps(b, alpha, m);

  // 4. Entropy temperature.
  if (config_.auto_alpha) {
    log_alpha_grad_(0, 0) = -static_cast<S>(m.log_prob + target_entropy_);
    alpha_opt_.step();
  }

  // 5. Target critic.
  nn::polyak_update(target_, critic_, config_.tau);
  ++updates_;
  return m;
}

/// Saves a SAC agent to `path` (versioned, checksummed, written atomically).
template <class Agent>
void save_sac(const std::filesystem::path& path, Agent& agent) {
  ByteWriter out;
  agent.save(out);
  write_archive(path, kSACKind, kSACVersion, out);
}

/// Loads a checkpoint written by save_sac() into an agent of the same architecture.
/// @throws IoError naming the file and what is wrong with it.
template <class Agent>
void load_sac(const std::filesystem::path& path, Agent& agent) {
  auto archive = read_archive(path, kSACKind, kSACVersion);
  agent.load(archive.payload);
  archive.payload.expect_end();
}

}  // namespace gofresh

/// @file
/// Actionable Models (Chebotar et al., 2021) as reimplemented in the GO-FRESH paper (appendix
/// Algorithm 4): hindsight relabeling with goal chaining from the current critic and negative
/// actions from the current policy.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "gofresh/relabel/hindsight.hpp"

namespace gofresh {

namespace detail {

// Calls body(slots, obs, goal) for the slots of `kind` in batches of up to 4096, in slot order,
// with their states' and goals' observations gathered (obs_dim x n each).
template <class Body>
void for_each_slot_batch(const ReplayBuffer& buffer, SlotKind kind, Body&& body) {
  const auto& data = buffer.dataset();
  std::vector<Index> slots;
  for (Index i = 0; i < buffer.capacity(); ++i)
    if (buffer.slot(i).kind == kind) slots.push_back(i);
  constexpr std::size_t kBatch = 4096;
  Matrix<float> obs, goal;
  for (std::size_t b = 0; b < slots.size(); b += kBatch) {
    const std::span<const Index> batch(slots.data() + b, std::min(kBatch, slots.size() - b));
    const auto n = static_cast<Index>(batch.size());
    obs.resize(data.obs_dim(), n);
    goal.resize(data.obs_dim(), n);
    for (Index k = 0; k < n; ++k) {
      const Slot& s = buffer.slot(batch[static_cast<std::size_t>(k)]);
      obs.col(k) = data.observation(s.state);
      goal.col(k) = data.observation(s.goal);
    }
    body(batch, obs, goal);
  }
}

}  // namespace detail

/// Negative actions from the current policy: after the buffer is written, every negative slot
/// gets `policy(obs, goal, actions)` for its state and goal, in batches. `Policy` is any
/// callable void(const Matrix<float>& obs, const Matrix<float>& goal, Matrix<float>& actions)
/// (`obs_dim x n`, `obs_dim x n`, output `act_dim x n`).
///
/// The reference's version of this step writes into a copy of the buffer and has no effect
/// (in go_fresh/replay_buffer_filler.py), so its AM runs with uniform negatives; this is the
/// paper's method (appendix, Actionable Models baselines re-implementation).
template <class Policy>
struct PolicyNegativeActions {
  static constexpr bool kEnabled = true;
  Policy policy;

  /// The actions come in finish(): the copies keep zeros until then.
  void draw(Rng&, std::span<float>) const {}

  void finish(ReplayBuffer& buffer) {
    const Index act_dim = buffer.act_dim();
    Matrix<float> actions;
    detail::for_each_slot_batch(
        buffer, HindsightSlot::kNegativeAction,
        [&](std::span<const Index> slots, const Matrix<float>& obs, const Matrix<float>& goal) {
          const auto n = static_cast<Index>(slots.size());
          policy(obs, goal, actions);
          GOFRESH_EXPECTS(actions.rows() == act_dim && actions.cols() == n,
                          cat("PolicyNegativeActions: the policy returned ", actions.rows(), " x ",
                              actions.cols(), " actions for ", n, " states"));
          for (Index k = 0; k < n; ++k) {
            auto a = buffer.action(slots[static_cast<std::size_t>(k)]);
            for (Index j = 0; j < act_dim; ++j) a[static_cast<std::size_t>(j)] = actions(j, k);
          }
        });
  }
};

/// Goal chaining from the current critic: every random-goal slot's reward becomes
/// `critic(obs, action, goal, q)` at its own state and dataset action, a target lagged by one
/// epoch. `Critic` is any callable void(const Matrix<float>& obs, const Matrix<float>& action,
/// const Matrix<float>& goal, RowVector<float>& q). The value is used as is: the reference also
/// multiplies it by the reward scale (go_fresh/replay_buffer_filler.py), which is not the method.
template <class Critic>
struct CriticGoalChaining {
  Critic critic;

  void finish(ReplayBuffer& buffer) {
    const Index act_dim = buffer.act_dim();
    Matrix<float> act;
    RowVector<float> q;
    detail::for_each_slot_batch(
        buffer, HindsightSlot::kRandomGoal,
        [&](std::span<const Index> slots, const Matrix<float>& obs, const Matrix<float>& goal) {
          const auto n = static_cast<Index>(slots.size());
          act.resize(act_dim, n);
          for (Index k = 0; k < n; ++k) {
            const auto a = buffer.action(slots[static_cast<std::size_t>(k)]);
            for (Index j = 0; j < act_dim; ++j) act(j, k) = a[static_cast<std::size_t>(j)];
          }
          critic(obs, act, goal, q);
          GOFRESH_EXPECTS(q.size() == n, cat("CriticGoalChaining: the critic returned ", q.size(),
                                             " values for ", n, " transitions"));
          for (Index k = 0; k < n; ++k)
            buffer.slot(slots[static_cast<std::size_t>(k)]).reward = q(k);
        });
  }
};

/// Actionable Models: policy negatives and critic goal chaining.
template <class Critic, class Policy>
using ActionableModelsRelabeler =
    HindsightRelabeler<PolicyNegativeActions<Policy>, CriticGoalChaining<Critic>>;

/// Builds an Actionable Models relabeler from the two callables.
template <class Critic, class Policy>
[[nodiscard]] ActionableModelsRelabeler<Critic, Policy> make_actionable_models(
    const EpisodeDataset& data, HindsightConfig config, Critic critic, Policy policy) {
  return ActionableModelsRelabeler<Critic, Policy>(data, config,
                                                   PolicyNegativeActions<Policy>{std::move(policy)},
                                                   CriticGoalChaining<Critic>{std::move(critic)});
}

}  // namespace gofresh

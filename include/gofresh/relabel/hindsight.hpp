/// @file
/// Hindsight relabeling baselines: HER and HER with uniform negative actions (paper appendix
/// Algorithm 3; reference section 2.13), and the machinery Actionable Models builds on.
#pragma once

#include <array>
#include <span>
#include <type_traits>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/relabel/concepts.hpp"

namespace gofresh {

/// No negative actions (HER).
struct NoNegativeActions {};

/// After every relabeled slot, a copy with an action drawn uniformly from the action box,
/// reward 0 and a terminal flag (HERu).
struct UniformNegativeActions {
  float low = -1.f;
  float high = 1.f;
};

/// No goal chaining: random-goal transitions keep reward 0.
struct NoGoalChaining {};

/// Settings shared by the hindsight relabelers; defaults are the reference's maze baseline.
struct HindsightConfig {
  double reward_scale = 1.0;  ///< scales the hindsight reward 1 (maze 1, walker 10)
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const HindsightConfig& c, F&& f) {
  f("reward_scale", c.reward_scale);
}

/// Hindsight relabeling with a negative-action policy `Negatives` and a goal-chaining policy
/// `Chaining` composed at compile time.
///
/// Per sample: a transition (s_i, a_i, s_i+1) of a uniformly drawn episode (i uniform) and a
/// uniformly drawn dataset goal g.
/// 1. (s_i, a_i, s_i+1, g), reward 0, terminal (with goal chaining, reward Q(s_i, a_i, g)).
/// 2. (s_i, a_i, s_i+1, goal s_i+1), reward 1 (scaled), terminal: the only reward-1 slot.
/// 3. For j = 0 .. i-1 (the whole prefix from the episode's start):
///    (s_j, a_j, s_j+1, goal s_i+1) and (s_j, a_j, s_j+1, g), reward 0, not terminal.
/// With negative actions, each slot above is followed by a copy with a negative action,
/// reward 0 and terminal.
template <class Negatives, class Chaining>
class HindsightRelabeler {
 public:
  /// @throws std::invalid_argument for an empty dataset.
  HindsightRelabeler(const EpisodeDataset& data, HindsightConfig config, Negatives negatives = {},
                     Chaining chaining = {})
      : data_(&data),
        config_(config),
        negatives_(std::move(negatives)),
        chaining_(std::move(chaining)) {
    GOFRESH_EXPECTS(!data.empty(), "HindsightRelabeler: the dataset has no episodes");
    GOFRESH_EXPECTS(data.act_dim() <= kMaxActDim, cat("HindsightRelabeler: action size ",
                                                      data.act_dim(), " exceeds ", kMaxActDim));
  }

  static constexpr Index kMaxActDim = 64;

  void sample(Rng& rng, SlotWriter& writer) const {
    const Index e = uniform_int(rng, 0, data_->num_episodes() - 1);
    const Index i = uniform_int(rng, 0, data_->episode_length(e) - 1);
    const std::int64_t g = detail::sample_state(*data_, rng);
    const std::int64_t t = data_->transition_index(e, i);
    const std::int64_t s = data_->state_index(e, i);
    const auto hindsight = static_cast<float>(config_.reward_scale);
    if (!put(rng, writer, {s, s + 1, g, 0.f, true, SlotKind::kRandomGoal}, t)) return;
    if (!put(rng, writer, {s, s + 1, s + 1, hindsight, true, SlotKind::kHindsight}, t)) return;
    for (Index j = 0; j < i; ++j) {
      const std::int64_t sj = data_->state_index(e, j);
      const std::int64_t tj = data_->transition_index(e, j);
      if (!put(rng, writer, {sj, sj + 1, s + 1, 0.f, false, SlotKind::kPrefixToCut}, tj)) return;
      if (!put(rng, writer, {sj, sj + 1, g, 0.f, false, SlotKind::kPrefixToRandom}, tj)) return;
    }
  }

  /// Batched post-processing: policy negative actions and chained critic rewards, if the
  /// policies need them.
  void finish(ReplayBuffer& buffer) {
    if constexpr (requires { negatives_.finish(buffer); }) negatives_.finish(buffer);
    if constexpr (requires { chaining_.finish(buffer); }) chaining_.finish(buffer);
  }

  [[nodiscard]] Negatives& negatives() noexcept { return negatives_; }
  [[nodiscard]] Chaining& chaining() noexcept { return chaining_; }

 private:
  // Writes a slot and, with negative actions, its negative copy.
  bool put(Rng& rng, SlotWriter& writer, const Slot& slot, std::int64_t transition) const {
    if (!writer.write(slot, transition)) return false;
    if constexpr (std::is_same_v<Negatives, NoNegativeActions>) {
      return true;
    } else {
      Slot negative = slot;
      negative.reward = 0.f;
      negative.done = true;
      negative.kind = SlotKind::kNegativeAction;
      std::array<float, kMaxActDim> action{};
      const Index a = data_->act_dim();
      // Policy negatives keep zeros here; their actions come in finish().
      if constexpr (std::is_same_v<Negatives, UniformNegativeActions>)
        for (Index k = 0; k < a; ++k)
          action[static_cast<std::size_t>(k)] = uniform(rng, negatives_.low, negatives_.high);
      return writer.write(negative,
                          std::span<const float>(action.data(), static_cast<std::size_t>(a)));
    }
  }

  const EpisodeDataset* data_;
  HindsightConfig config_;
  Negatives negatives_;
  Chaining chaining_;
};

/// HER: hindsight relabeling without negatives.
using HERRelabeler = HindsightRelabeler<NoNegativeActions, NoGoalChaining>;
/// HERu: HER plus uniform random negative actions.
using HERURelabeler = HindsightRelabeler<UniformNegativeActions, NoGoalChaining>;

}  // namespace gofresh

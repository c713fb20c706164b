/// @file
/// Hindsight relabeling baselines: HER and HER with uniform negative actions (paper appendix
/// Algorithm 3; go_fresh/replay_buffer_filler.py of facebookresearch/go-fresh), and the machinery
/// Actionable Models builds on.
#pragma once

#include <concepts>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/relabel/concepts.hpp"

namespace gofresh {

/// The kinds of slot the hindsight relabelers (HER, HERu, Actionable Models) write.
struct HindsightSlot {
  static constexpr SlotKind kRandomGoal{1};      ///< the transition, a random goal (terminal)
  static constexpr SlotKind kHindsight{2};       ///< the transition, its next state as goal
  static constexpr SlotKind kPrefixToCut{3};     ///< an earlier transition, the cut's next state
  static constexpr SlotKind kPrefixToRandom{4};  ///< an earlier transition, the random goal
  static constexpr SlotKind kNegativeAction{5};  ///< a copy of the previous slot, negative action
};

/// How a hindsight relabeler makes the negative copy of each slot it writes.
///
/// `kEnabled` says whether there are negative copies at all. `draw(rng, action)` fills a copy's
/// action (zeros on entry) when the slot is written; a policy whose actions come in a batch
/// leaves them and fills the HindsightSlot::kNegativeAction slots in its `finish(buffer)`.
///
/// Semantic requirements: `draw` is const and thread-safe and depends on `rng` alone (fills are
/// deterministic per seed).
template <class N>
concept NegativeActions = requires(const N& n, Rng& rng, std::span<float> action) {
  { N::kEnabled } -> std::convertible_to<bool>;
  n.draw(rng, action);
};

/// No negative actions (HER).
struct NoNegativeActions {
  static constexpr bool kEnabled = false;
  void draw(Rng&, std::span<float>) const {}
};

/// After every relabeled slot, a copy with an action drawn uniformly from the action box,
/// reward 0 and a terminal flag (HERu).
struct UniformNegativeActions {
  static constexpr bool kEnabled = true;
  float low = -1.f;
  float high = 1.f;
  void draw(Rng& rng, std::span<float> action) const {
    for (float& a : action) a = uniform(rng, low, high);
  }
};
static_assert(NegativeActions<NoNegativeActions> && NegativeActions<UniformNegativeActions>);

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
template <NegativeActions Negatives, class Chaining>
class HindsightRelabeler {
 public:
  /// @pre `data` outlives the relabeler (a temporary does not compile).
  /// @throws std::invalid_argument for an empty dataset.
  template <class D>
  requires AnyTemporary<D> HindsightRelabeler(D&&, HindsightConfig, Negatives = {}, Chaining = {})
  = delete;
  HindsightRelabeler(const EpisodeDataset& data, HindsightConfig config, Negatives negatives = {},
                     Chaining chaining = {})
      : data_(&data),
        config_(config),
        negatives_(std::move(negatives)),
        chaining_(std::move(chaining)) {
    GOFRESH_EXPECTS(!data.empty(), "HindsightRelabeler: the dataset has no episodes");
  }

  void sample(Rng& rng, SlotWriter& writer) const {
    const Index e = uniform_int(rng, 0, data_->num_episodes() - 1);
    const Index i = uniform_int(rng, 0, data_->episode_length(e) - 1);
    const std::int64_t g = detail::sample_state(*data_, rng);
    const std::int64_t t = data_->transition_index(e, i);
    const std::int64_t s = data_->state_index(e, i);
    const auto hindsight = static_cast<float>(config_.reward_scale);
    if (!put(rng, writer, {s, s + 1, g, 0.f, true, HindsightSlot::kRandomGoal}, t)) return;
    if (!put(rng, writer, {s, s + 1, s + 1, hindsight, true, HindsightSlot::kHindsight}, t)) return;
    for (Index j = 0; j < i; ++j) {
      const std::int64_t sj = data_->state_index(e, j);
      const std::int64_t tj = data_->transition_index(e, j);
      if (!put(rng, writer, {sj, sj + 1, s + 1, 0.f, false, HindsightSlot::kPrefixToCut}, tj))
        return;
      if (!put(rng, writer, {sj, sj + 1, g, 0.f, false, HindsightSlot::kPrefixToRandom}, tj))
        return;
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
    if constexpr (!Negatives::kEnabled) {
      return true;
    } else {
      Slot negative = slot;
      negative.reward = 0.f;
      negative.done = true;
      negative.kind = HindsightSlot::kNegativeAction;
      const std::span<float> action = writer.write_for_action(negative);
      if (action.empty()) return false;
      negatives_.draw(rng, action);
      return true;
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

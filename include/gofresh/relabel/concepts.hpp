/// @file
/// The Relabeler concept and the generic, deterministic buffer refill.
#pragma once

#include <concepts>
#include <cstdint>

#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/replay_buffer.hpp"

namespace gofresh {

/// Turns offline, reward-free transitions into goal-conditioned ones.
///
/// `sample(rng, writer)` draws one sample and writes its slots (one or more) through `writer`,
/// stopping when the writer is full. `finish(buffer)` runs once after the whole buffer is
/// written, for work done in batches (e.g. RNet rewards, critic values, policy actions).
///
/// Semantic requirements: `sample` is const and thread-safe and depends only on `rng` (so a
/// fill is deterministic per seed on any thread count); everything a slot needs is either
/// written by `sample` or filled in by `finish`.
template <class R>
concept Relabeler = requires(const R& r, R& mr, Rng& rng, SlotWriter& writer,
                             ReplayBuffer& buffer) {
  r.sample(rng, writer);
  mr.finish(buffer);
};

/// Slots per independently seeded range of a refill. Large enough that the sample cut short at
/// the end of a range (HER samples span a whole trajectory prefix) is a small fraction.
inline constexpr Index kFillRange = 1 << 16;

/// Rewrites every slot of `buffer` with `relabeler`. The buffer is cut into ranges of
/// kFillRange slots, each filled in parallel from its own stream of `rng` (split by range),
/// so the result depends on `rng` alone. Advances `rng` once.
template <Relabeler R>
void fill(R& relabeler, ReplayBuffer& buffer, Rng& rng) {
  const Rng base = rng.split(0xf111);
  (void)rng();
  parallel_for_chunks(buffer.capacity(), kFillRange, [&](Index c, Index begin, Index end) {
    Rng local = base.split(static_cast<std::uint64_t>(c));
    SlotWriter writer(buffer, begin, end);
    while (!writer.full()) relabeler.sample(local, writer);
  });
  relabeler.finish(buffer);
}

namespace detail {

// A uniformly random episode, then a uniformly random transition in it (the reference's
// sampling; every episode can be drawn, unlike its off-by-one). Returns a transition index.
inline std::int64_t sample_transition(const EpisodeDataset& data, Rng& rng) {
  const Index e = uniform_int(rng, 0, data.num_episodes() - 1);
  return data.transition_index(e, uniform_int(rng, 0, data.episode_length(e) - 1));
}

// A uniformly random episode, then a uniformly random state in it (any step, the last
// included). Returns a state index.
inline std::int64_t sample_state(const EpisodeDataset& data, Rng& rng) {
  const Index e = uniform_int(rng, 0, data.num_episodes() - 1);
  return data.state_index(e, uniform_int(rng, 0, data.episode_length(e)));
}

}  // namespace detail
}  // namespace gofresh

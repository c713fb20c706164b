/// @file
/// Parallel, seed-deterministic collection of episodes into an EpisodeDataset.
#pragma once

#include <functional>
#include <vector>

#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// Collects `episodes` episodes with `episode(rng, obs, act)`, which fills one episode
/// (`obs`: obs_dim x (T + 1), `act`: act_dim x T, already sized for `length` transitions)
/// from its own stream `rng` = split(e) of Rng(seed). Episodes run in parallel in blocks, so
/// memory stays bounded, and the dataset depends on the seed only, never on the thread count.
/// `progress(done, total)` is called from the calling thread after each block (optional).
template <class Episode>
[[nodiscard]] EpisodeDataset collect_episodes(Index obs_dim, Index act_dim, Index episodes,
                                              Index length, std::uint64_t seed, Episode&& episode,
                                              const std::function<void(Index, Index)>& progress) {
  EpisodeDataset data(obs_dim, act_dim);
  data.reserve(episodes, episodes * (length + 1));
  const Rng base(seed);
  constexpr Index kBlock = 256;
  std::vector<Matrix<float>> obs(kBlock), act(kBlock);
  for (Index b0 = 0; b0 < episodes; b0 += kBlock) {
    const Index n = std::min(kBlock, episodes - b0);
    parallel_for(n, [&](Index k) {
      Rng rng = base.split(static_cast<std::uint64_t>(b0 + k));
      auto& o = obs[static_cast<std::size_t>(k)];
      auto& a = act[static_cast<std::size_t>(k)];
      o.resize(obs_dim, length + 1);
      a.resize(act_dim, length);
      episode(rng, o, a);
    });
    for (Index k = 0; k < n; ++k)
      data.add_episode(obs[static_cast<std::size_t>(k)], act[static_cast<std::size_t>(k)]);
    if (progress) progress(b0 + n, episodes);
  }
  return data;
}

}  // namespace gofresh

/// @file
/// Parallel, seed-deterministic collection of episodes into an EpisodeDataset.
#pragma once

#include <functional>
#include <vector>

#include "gofresh/core/memory.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// Sizes of the arrays of an episode.
struct EpisodeShape {
  Index obs_dim = 0;
  Index act_dim = 0;
  Index sim_dim = 0;  ///< simulator state size, 0 for none
};

/// Collects `episodes` episodes with `episode(rng, obs, act, sim)`, which fills one episode
/// (`obs`: obs_dim x (T + 1), `act`: act_dim x T, `sim`: sim_dim x (T + 1), already sized for
/// `length` transitions) from its own stream `rng` = split(e) of Rng(seed). Episodes run in
/// parallel in blocks, so memory stays bounded, and the dataset depends on the seed only, never on
/// the thread count. `progress(done, total)` is called from the calling thread after each block
/// (optional).
template <class Episode>
[[nodiscard]] EpisodeDataset collect_episodes(EpisodeShape shape, Index episodes, Index length,
                                              std::uint64_t seed, Episode&& episode,
                                              const std::function<void(Index, Index)>& progress) {
  // Sizes in double: 2e9 episodes of 2e9 steps overflow any integer product.
  const double states = static_cast<double>(episodes) * (static_cast<double>(length) + 1);
  check_memory(4 * (states * static_cast<double>(shape.obs_dim + shape.sim_dim) +
                    static_cast<double>(episodes) * static_cast<double>(length) *
                        static_cast<double>(shape.act_dim)),
               cat("a dataset of ", episodes, " episodes of ", length, " steps"));
  EpisodeDataset data(shape.obs_dim, shape.act_dim, shape.sim_dim);
  data.reserve(episodes, episodes * (length + 1));
  const Rng base(seed);
  constexpr Index kBlock = 256;
  std::vector<Matrix<float>> obs(kBlock), act(kBlock), sim(kBlock);
  for (Index b0 = 0; b0 < episodes; b0 += kBlock) {
    const Index n = std::min(kBlock, episodes - b0);
    parallel_for(n, [&](Index k) {
      Rng rng = base.split(static_cast<std::uint64_t>(b0 + k));
      auto& o = obs[static_cast<std::size_t>(k)];
      auto& a = act[static_cast<std::size_t>(k)];
      auto& m = sim[static_cast<std::size_t>(k)];
      o.resize(shape.obs_dim, length + 1);
      a.resize(shape.act_dim, length);
      m.resize(shape.sim_dim, shape.sim_dim > 0 ? length + 1 : 0);
      episode(rng, o, a, m);
    });
    for (Index k = 0; k < n; ++k)
      data.add_episode(obs[static_cast<std::size_t>(k)], act[static_cast<std::size_t>(k)],
                       sim[static_cast<std::size_t>(k)]);
    if (progress) progress(b0 + n, episodes);
  }
  return data;
}

}  // namespace gofresh

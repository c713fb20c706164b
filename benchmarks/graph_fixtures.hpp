// Shared inputs of the graph benchmarks: U-maze datasets of a given size and an RNet trained
// on the maze (built once per process, then reused).
#pragma once

#include <map>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>

namespace gofresh::bench {

/// A random-action U-maze dataset of about `states` states (episodes of 1,000 steps, or one
/// shorter episode for small sizes).
inline const EpisodeDataset& umaze_dataset(Index states) {
  static std::map<Index, EpisodeDataset> cache;
  auto it = cache.find(states);
  if (it == cache.end()) {
    const Index length = std::min<Index>(1000, states - 1);
    const Index episodes = std::max<Index>(1, states / (length + 1));
    it = cache
             .emplace(states, envs::generate_umaze_dataset(
                                  {.episodes = episodes, .length = length, .seed = 7}))
             .first;
  }
  return it->second;
}

/// The maze RNet after a short training run (validation accuracy about 0.95), folded.
inline const FoldedRNet<float>& maze_rnet() {
  static const FoldedRNet<float> folded = [] {
    const auto& data = umaze_dataset(300 * 1001);
    Rng rng(1);
    SiameseRNet<float> net(envs::umaze_rnet_config(), rng);
    const PairSampler sampler(data, {.tau_reach = 5});
    (void)train_rnet(net, data, sampler, {.epochs = 5, .train_pairs = 200000, .val_pairs = 0});
    return net.fold();
  }();
  return folded;
}

/// Embeddings of a dataset of about `states` states.
inline const Matrix<float>& umaze_embeddings(Index states) {
  static std::map<Index, Matrix<float>> cache;
  auto it = cache.find(states);
  if (it == cache.end())
    it = cache.emplace(states, embed_states(maze_rnet(), umaze_dataset(states))).first;
  return it->second;
}

/// `count` node embeddings taken evenly from the dataset's states.
inline Matrix<float> spread_nodes(const Matrix<float>& emb, Index count) {
  Matrix<float> nodes(emb.rows(), count);
  for (Index k = 0; k < count; ++k) nodes.col(k) = emb.col(k * (emb.cols() / count));
  return nodes;
}

}  // namespace gofresh::bench

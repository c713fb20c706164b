/// @file
/// Self-supervised training pairs for the reachability network.
#pragma once

#include <cstdint>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// How pairs are drawn; defaults are the reference's (go_fresh/rnet/dataset.py of
/// facebookresearch/go-fresh) with the maze's tau_reach = 5.
struct PairSamplerConfig {
  Index tau_reach = 5;         ///< "reachable" means within this many environment steps
  double neg_ratio = 0.5;      ///< probability that a pair is negative
  double in_traj_ratio = 0.5;  ///< probability that a negative comes from the same episode
  bool directed = true;        ///< false: the undirected ablation, the window also extends
                               ///< tau_reach backward
  double valid_ratio = 0.05;   ///< the last int(E * valid_ratio) episodes are for validation
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const PairSamplerConfig& c, F&& f) {
  f("tau_reach", c.tau_reach);
  f("neg_ratio", c.neg_ratio);
  f("in_traj_ratio", c.in_traj_ratio);
  f("directed", c.directed);
  f("valid_ratio", c.valid_ratio);
}

/// Which episodes a pair is drawn from.
enum class Split { kTrain, kValidation };

/// A training pair of global state indices: label 1 iff `to` is reachable from `from` within
/// tau_reach steps of the same episode (for the directed sampler).
struct StatePair {
  Index from = 0;
  Index to = 0;
  bool positive = false;
};

/// Draws RNet training pairs from an episode dataset, exactly as the reference does:
///
/// 1. positive with probability 1 - neg_ratio;
/// 2. an episode of the split uniformly, a state i1 uniformly over all its T + 1 states;
/// 3. positives, and negatives with probability in_traj_ratio, stay in that episode; other
///    negatives take a uniformly random episode of the split (possibly the same one);
/// 4. the positive window is [i1, min(i1 + tau, T)] ([max(0, i1 - tau), ...] if undirected);
///    positives take i2 uniformly in the window (i2 = i1 included); in-episode negatives take
///    i2 uniformly outside it (so every earlier state is a negative in the directed case);
///    cross-episode negatives take i2 uniformly over the other episode;
/// 5. undirected only: the pair is swapped with probability 1/2.
///
/// Differences from the reference, on purpose: its episode draw never picks the last episode
/// of a split (an off-by-one in go_fresh/rnet/dataset.py); here every episode can be drawn. Its
/// in-episode negative is found by rejection; here it is drawn directly from the same uniform
/// distribution.
class PairSampler {
 public:
  /// @pre `data` outlives the sampler (a temporary does not compile).
  /// @throws std::invalid_argument for bad ratios, tau_reach < 1, a split without episodes, or
  /// an episode too short to have a negative for every state.
  template <class D>
  requires AnyTemporary<D> PairSampler(D&&, PairSamplerConfig)
  = delete;
  PairSampler(const EpisodeDataset& data, PairSamplerConfig config)
      : data_(&data), config_(config) {
    GOFRESH_EXPECTS(config.tau_reach >= 1,
                    cat("PairSamplerConfig: tau_reach must be >= 1, got ", config.tau_reach));
    GOFRESH_EXPECTS(config.neg_ratio >= 0 && config.neg_ratio <= 1,
                    cat("PairSamplerConfig: neg_ratio must be in [0, 1], got ", config.neg_ratio));
    GOFRESH_EXPECTS(
        config.in_traj_ratio >= 0 && config.in_traj_ratio <= 1,
        cat("PairSamplerConfig: in_traj_ratio must be in [0, 1], got ", config.in_traj_ratio));
    GOFRESH_EXPECTS(
        config.valid_ratio >= 0 && config.valid_ratio < 1,
        cat("PairSamplerConfig: valid_ratio must be in [0, 1), got ", config.valid_ratio));
    const Index episodes = data.num_episodes();
    GOFRESH_EXPECTS(episodes >= 1, "PairSampler: the dataset has no episodes");
    const auto val = static_cast<Index>(static_cast<double>(episodes) * config.valid_ratio);
    train_end_ = episodes - val;
    GOFRESH_EXPECTS(train_end_ >= 1, cat("PairSampler: valid_ratio ", config.valid_ratio,
                                         " leaves no training episode out of ", episodes));
    // Every state needs a state outside its window: T + 1 > window size.
    const Index window = !config.directed ? 2 * config.tau_reach + 1 : config.tau_reach + 1;
    for (Index e = 0; e < episodes; ++e)
      GOFRESH_EXPECTS(data.episode_length(e) + 1 > window,
                      cat("PairSampler: episode ", e, " has ", data.episode_length(e) + 1,
                          " states, too few for tau_reach = ", config.tau_reach,
                          " (a negative might not exist)"));
  }

  [[nodiscard]] const PairSamplerConfig& config() const noexcept { return config_; }
  /// Episodes [0, train_episodes()) train; the rest validate.
  [[nodiscard]] Index train_episodes() const noexcept { return train_end_; }
  [[nodiscard]] Index validation_episodes() const noexcept {
    return data_->num_episodes() - train_end_;
  }

  /// One pair from the split.
  /// @pre the split has at least one episode
  [[nodiscard]] StatePair sample(Rng& rng, Split split) const {
    const Index lo = split == Split::kTrain ? 0 : train_end_;
    const Index hi = split == Split::kTrain ? train_end_ : data_->num_episodes();
    GOFRESH_EXPECTS(hi > lo, "PairSampler: the validation split has no episodes");
    const bool pos = uniform01(rng) > config_.neg_ratio;
    const Index e1 = uniform_int(rng, lo, hi - 1);
    const Index last1 = data_->episode_length(e1);  // states are 0..last1
    const Index i1 = uniform_int(rng, 0, last1);
    const bool in_traj = pos || uniform01(rng) < config_.in_traj_ratio;
    const Index e2 = in_traj ? e1 : uniform_int(rng, lo, hi - 1);
    const Index low = !config_.directed ? std::max<Index>(0, i1 - config_.tau_reach) : i1;
    const Index high = std::min(i1 + config_.tau_reach, last1);
    Index i2;
    if (pos) {
      i2 = uniform_int(rng, low, high);
    } else if (in_traj) {
      // Uniform over {0..last1} minus [low, high].
      const Index outside = last1 + 1 - (high - low + 1);
      const Index k = uniform_int(rng, 0, outside - 1);
      i2 = k < low ? k : k + (high - low + 1);
    } else {
      i2 = uniform_int(rng, 0, data_->episode_length(e2));
    }
    StatePair pair{data_->state_index(e1, i1), data_->state_index(e2, i2), pos};
    if (!config_.directed && uniform01(rng) < 0.5) std::swap(pair.from, pair.to);
    return pair;
  }

  /// `count` pairs drawn in parallel: each run of `chunk` pairs (a training batch, say) uses
  /// its own stream derived from `rng`, so the result depends on `rng`, `count` and `chunk`
  /// only, not on the thread count. Advances `rng` once.
  [[nodiscard]] std::vector<StatePair> sample_many(Rng& rng, Index count, Split split,
                                                   Index chunk = 512) const {
    GOFRESH_EXPECTS(chunk >= 1, cat("PairSampler::sample_many: chunk must be >= 1, got ", chunk));
    const Rng base = rng.split(0x5eed);
    (void)rng();
    std::vector<StatePair> pairs(static_cast<std::size_t>(count));
    parallel_for_chunks(count, chunk, [&](Index c, Index begin, Index end) {
      Rng local = base.split(static_cast<std::uint64_t>(c));
      for (Index k = begin; k < end; ++k) pairs[static_cast<std::size_t>(k)] = sample(local, split);
    });
    return pairs;
  }

 private:
  const EpisodeDataset* data_;
  PairSamplerConfig config_;
  Index train_end_ = 0;
};

}  // namespace gofresh

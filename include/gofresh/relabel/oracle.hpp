/// @file
/// Oracle rewards from an environment's ground-truth distance, for diagnostics (oracle_reward
/// in go_fresh/envs/utils.py of facebookresearch/go-fresh).
#pragma once

#include <type_traits>

#include "gofresh/core/config.hpp"
#include "gofresh/relabel/concepts.hpp"

namespace gofresh {

/// Dense: -distance(s', g); sparse: 0 if distance(s', g) < threshold else -1.
enum class OracleReward { kDense, kSparse };

/// Uniform transition, uniform dataset goal, reward from `Distance`; no terminal. `Distance` is
/// a callable double(const observation&, const observation&) on dataset observation columns,
/// or double(Index s, Index g) on dataset state indices (for distances that need more than the
/// observation, such as simulator states).
template <class Distance>
class OracleRelabeler {
 public:
  /// @pre `data` outlives the relabeler (a temporary does not compile).
  /// @throws std::invalid_argument for an empty dataset.
  template <class D>
  requires AnyTemporary<D> OracleRelabeler(D&&, Distance, OracleReward, double, double = 1.0)
  = delete;
  OracleRelabeler(const EpisodeDataset& data, Distance distance, OracleReward kind,
                  double threshold, double reward_scale = 1.0)
      : data_(&data),
        distance_(std::move(distance)),
        kind_(kind),
        threshold_(threshold),
        scale_(reward_scale) {
    GOFRESH_EXPECTS(!data.empty(), "OracleRelabeler: the dataset has no episodes");
  }

  void sample(Rng& rng, SlotWriter& writer) const {
    const std::int64_t t = detail::sample_transition(*data_, rng);
    const std::int64_t s = data_->transition_state(t);
    const std::int64_t g = detail::sample_state(*data_, rng);
    using Column = decltype(data_->observation(s));
    double d;
    if constexpr (std::is_invocable_v<const Distance&, Column, Column>)
      d = static_cast<double>(distance_(data_->observation(s + 1), data_->observation(g)));
    else
      d = static_cast<double>(distance_(static_cast<Index>(s + 1), static_cast<Index>(g)));
    const double r = kind_ == OracleReward::kDense ? -d : (d < threshold_ ? 0.0 : -1.0);
    writer.write({s, s + 1, g, static_cast<float>(scale_ * r), false, SlotKind::kMain}, t);
  }

  void finish(ReplayBuffer&) {}

 private:
  const EpisodeDataset* data_;
  Distance distance_;
  OracleReward kind_;
  double threshold_;
  double scale_;
};

}  // namespace gofresh

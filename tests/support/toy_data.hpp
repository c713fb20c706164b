// Toy data and a toy reachability model for graph and relabeling tests.
#pragma once

#include <gofresh/core/random.hpp>
#include <gofresh/data/episode_dataset.hpp>
#include <gofresh/reachability/concepts.hpp>

namespace gofresh::test {

/// Ranges of a 2-D random walk: start uniform in [start_lo, start_hi]^2 per axis (x, y),
/// steps uniform in [step_lo, step_hi] per axis.
struct WalkRanges {
  float start_x_lo = 0, start_x_hi = 10, start_y_lo = 0, start_y_hi = 3;
  float step_x_lo = -0.2f, step_x_hi = 0.6f, step_y_lo = -0.3f, step_y_hi = 0.3f;
};

/// Episodes of a 2-D point whose action is its displacement.
inline EpisodeDataset random_walks(Index episodes, Index length, std::uint64_t seed,
                                   const WalkRanges& w = {}) {
  EpisodeDataset d(2, 2);
  Rng rng(seed);
  for (Index e = 0; e < episodes; ++e) {
    Matrix<float> obs(2, length + 1), act(2, length);
    obs.col(0) << uniform(rng, w.start_x_lo, w.start_x_hi),
        uniform(rng, w.start_y_lo, w.start_y_hi);
    for (Index t = 0; t < length; ++t) {
      act.col(t) << uniform(rng, w.step_x_lo, w.step_x_hi), uniform(rng, w.step_y_lo, w.step_y_hi);
      obs.col(t + 1) = obs.col(t) + act.col(t);
    }
    d.add_episode(obs, act);
  }
  return d;
}

/// A user-style model on raw 2-D states: b is reachable from a when it lies within `radius` of
/// a + (drift, 0); logit = radius - distance. Symmetric when drift is 0.
struct DriftModel {
  using scalar_type = float;
  float radius = 1.0f;
  float drift = 0.0f;
  Matrix<float> embed(const Matrix<float>& obs) const { return obs; }
  RowVector<float> logits(const Matrix<float>& from, const Matrix<float>& to) const {
    Matrix<float> d = to - from;
    d.row(0).array() -= drift;
    return RowVector<float>(radius - d.colwise().norm().array());
  }
};
static_assert(ReachabilityModel<DriftModel>);

}  // namespace gofresh::test

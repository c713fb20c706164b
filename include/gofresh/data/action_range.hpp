/// @file
/// The range of a dataset's actions: a check against the actor's bound (the tanh actor's
/// [-1, 1]) and a rescaling from another range.
#pragma once

#include <cmath>
#include <string_view>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// Per-dimension bounds of actions.
struct ActionRange {
  Vector<float> low, high;
};

/// The smallest and largest action of each dimension.
/// @throws std::invalid_argument for a dataset without transitions.
[[nodiscard]] inline ActionRange observed_action_range(const EpisodeDataset& data) {
  GOFRESH_EXPECTS(data.num_transitions() > 0, "observed_action_range: the dataset is empty");
  return {data.actions().rowwise().minCoeff(), data.actions().rowwise().maxCoeff()};
}

/// Refuses actions outside [-bound, bound]: a tanh actor (SAC's, bound 1) cannot produce them,
/// so its critic would learn the value of actions the policy never takes. `source` names the
/// data in the message, which gives the first such action and the remedy.
/// @throws std::invalid_argument naming the episode, step, dimension and value.
inline void check_action_bound(const EpisodeDataset& data, float bound, std::string_view source) {
  GOFRESH_EXPECTS(bound > 0, cat("check_action_bound: the bound must be > 0, got ", bound));
  const auto a = data.actions();
  for (Index t = 0; t < a.cols(); ++t)
    for (Index j = 0; j < a.rows(); ++j)
      if (!(std::abs(a(j, t)) <= bound)) {
        const Index e = data.episode_of_transition(t);
        const ActionRange r = observed_action_range(data);
        throw std::invalid_argument(
            cat(source, ": action ", t - data.transition_index(e, 0), " of episode ", e,
                " (dimension ", j, ") is ", a(j, t), ", outside the actor's [-", bound, ", ", bound,
                "]; the data's actions span [", r.low.minCoeff(), ", ", r.high.maxCoeff(),
                "]: give the range they were drawn from to be rescaled to [-1, 1] "
                "(DatasetLoadOptions::rescale_from, EpisodeDataset::rescale_actions)"));
      }
}

}  // namespace gofresh

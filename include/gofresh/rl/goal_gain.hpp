/// @file
/// A goal gain for the last stretch of an episode: the goal handed to a policy is moved away
/// from the state, along the offset between them, once it is near.
///
/// A policy trained on GO-FRESH's reward learns little about the last unit before a goal: the
/// graph term is flat inside the goal's node and the RNet term flattens where every state is
/// reachable. Such a policy slows to a stop close to the goal but, from some directions, just
/// outside the success radius. Handing it a goal g' = s + gain (g - s) while g lies within
/// `radius` of s makes a goal at distance d look like one at gain d, and the policy stops
/// where gain d is the distance it would stop at: about d / gain from the real goal. It is a
/// test-time setting, off (gain 1) by default and in the paper's protocol; it needs no
/// retraining and uses nothing the policy does not already see (the state and the goal).
#pragma once

#include <cmath>
#include <utility>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh {

/// Where and how much the goal is moved; the defaults leave it alone.
struct GoalGainConfig {
  /// The factor on the offset g - s; 1 leaves the goal as it is.
  double gain = 1.0;
  /// The gain applies while the offset's norm is below this (in the observation's units).
  double radius = 0.0;
  /// The offset is over the first `dims` entries of observation and goal, which must be
  /// positions in one frame (the U-maze's x and y: 2); the other entries are left alone.
  Index dims = 0;

  [[nodiscard]] bool active() const noexcept { return gain != 1.0 && radius > 0.0 && dims > 0; }

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    GOFRESH_EXPECTS(std::isfinite(gain) && gain > 0.0,
                    cat("GoalGainConfig: gain must be finite and > 0, got ", gain));
    GOFRESH_EXPECTS(std::isfinite(radius) && radius >= 0.0,
                    cat("GoalGainConfig: radius must be finite and >= 0, got ", radius));
    GOFRESH_EXPECTS(dims >= 0, cat("GoalGainConfig: dims must be >= 0, got ", dims));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const GoalGainConfig& c, F&& f) {
  f("gain", c.gain);
  f("radius", c.radius);
  f("dims", c.dims);
}

/// The goals `goals` (one per column) with the gain applied against the states `obs`.
/// @throws std::invalid_argument if the shapes differ or have fewer rows than `dims`.
[[nodiscard]] inline Matrix<float> apply_goal_gain(const GoalGainConfig& c,
                                                   const Matrix<float>& obs,
                                                   const Matrix<float>& goals) {
  Matrix<float> out = goals;
  if (!c.active()) return out;
  GOFRESH_EXPECTS(
      obs.cols() == goals.cols() && obs.rows() >= c.dims && goals.rows() >= c.dims,
      cat("apply_goal_gain: ", obs.rows(), "x", obs.cols(), " states and ", goals.rows(), "x",
          goals.cols(), " goals for a gain over ", c.dims, " entries"));
  const auto gain = static_cast<float>(c.gain);
  for (Index k = 0; k < goals.cols(); ++k) {
    const Vector<float> offset = goals.col(k).head(c.dims) - obs.col(k).head(c.dims);
    if (static_cast<double>(offset.norm()) < c.radius)
      out.col(k).head(c.dims) = obs.col(k).head(c.dims) + gain * offset;
  }
  return out;
}

/// A policy `policy(obs, goals)` (batched, as `evaluate` calls it) that sees its goals with the
/// gain applied. Under a planner, wrap the policy first (PlannedPolicy(planner,
/// GoalGainPolicy(...))) so that waypoints get the gain too.
template <class Policy>
class GoalGainPolicy {
 public:
  /// @throws std::invalid_argument for a bad config.
  GoalGainPolicy(GoalGainConfig config, Policy policy)
      : config_((config.validate(), config)), policy_(std::move(policy)) {}

  Matrix<float> operator()(const Matrix<float>& obs, const Matrix<float>& goals) {
    if (!config_.active()) return policy_(obs, goals);
    return policy_(obs, apply_goal_gain(config_, obs, goals));
  }

  [[nodiscard]] const GoalGainConfig& config() const noexcept { return config_; }

 private:
  GoalGainConfig config_;
  Policy policy_;
};

}  // namespace gofresh

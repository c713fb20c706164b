/// @file
/// An offline dataset of reward-free episodes in contiguous float32 storage.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gofresh/core/checksum.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh {

/// Episodes of observations, actions and optional simulator states.
///
/// Convention: an episode of T transitions has T + 1 states. Transition t of an episode is
/// (obs[t], act[t], obs[t + 1]): the action at index t leads from state t to state t + 1.
/// (The reference's per-episode files store T + 1 actions with a dummy action[0]; the loaders
/// convert.) Storage is one matrix per kind, one column per state or transition, episodes one
/// after another, so a state, an episode or a prefix of dimensions is a zero-copy block.
///
/// Indexing: states are numbered 0..num_states()-1 across all episodes, transitions
/// 0..num_transitions()-1; state_index(e, i) and transition_index(e, i) convert.
class EpisodeDataset {
 public:
  using Storage = Matrix<float>;
  using ConstColumn = decltype(std::declval<const Storage&>().col(0));
  using ConstBlock = decltype(std::declval<const Storage&>().middleCols(0, 1));

  EpisodeDataset() = default;

  /// An empty dataset with fixed dimensions; `sim_dim` may be 0 (no simulator states).
  /// @throws std::invalid_argument for obs_dim < 1, act_dim < 1 or sim_dim < 0.
  EpisodeDataset(Index obs_dim, Index act_dim, Index sim_dim = 0)
      : obs_(obs_dim, 0), act_(act_dim, 0), sim_(sim_dim, 0) {
    GOFRESH_EXPECTS(obs_dim >= 1, cat("EpisodeDataset: obs_dim must be >= 1, got ", obs_dim));
    GOFRESH_EXPECTS(act_dim >= 1, cat("EpisodeDataset: act_dim must be >= 1, got ", act_dim));
    GOFRESH_EXPECTS(sim_dim >= 0, cat("EpisodeDataset: sim_dim must be >= 0, got ", sim_dim));
  }

  /// Builds a dataset from whole arrays, taking them over without copying: `obs` is
  /// obs_dim x S, `act` act_dim x (S - E), `sim` sim_dim x S or empty, and `state_begin` holds
  /// the first state of each of the E episodes followed by S.
  /// @throws std::invalid_argument if the shapes or boundaries are inconsistent, an episode has
  /// fewer than 2 states, or a value is not finite.
  static EpisodeDataset from_arrays(Storage obs, Storage act, Storage sim,
                                    std::vector<Index> state_begin) {
    GOFRESH_EXPECTS(state_begin.size() >= 2 && state_begin.front() == 0,
                    "EpisodeDataset::from_arrays: state_begin must start at 0 and hold at least "
                    "one episode");
    for (std::size_t e = 1; e < state_begin.size(); ++e)
      GOFRESH_EXPECTS(state_begin[e] - state_begin[e - 1] >= 2,
                      cat("episode ", e - 1, ": needs at least 2 states, got ",
                          state_begin[e] - state_begin[e - 1]));
    const Index states = state_begin.back();
    const auto episodes = static_cast<Index>(state_begin.size()) - 1;
    GOFRESH_EXPECTS(obs.rows() >= 1 && obs.cols() == states,
                    cat("from_arrays: observations are ", obs.rows(), " x ", obs.cols(),
                        ", expected ", states, " columns"));
    GOFRESH_EXPECTS(act.rows() >= 1 && act.cols() == states - episodes,
                    cat("from_arrays: actions are ", act.rows(), " x ", act.cols(), ", expected ",
                        states - episodes, " columns"));
    GOFRESH_EXPECTS(
        sim.size() == 0 || sim.cols() == states,
        cat("from_arrays: simulator states have ", sim.cols(), " columns, expected ", states));
    EpisodeDataset d;
    d.obs_ = std::move(obs);
    d.act_ = std::move(act);
    d.sim_ = sim.size() == 0 ? Storage(0, 0) : std::move(sim);
    d.state_begin_ = std::move(state_begin);
    for (Index e = 0; e < episodes; ++e) {
      check_finite(d.episode_observations(e), e, "observation");
      check_finite(d.episode_actions(e), e, "action");
      if (d.sim_dim() > 0) check_finite(d.episode_sim_states(e), e, "simulator state");
    }
    return d;
  }

  /// Reserves room for `episodes` episodes holding `states` states in all.
  void reserve(Index episodes, Index states) {
    state_begin_.reserve(static_cast<std::size_t>(episodes + 1));
    if (obs_.cols() < states) obs_.conservativeResize(Eigen::NoChange, states);
    if (act_.cols() < states - episodes)
      act_.conservativeResize(Eigen::NoChange, states - episodes);
    if (sim_dim() > 0 && sim_.cols() < states) sim_.conservativeResize(Eigen::NoChange, states);
  }

  /// Appends one episode: `obs` is obs_dim x (T + 1), `act` is act_dim x T, `sim` is
  /// sim_dim x (T + 1) (or empty when sim_dim() == 0).
  /// @throws std::invalid_argument on a shape mismatch, T < 1, or a non-finite value (the
  /// message names the episode, the array and the entry).
  template <class O, class A, class Sm = Storage>
  void add_episode(const Eigen::MatrixBase<O>& obs, const Eigen::MatrixBase<A>& act,
                   const Eigen::MatrixBase<Sm>& sim = Storage()) {
    const Index e = num_episodes();
    const Index steps = act.cols();
    GOFRESH_EXPECTS(steps >= 1, cat("episode ", e, ": needs at least 1 transition, got 0"));
    GOFRESH_EXPECTS(obs.rows() == obs_dim() && obs.cols() == steps + 1,
                    cat("episode ", e, ": observation is ", obs.rows(), " x ", obs.cols(),
                        ", expected ", obs_dim(), " x ", steps + 1));
    GOFRESH_EXPECTS(act.rows() == act_dim(),
                    cat("episode ", e, ": action has ", act.rows(), " rows, expected ", act_dim()));
    GOFRESH_EXPECTS(sim.rows() == sim_dim() && (sim_dim() == 0 || sim.cols() == steps + 1),
                    cat("episode ", e, ": simulator state is ", sim.rows(), " x ", sim.cols(),
                        ", expected ", sim_dim(), " x ", steps + 1));
    check_finite(obs, e, "observation");
    check_finite(act, e, "action");
    if (sim_dim() > 0) check_finite(sim, e, "simulator state");
    const Index s0 = num_states();
    const Index t0 = num_transitions();
    grow(obs_, s0 + steps + 1);
    grow(act_, t0 + steps);
    obs_.middleCols(s0, steps + 1) = obs.template cast<float>();
    act_.middleCols(t0, steps) = act.template cast<float>();
    if (sim_dim() > 0) {
      grow(sim_, s0 + steps + 1);
      sim_.middleCols(s0, steps + 1) = sim.template cast<float>();
    }
    if (state_begin_.empty()) state_begin_.push_back(0);
    state_begin_.push_back(s0 + steps + 1);
  }

  /// Maps every action from [low, high] (per dimension) to [-1, 1], the range of a tanh actor:
  /// a = 2 (a - low) / (high - low) - 1. A policy trained on the result acts in that range; map
  /// its actions back with low + (a + 1) (high - low) / 2 for the robot.
  /// @throws std::invalid_argument for sizes other than act_dim(), or a bound that is not
  /// finite or has low >= high (naming the dimension).
  void rescale_actions(const Vector<float>& low, const Vector<float>& high) {
    GOFRESH_EXPECTS(low.size() == act_dim() && high.size() == act_dim(),
                    cat("rescale_actions: bounds of sizes ", low.size(), " and ", high.size(),
                        " for actions of ", act_dim(), " dimensions"));
    for (Index j = 0; j < act_dim(); ++j)
      GOFRESH_EXPECTS(std::isfinite(low(j)) && std::isfinite(high(j)) && low(j) < high(j),
                      cat("rescale_actions: dimension ", j, " has low ", low(j), " and high ",
                          high(j), " (needs finite low < high)"));
    const Vector<float> scale = 2.0f / (high - low).array();
    auto a = act_.leftCols(num_transitions());
    a = ((a.colwise() - low).array().colwise() * scale.array()) - 1.0f;
  }

  /// Releases spare capacity left by add_episode's geometric growth.
  void shrink_to_fit() {
    obs_.conservativeResize(Eigen::NoChange, num_states());
    act_.conservativeResize(Eigen::NoChange, num_transitions());
    if (sim_dim() > 0) sim_.conservativeResize(Eigen::NoChange, num_states());
  }

  [[nodiscard]] Index obs_dim() const noexcept { return obs_.rows(); }
  [[nodiscard]] Index act_dim() const noexcept { return act_.rows(); }
  [[nodiscard]] Index sim_dim() const noexcept { return sim_.rows(); }
  [[nodiscard]] bool has_sim_states() const noexcept { return sim_dim() > 0; }
  [[nodiscard]] bool empty() const noexcept { return num_episodes() == 0; }

  [[nodiscard]] Index num_episodes() const noexcept {
    return state_begin_.empty() ? 0 : static_cast<Index>(state_begin_.size()) - 1;
  }
  [[nodiscard]] Index num_states() const noexcept {
    return state_begin_.empty() ? 0 : state_begin_.back();
  }
  [[nodiscard]] Index num_transitions() const noexcept { return num_states() - num_episodes(); }

  /// Number of transitions T of episode e (it has T + 1 states).
  [[nodiscard]] Index episode_length(Index e) const {
    check_episode(e);
    return begin(e + 1) - begin(e) - 1;
  }
  /// The length shared by all episodes, or -1 if lengths differ (or the dataset is empty).
  [[nodiscard]] Index common_episode_length() const {
    if (empty()) return -1;
    const Index t = episode_length(0);
    for (Index e = 1; e < num_episodes(); ++e)
      if (episode_length(e) != t) return -1;
    return t;
  }

  /// Global index of state i (0..T) of episode e.
  [[nodiscard]] Index state_index(Index e, Index i) const {
    check_episode(e);
    GOFRESH_ASSERT(i >= 0 && i <= episode_length(e));
    return begin(e) + i;
  }
  /// Global index of transition i (0..T-1) of episode e.
  [[nodiscard]] Index transition_index(Index e, Index i) const {
    check_episode(e);
    GOFRESH_ASSERT(i >= 0 && i < episode_length(e));
    return begin(e) - e + i;
  }
  /// First global state index of episode e; episode_state_begin(num_episodes()) is the end.
  [[nodiscard]] Index episode_state_begin(Index e) const {
    GOFRESH_EXPECTS(e >= 0 && e <= num_episodes(),
                    cat("episode index ", e, " out of range [0, ", num_episodes(), "]"));
    return begin(e);
  }

  /// Episode holding global state s (binary search).
  [[nodiscard]] Index episode_of_state(Index s) const {
    GOFRESH_ASSERT(s >= 0 && s < num_states());
    const auto it = std::upper_bound(state_begin_.begin(), state_begin_.end(), s);
    return static_cast<Index>(it - state_begin_.begin()) - 1;
  }
  /// Episode holding global transition t.
  [[nodiscard]] Index episode_of_transition(Index t) const {
    GOFRESH_ASSERT(t >= 0 && t < num_transitions());
    // Transition t of episode e satisfies begin(e) - e <= t < begin(e + 1) - (e + 1).
    Index lo = 0;
    Index hi = num_episodes() - 1;
    while (lo < hi) {
      const Index mid = (lo + hi + 1) / 2;
      if (begin(mid) - mid <= t)
        lo = mid;
      else
        hi = mid - 1;
    }
    return lo;
  }
  /// Global state index of the first state of transition t (its next state is that + 1).
  [[nodiscard]] Index transition_state(Index t) const { return t + episode_of_transition(t); }

  /// All observations, obs_dim x num_states().
  [[nodiscard]] ConstBlock observations() const { return obs_.leftCols(num_states()); }
  /// All actions, act_dim x num_transitions().
  [[nodiscard]] ConstBlock actions() const { return act_.leftCols(num_transitions()); }
  /// All simulator states, sim_dim x num_states().
  [[nodiscard]] ConstBlock sim_states() const {
    return sim_.leftCols(sim_dim() > 0 ? num_states() : 0);
  }

  /// Observation of global state s.
  [[nodiscard]] ConstColumn observation(Index s) const { return obs_.col(s); }
  /// Action of global transition t.
  [[nodiscard]] ConstColumn action(Index t) const { return act_.col(t); }
  /// Simulator state of global state s.
  [[nodiscard]] ConstColumn sim_state(Index s) const { return sim_.col(s); }
  /// Observations of episode e, obs_dim x (T + 1).
  [[nodiscard]] ConstBlock episode_observations(Index e) const {
    check_episode(e);
    return obs_.middleCols(begin(e), begin(e + 1) - begin(e));
  }
  /// Actions of episode e, act_dim x T.
  [[nodiscard]] ConstBlock episode_actions(Index e) const {
    return act_.middleCols(transition_index(e, 0), episode_length(e));
  }
  /// Simulator states of episode e, sim_dim x (T + 1).
  [[nodiscard]] ConstBlock episode_sim_states(Index e) const {
    check_episode(e);
    return sim_.middleCols(sim_dim() > 0 ? begin(e) : 0,
                           sim_dim() > 0 ? begin(e + 1) - begin(e) : 0);
  }
  /// The first `dims` observation dimensions of every state, e.g. (x, y, ori) of the maze.
  /// @throws std::invalid_argument unless 1 <= dims <= obs_dim().
  [[nodiscard]] auto observation_prefix(Index dims) const {
    GOFRESH_EXPECTS(dims >= 1 && dims <= obs_dim(),
                    cat("observation_prefix: dims must be in [1, ", obs_dim(), "], got ", dims));
    return obs_.topLeftCorner(dims, num_states());
  }

  /// A digest of the dataset's content (sizes, episode boundaries, observations, actions and
  /// simulator states, by CRC-32 in two halves): equal datasets have equal digests, and a
  /// changed value anywhere changes it with near certainty. For cache keys of loaded data.
  [[nodiscard]] std::uint64_t content_digest() const {
    auto bytes = [](const auto& block) {
      // Storage is column-major and leftCols keeps the columns contiguous.
      return std::string_view(reinterpret_cast<const char*>(block.data()),
                              static_cast<std::size_t>(block.size()) * sizeof(float));
    };
    const std::string_view bounds(reinterpret_cast<const char*>(state_begin_.data()),
                                  state_begin_.size() * sizeof(Index));
    std::uint32_t a = crc32(bounds);
    for (const Index d : {obs_dim(), act_dim(), sim_dim()})
      a = crc32(std::string_view(reinterpret_cast<const char*>(&d), sizeof d), a);
    a = crc32(bytes(observations()), a);
    std::uint32_t b = crc32(bytes(actions()), a ^ 0x9e3779b9U);
    b = crc32(bytes(sim_states()), b);
    return (static_cast<std::uint64_t>(a) << 32) | b;
  }

  /// One transition as views: (obs[t], act[t], obs[t + 1]).
  struct Transition {
    ConstColumn obs;
    ConstColumn action;
    ConstColumn next_obs;
  };
  [[nodiscard]] Transition transition(Index t) const {
    const Index s = transition_state(t);
    return {obs_.col(s), act_.col(t), obs_.col(s + 1)};
  }

 private:
  [[nodiscard]] Index begin(Index e) const { return state_begin_[static_cast<std::size_t>(e)]; }
  void check_episode(Index e) const {
    GOFRESH_EXPECTS(e >= 0 && e < num_episodes(),
                    cat("episode index ", e, " out of range [0, ", num_episodes(), ")"));
  }

  static void grow(Storage& m, Index cols) {
    if (m.cols() >= cols) return;
    m.conservativeResize(Eigen::NoChange, std::max(cols, m.cols() + m.cols() / 2));
  }

  template <class D>
  static void check_finite(const Eigen::MatrixBase<D>& m, Index e, const char* what) {
    if (m.allFinite()) return;  // vectorised fast path; locate the bad entry only on failure
    for (Index j = 0; j < m.cols(); ++j)
      for (Index i = 0; i < m.rows(); ++i)
        if (!std::isfinite(static_cast<double>(m(i, j))))
          detail::throw_invalid_argument(cat("episode ", e, ": ", what, " [step ", j, ", dim ", i,
                                             "] is ", static_cast<double>(m(i, j))));
  }

  Storage obs_, act_, sim_;
  std::vector<Index> state_begin_;  // first state of each episode, then the end
};

}  // namespace gofresh

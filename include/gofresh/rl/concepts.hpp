/// @file
/// Concepts of the reinforcement-learning module: the actor and critic SAC trains, and the
/// goal-conditioned environments policies are evaluated in.
#pragma once

#include <concepts>
#include <string>
#include <utility>
#include <vector>

#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/chunked_form.hpp"
#include "gofresh/nn/concepts.hpp"

namespace gofresh {

/// A goal-conditioned stochastic policy with a reparameterised sample, for SAC.
///
/// All batches are `dim x n`, one sample per column. `sample(obs, goal, noise)` draws actions
/// from standard-normal `noise` (`act_dim x n`), read with `action()` (`act_dim x n`, in the
/// action box) and `log_prob()` (`1 x n`); `backward(d_action, d_log_prob)` then accumulates the
/// parameter gradients of a loss given its derivatives with respect to both. `act(obs, goal)`
/// returns the deterministic evaluation action.
///
/// Semantic requirements: a Module (its parameters are what SAC's policy optimiser updates);
/// `backward` refers to the last `sample`, and `act` may overwrite what `sample` kept, so call
/// `act` only between a backward and the next sample; copies are independent.
template <class A>
concept Actor = nn::Module<A> && std::copy_constructible<A> &&
    requires(A& a, const A& ca, const Matrix<typename A::scalar_type>& m,
             const RowVector<typename A::scalar_type>& r) {
  { ca.act_dim() } -> std::convertible_to<Index>;
  { a.act(m, m) } -> std::same_as<const Matrix<typename A::scalar_type>&>;
  a.sample(m, m, m);
  { ca.action() } -> std::same_as<const Matrix<typename A::scalar_type>&>;
  { ca.log_prob() } -> std::same_as<const RowVector<typename A::scalar_type>&>;
  a.backward(m, r);
};

/// A goal-conditioned twin Q-function for SAC's clipped double-Q.
///
/// `forward(obs, action, goal)` returns `2 x n`: row k is Q_k(s, a, g). `backward(dq)` takes
/// dL/dQ (`2 x n`) for the last forward and accumulates the parameter gradients;
/// `action_gradient(dq)` returns dL/daction (`act_dim x n`) for the last forward and leaves the
/// parameter gradients unchanged (the actor's loss differentiates the critic in its input only).
///
/// Semantic requirements: a Module whose copies are independent (the target network is a
/// copy, moved toward the critic by Polyak averaging over `parameters()`).
template <class C>
concept Critic = nn::Module<C> && std::copy_constructible<C> &&
    requires(C& c, const Matrix<typename C::scalar_type>& m) {
  { c.forward(m, m, m) } -> std::same_as<const Matrix<typename C::scalar_type>&>;
  c.backward(m);
  { c.action_gradient(m) } -> std::same_as<const Matrix<typename C::scalar_type>&>;
};

/// An Actor with the chunked form of nn/chunked_form.hpp, which lets SAC run the actor and
/// the critics on each batch chunk inside one parallel loop.
///
/// `begin_sample(obs, goal, noise)` then `sample_chunk(c0, n)` for every batch chunk is
/// `sample(obs, goal, noise)`; `begin_backward(d_action, d_log_prob)`, `backward_chunk(c, c0,
/// n)` for every chunk c, then every `reduce_item(k)`, k < `reduce_items()`, is
/// `backward(d_action, d_log_prob)`. `begin_` calls keep their arguments by reference; a chunk
/// reads only its own columns of them, so they may be computed chunk by chunk in the same loop.
template <class A>
concept ChunkedActor = Actor<A> && nn::GradientReducer<A> &&
    requires(A& a, const Matrix<typename A::scalar_type>& m,
             const RowVector<typename A::scalar_type>& r, Index i) {
  a.begin_sample(m, m, m);
  a.sample_chunk(i, i);
  a.begin_backward(m, r);
  a.backward_chunk(i, i, i);
};

/// A Critic with the chunked form (see ChunkedActor): `begin_forward(obs, action, goal)` then
/// `forward_chunk(obs, action, goal, c0, n)` for every chunk is `forward`, read with
/// `output()`; `begin_backward(dq)`, `backward_chunk(c, c0, n)` and the reduction items are
/// `backward(dq)`; `begin_action_gradient(dq)` then `action_gradient_chunk(c0, n)` is
/// `action_gradient(dq)`, read with `action_grad()`.
template <class C>
concept ChunkedCritic = Critic<C> && nn::GradientReducer<C> &&
    requires(C& c, const C& cc, const Matrix<typename C::scalar_type>& m, Index i) {
  c.begin_forward(m, m, m);
  c.forward_chunk(m, m, m, i, i);
  { cc.output() } -> std::same_as<const Matrix<typename C::scalar_type>&>;
  c.begin_backward(m);
  c.backward_chunk(i, i, i);
  c.begin_action_gradient(m);
  c.action_gradient_chunk(i, i);
  { cc.action_grad() } -> std::same_as<const Matrix<typename C::scalar_type>&>;
};

/// A goal-conditioned environment for evaluation: reset to one of a fixed set of goals, step,
/// and judge the state against the goal.
///
/// `reset(rng, goal)` starts an episode toward goal `goal` in [0, num_goals()), drawing any
/// start noise from `rng`; `step(action)` advances one policy step (including any action
/// repeat); `observation()` and `goal_observation()` are what the policy sees; `distance()` is
/// the oracle distance between the current state and the goal and `success()` the
/// environment's success test on the current state; `goal_group()` names the group the goal
/// is reported under (a maze room, a pose's name); `max_steps()` is the episode length in
/// policy steps.
///
/// Semantic requirements: copies are independent environments (evaluation runs one copy per
/// episode, in parallel); everything random comes from the `rng` given to reset.
template <class E>
concept GoalEnvironment = std::copy_constructible<E> &&
    requires(E& env, const E& cenv, Rng& rng, Index goal, const Vector<float>& action) {
  { cenv.num_goals() } -> std::convertible_to<Index>;
  { cenv.max_steps() } -> std::convertible_to<Index>;
  { cenv.obs_dim() } -> std::convertible_to<Index>;
  { cenv.act_dim() } -> std::convertible_to<Index>;
  env.reset(rng, goal);
  env.step(action);
  { cenv.observation() } -> std::convertible_to<Vector<float>>;
  { cenv.goal_observation() } -> std::convertible_to<Vector<float>>;
  { cenv.distance() } -> std::convertible_to<double>;
  { cenv.success() } -> std::convertible_to<bool>;
  { cenv.goal_group() } -> std::convertible_to<std::string>;
};

/// Checks `E` against GoalEnvironment one requirement at a time, each failure a static_assert
/// that names what is missing; true when all hold.
template <class E>
constexpr bool check_goal_environment() {
  static_assert(std::copy_constructible<E>,
                "GoalEnvironment: must be copy-constructible (evaluation copies it per episode)");
  static_assert(
      requires(const E& e) {
        { e.num_goals() } -> std::convertible_to<Index>;
        { e.max_steps() } -> std::convertible_to<Index>;
        { e.obs_dim() } -> std::convertible_to<Index>;
        { e.act_dim() } -> std::convertible_to<Index>;
      },
      "GoalEnvironment: num_goals(), max_steps(), obs_dim() and act_dim() must be const member "
      "functions returning Index");
  static_assert(
      requires(E & e, Rng & rng, Index goal) { e.reset(rng, goal); },
      "GoalEnvironment: reset(Rng&, Index goal) must start an episode toward a goal");
  static_assert(
      requires(E & e, const Vector<float>& a) { e.step(a); },
      "GoalEnvironment: step(const Vector<float>& action) must take one action");
  static_assert(
      requires(const E& e) {
        { e.observation() } -> std::convertible_to<Vector<float>>;
        { e.goal_observation() } -> std::convertible_to<Vector<float>>;
      },
      "GoalEnvironment: observation() and goal_observation() must be const member functions "
      "returning Vector<float>");
  static_assert(
      requires(const E& e) {
        { e.distance() } -> std::convertible_to<double>;
        { e.success() } -> std::convertible_to<bool>;
        { e.goal_group() } -> std::convertible_to<std::string>;
      },
      "GoalEnvironment: distance() (double), success() (bool) and goal_group() (std::string) "
      "must be const member functions");
  return GoalEnvironment<E>;
}

/// A GoalEnvironment that reports metrics of its own at the end of an episode (e.g. the
/// pusher's hand and puck distances): `metrics()` returns (name, value) pairs.
template <class E>
concept GoalEnvironmentWithMetrics = GoalEnvironment<E> && requires(const E& cenv) {
  { cenv.metrics() } -> std::convertible_to<std::vector<std::pair<std::string, double>>>;
};

}  // namespace gofresh

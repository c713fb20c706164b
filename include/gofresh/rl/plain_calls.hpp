/// @file
/// Adapters that hide an actor's or a critic's chunked form (ChunkedActor, ChunkedCritic).
///
/// SAC then runs each network call as parallel loops of its own instead of every network on
/// each batch chunk in one loop. The results are the same to the bit; what changes is the
/// number of loops per update. For measuring what the chunked form brings, and for testing a
/// network's chunked form against its plain calls.
#pragma once

#include <utility>

#include "gofresh/core/types.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh {

/// An Actor that offers only `A`'s plain calls.
template <Actor A>
class PlainActorCalls {
 public:
  using scalar_type = typename A::scalar_type;
  using S = scalar_type;

  explicit PlainActorCalls(A actor) : a_(std::move(actor)) {}

  [[nodiscard]] Index act_dim() const { return a_.act_dim(); }
  template <class D1, class D2>
  const Matrix<S>& act(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& goal) {
    return a_.act(obs, goal);
  }
  void sample(const Matrix<S>& obs, const Matrix<S>& goal, const Matrix<S>& noise) {
    a_.sample(obs, goal, noise);
  }
  [[nodiscard]] const Matrix<S>& action() const { return a_.action(); }
  [[nodiscard]] const RowVector<S>& log_prob() const { return a_.log_prob(); }
  void backward(const Matrix<S>& d_action, const RowVector<S>& d_log_prob) {
    a_.backward(d_action, d_log_prob);
  }
  void set_training(bool on) { a_.set_training(on); }
  [[nodiscard]] bool is_training() const { return a_.is_training(); }
  [[nodiscard]] auto parameters() { return a_.parameters(); }
  [[nodiscard]] auto buffers() { return a_.buffers(); }
  /// The wrapped actor.
  [[nodiscard]] A& inner() noexcept { return a_; }

 private:
  A a_;
};

/// A Critic that offers only `C`'s plain calls.
template <Critic C>
class PlainCriticCalls {
 public:
  using scalar_type = typename C::scalar_type;
  using S = scalar_type;

  explicit PlainCriticCalls(C critic) : c_(std::move(critic)) {}

  template <class D1, class D2, class D3>
  const Matrix<S>& forward(const Eigen::MatrixBase<D1>& obs, const Eigen::MatrixBase<D2>& action,
                           const Eigen::MatrixBase<D3>& goal) {
    return c_.forward(obs, action, goal);
  }
  void backward(const Matrix<S>& dq) { c_.backward(dq); }
  const Matrix<S>& action_gradient(const Matrix<S>& dq) { return c_.action_gradient(dq); }
  void set_training(bool on) { c_.set_training(on); }
  [[nodiscard]] bool is_training() const { return c_.is_training(); }
  [[nodiscard]] auto parameters() { return c_.parameters(); }
  [[nodiscard]] auto buffers() { return c_.buffers(); }
  /// The wrapped critic.
  [[nodiscard]] C& inner() noexcept { return c_; }

 private:
  C c_;
};

}  // namespace gofresh

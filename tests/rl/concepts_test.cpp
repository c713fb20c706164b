#include <catch2/catch.hpp>

#include <gofresh/rl/concepts.hpp>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/offline_trainer.hpp>
#include <gofresh/rl/sac.hpp>

#include "rl/line_world.hpp"

namespace {

using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;

// Archetypes: the least a type must provide to be an Actor or a Critic. A linear policy
// a = clip(W [obs; goal]) with log_prob 0, and a critic Q_k = v_k . [obs; a; goal].
struct ActorArchetype {
  using scalar_type = float;
  Matrix<float> w = Matrix<float>::Zero(1, 2), dw = Matrix<float>::Zero(1, 2);
  Matrix<float> in, a;
  RowVector<float> lp;
  [[nodiscard]] Index act_dim() const { return 1; }
  const Matrix<float>& act(const Matrix<float>& obs, const Matrix<float>& goal) {
    in.resize(2, obs.cols());
    in << obs, goal;
    a = (w * in).cwiseMax(-1.f).cwiseMin(1.f);
    return a;
  }
  void sample(const Matrix<float>& obs, const Matrix<float>& goal, const Matrix<float>&) {
    act(obs, goal);
    lp = RowVector<float>::Zero(obs.cols());
  }
  [[nodiscard]] const Matrix<float>& action() const { return a; }
  [[nodiscard]] const RowVector<float>& log_prob() const { return lp; }
  void backward(const Matrix<float>& da, const RowVector<float>&) { dw += da * in.transpose(); }
  std::vector<gofresh::nn::Parameter<float>> parameters() { return {{&w, &dw, "w"}}; }
  std::vector<gofresh::nn::Buffer<float>> buffers() { return {}; }
};

struct CriticArchetype {
  using scalar_type = float;
  Matrix<float> v = Matrix<float>::Constant(2, 3, 0.1f), dv = Matrix<float>::Zero(2, 3);
  Matrix<float> in, q, da;
  const Matrix<float>& forward(const Matrix<float>& obs, const Matrix<float>& act,
                               const Matrix<float>& goal) {
    in.resize(3, obs.cols());
    in << obs, act, goal;
    q = v * in;
    return q;
  }
  void backward(const Matrix<float>& dq) { dv += dq * in.transpose(); }
  const Matrix<float>& action_gradient(const Matrix<float>& dq) {
    da = v.col(1).transpose() * dq;
    return da;
  }
  std::vector<gofresh::nn::Parameter<float>> parameters() { return {{&v, &dv, "v"}}; }
  std::vector<gofresh::nn::Buffer<float>> buffers() { return {}; }
};

static_assert(gofresh::Actor<ActorArchetype>);
static_assert(gofresh::Critic<CriticArchetype>);
static_assert(gofresh::Actor<gofresh::GaussianActor<double>>);
static_assert(gofresh::Critic<gofresh::TwinCritic<double>>);
static_assert(!gofresh::Actor<gofresh::TwinCritic<float>>);
static_assert(!gofresh::Critic<gofresh::GaussianActor<float>>);
static_assert(gofresh::GoalEnvironment<gofresh::test::LineWorld>);
static_assert(gofresh::check_goal_environment<gofresh::test::LineWorld>());
static_assert(gofresh::OfflineAgent<gofresh::SAC<ActorArchetype, CriticArchetype>>);
static_assert(
    gofresh::OfflineAgent<gofresh::SAC<gofresh::GaussianActor<float>, gofresh::TwinCritic<float>>>);
static_assert(!gofresh::OfflineAgent<ActorArchetype>);  // no update(batch)

// Archetype: the least a type must provide to be a Relabeler.
struct RelabelerArchetype {
  void sample(gofresh::Rng&, gofresh::SlotWriter&) const {}
  void finish(gofresh::ReplayBuffer&) {}
};
static_assert(gofresh::Relabeler<RelabelerArchetype>);

}  // namespace

TEST_CASE("SAC composes with user actor and critic types", "[rl][concepts]") {
  gofresh::SAC<ActorArchetype, CriticArchetype> sac(ActorArchetype{}, CriticArchetype{},
                                                    {.tau = 1.0});
  gofresh::TransitionBatch<float> b;
  b.obs = Matrix<float>::Constant(1, 4, 0.5f);
  b.next_obs = b.obs;
  b.goal = Matrix<float>::Zero(1, 4);
  b.action = Matrix<float>::Constant(1, 4, 0.2f);
  b.reward = RowVector<float>::Constant(4, -1.f);
  b.not_done = RowVector<float>::Ones(4);
  const auto m = sac.update(b);
  CHECK(std::isfinite(m.critic_loss));
  CHECK(sac.critic().v != Matrix<float>::Constant(2, 3, 0.1f));  // the critic moved
  CHECK(sac.target_critic().v == sac.critic().v);                // tau = 1 copies
  CHECK(sac.actor().w != Matrix<float>::Zero(1, 2));             // so did the actor
}

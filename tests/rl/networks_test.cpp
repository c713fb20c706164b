#include <catch2/catch.hpp>

#include <cmath>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/tanh_gaussian.hpp>

#include "support/gradient_check.hpp"
#include "support/same_bits.hpp"

using gofresh::GaussianActor;
using gofresh::GoalNetworkConfig;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::Rng;
using gofresh::RowVector;
using gofresh::TwinCritic;
using gofresh::test::same_bits;

namespace {

GoalNetworkConfig small_config() {
  return {
      .obs_dim = 3, .goal_dim = 2, .act_dim = 2, .head_hidden = 5, .head_features = 4, .hidden = 6};
}

}  // namespace

TEST_CASE("GaussianActor: gradients of action and log-prob match finite differences",
          "[rl][networks][gradient]") {
  Rng rng(1);
  GaussianActor<double> actor(small_config(), rng);
  const Matrix<double> obs = gofresh::test::random_matrix(rng, 3, 7);
  const Matrix<double> goal = gofresh::test::random_matrix(rng, 2, 7);
  Matrix<double> noise(2, 7);
  gofresh::fill_normal(rng, noise);
  // L = sum(w_a .* action) + sum(w_l .* log_prob): both outputs stacked as one matrix.
  const auto r = gofresh::test::check_gradients(
      actor.parameters(), obs,
      [&](const Matrix<double>& o) {
        actor.sample(o, goal, noise);
        Matrix<double> y(3, 7);
        y.topRows(2) = actor.action();
        y.row(2) = actor.log_prob();
        return y;
      },
      [&](const Matrix<double>& dy) {
        const Matrix<double> da = dy.topRows(2);
        const RowVector<double> dl = dy.row(2);
        actor.backward(da, dl);
        return Matrix<double>();
      },
      rng);
  CHECK(r.max_param_error < 1e-6);
}

TEST_CASE("GaussianActor: deterministic action is tanh(mean); layout and init", "[rl][networks]") {
  Rng rng(2);
  GaussianActor<float> actor({.obs_dim = 7, .act_dim = 2}, rng);
  const Matrix<float> obs = Matrix<float>::Random(7, 5);
  const Matrix<float> goal = Matrix<float>::Random(7, 5);
  const Matrix<float> a = actor.act(obs, goal);
  CHECK(a.isApprox(Matrix<float>(actor.mean().array().tanh())));
  // Paper sizes: heads 7-64-64-16 (x2), trunk 32-256-256, mean and log-std 256-2.
  Index count = 0;
  for (const auto& p : actor.parameters()) {
    count += p.value->size();
    if (p.name.ends_with("bias")) CHECK(p.value->isZero());
  }
  const Index head = 7 * 64 + 64 + 64 * 64 + 64 + 64 * 16 + 16;
  CHECK(count == 2 * head + (32 * 256 + 256) + (256 * 256 + 256) + 2 * (256 * 2 + 2));
  CHECK(actor.parameters().front().name == "obs_head.0.weight");
  // Xavier-uniform bound of the first layer: sqrt(6 / (7 + 64)).
  CHECK(actor.parameters().front().value->cwiseAbs().maxCoeff() <= std::sqrt(6.0f / 71.0f));
}

TEST_CASE("TwinCritic: parameter and action gradients match finite differences",
          "[rl][networks][gradient]") {
  Rng rng(3);
  TwinCritic<double> critic(small_config(), rng);
  const Matrix<double> obs = gofresh::test::random_matrix(rng, 3, 6);
  const Matrix<double> goal = gofresh::test::random_matrix(rng, 2, 6);
  const Matrix<double> act = gofresh::test::random_matrix(rng, 2, 6);
  SECTION("parameters (both trunks and the shared heads)") {
    const auto r = gofresh::test::check_gradients(
        critic.parameters(), obs,
        [&](const Matrix<double>& o) { return Matrix<double>(critic.forward(o, act, goal)); },
        [&](const Matrix<double>& dq) {
          critic.backward(dq);
          return Matrix<double>();
        },
        rng);
    CHECK(r.max_param_error < 1e-6);
  }
  SECTION("actions, without touching the parameter gradients") {
    const auto r = gofresh::test::check_gradients(
        {}, act,
        [&](const Matrix<double>& a) { return Matrix<double>(critic.forward(obs, a, goal)); },
        [&](const Matrix<double>& dq) {
          for (const auto& p : critic.parameters()) p.grad->setZero();
          Matrix<double> da = critic.action_gradient(dq);
          for (const auto& p : critic.parameters()) CHECK(p.grad->isZero());
          return da;
        },
        rng);
    CHECK(r.max_input_error < 1e-6);
  }
}

TEST_CASE("Tanh-Gaussian: the log-density integrates to the Gaussian's probabilities",
          "[rl][tanh_gaussian]") {
  // P(a in [a0, a1]) for a = tanh(u), u ~ N(mu, sigma^2), equals the normal probability of
  // [atanh(a0), atanh(a1)]; integrate exp(log_prob) over a with Simpson's rule.
  const double mu = 0.3;
  const double log_std = -0.4;
  const double sigma = std::exp(log_std);
  auto density = [&](double a) {
    const Matrix<double> m = Matrix<double>::Constant(1, 1, mu);
    const Matrix<double> ls = Matrix<double>::Constant(1, 1, log_std);
    const Matrix<double> u = Matrix<double>::Constant(1, 1, std::atanh(a));
    return std::exp(gofresh::tanh_gaussian_log_prob(m, ls, u)(0));
  };
  auto normal_cdf = [&](double u) { return 0.5 * std::erfc(-(u - mu) / (sigma * std::sqrt(2.0))); };
  for (const auto& [a0, a1] : {std::pair{-0.9, 0.9}, std::pair{0.0, 0.5}, std::pair{0.5, 0.99}}) {
    const int n = 20000;
    const double h = (a1 - a0) / n;
    double integral = density(a0) + density(a1);
    for (int i = 1; i < n; ++i) integral += (i % 2 ? 4 : 2) * density(a0 + i * h);
    integral *= h / 3;
    const double expected = normal_cdf(std::atanh(a1)) - normal_cdf(std::atanh(a0));
    CHECK(integral == Approx(expected).epsilon(1e-4));
  }
}

TEST_CASE("Tanh-Gaussian: a sample's log-prob is the density at its action; clamp",
          "[rl][tanh_gaussian]") {
  Rng rng(4);
  Matrix<double> mean = gofresh::test::random_matrix(rng, 3, 5);
  Matrix<double> raw = gofresh::test::random_matrix(rng, 3, 5);
  raw(0, 0) = 5;    // clamped to 2
  raw(1, 1) = -30;  // clamped to -20
  Matrix<double> noise(3, 5);
  gofresh::fill_normal(rng, noise);
  gofresh::TanhGaussianSample<double> s;
  s.forward(mean, raw, noise);
  const Matrix<double> ls = raw.cwiseMax(-20.0).cwiseMin(2.0);
  const Matrix<double> u = mean + Matrix<double>(ls.array().exp() * noise.array());
  CHECK(s.action().isApprox(Matrix<double>(u.array().tanh())));
  const RowVector<double> expected = gofresh::tanh_gaussian_log_prob(mean, ls, u);
  // sigma = exp(-20) divides the round-off of u - mean in the reference formula.
  CHECK((s.log_prob() - expected).cwiseAbs().maxCoeff() < 1e-6);
  s.backward(Matrix<double>::Ones(3, 5), RowVector<double>::Ones(5));
  CHECK(s.log_std_grad()(0, 0) == 0);
  CHECK(s.log_std_grad()(1, 1) == 0);
  CHECK(s.log_std_grad()(2, 2) != 0);
}

TEST_CASE("Goal networks: invalid sizes are rejected with the field's name", "[rl][networks]") {
  Rng rng(5);
  CHECK_THROWS_WITH(GaussianActor<float>({.obs_dim = 0, .act_dim = 2}, rng),
                    Catch::Contains("obs_dim"));
  CHECK_THROWS_WITH(TwinCritic<float>({.obs_dim = 3, .act_dim = 0}, rng),
                    Catch::Contains("act_dim"));
  CHECK_THROWS_WITH(GaussianActor<float>({.obs_dim = 3, .act_dim = 1, .trunk_layers = 0}, rng),
                    Catch::Contains("trunk"));
  // An offset needs the entry in both the goal and the observation.
  CHECK_THROWS_WITH(
      TwinCritic<float>({.obs_dim = 3, .goal_dim = 2, .act_dim = 1, .relative_goal_dims = 3}, rng),
      Catch::Contains("relative_goal_dims") && Catch::Contains("got 3"));
  CHECK_THROWS_WITH(
      GaussianActor<float>({.obs_dim = 3, .act_dim = 1, .relative_goal_dims = -1}, rng),
      Catch::Contains("relative_goal_dims"));
}

TEST_CASE("Goal networks: relative goals are the absolute networks on goal - observation",
          "[rl][networks]") {
  // The same weights (the same seed); the relative networks get the goal itself, the absolute
  // ones the goal with its first two entries less the observation's. Outputs and parameter
  // gradients must agree, so the offset is what the goal head reads, forward and backward.
  GoalNetworkConfig absolute = small_config();
  GoalNetworkConfig relative = absolute;
  relative.relative_goal_dims = 2;
  Rng rng_a(21), rng_r(21), rng_x(22);
  GaussianActor<double> actor_a(absolute, rng_a), actor_r(relative, rng_r);
  TwinCritic<double> critic_a(absolute, rng_a), critic_r(relative, rng_r);
  const Index n = 300;  // two batch chunks
  const Matrix<double> obs = gofresh::test::random_matrix(rng_x, 3, n);
  const Matrix<double> goal = gofresh::test::random_matrix(rng_x, 2, n);
  const Matrix<double> noise = gofresh::test::random_matrix(rng_x, 2, n);
  const Matrix<double> offset = goal - obs.topRows(2);
  actor_a.sample(obs, offset, noise);
  actor_r.sample(obs, goal, noise);
  CHECK(actor_r.action().isApprox(actor_a.action(), 1e-12));
  const Matrix<double> d_action = gofresh::test::random_matrix(rng_x, 2, n);
  const RowVector<double> d_log_prob = gofresh::test::random_matrix(rng_x, 1, n);
  actor_a.backward(d_action, d_log_prob);
  actor_r.backward(d_action, d_log_prob);
  const auto pa = actor_a.parameters();
  const auto pr = actor_r.parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) CHECK(pr[i].grad->isApprox(*pa[i].grad, 1e-12));
  const Matrix<double> q = critic_a.forward(obs, d_action, offset);
  CHECK(critic_r.forward(obs, d_action, goal).isApprox(q, 1e-12));
  critic_a.backward(q);
  critic_r.backward(q);
  const auto qa = critic_a.parameters();
  const auto qr = critic_r.parameters();
  for (std::size_t i = 0; i < qa.size(); ++i) CHECK(qr[i].grad->isApprox(*qa[i].grad, 1e-12));
}

TEST_CASE("Goal networks: the chunked form, chunks in any order, gives the plain calls' bits",
          "[rl][networks]") {
  const GoalNetworkConfig c{.obs_dim = 4, .goal_dim = 3, .act_dim = 2};
  const Index n = 700;  // chunks of 256, 256 and 188
  const Index chunks = gofresh::nn::num_batch_chunks(n);
  const Index w = gofresh::nn::batch_chunk(n);
  // Runs f(c, c0, cols) for every chunk, last first.
  const auto backwards = [&](auto&& f) {
    for (Index k = chunks; k-- > 0;) f(k, k * w, std::min(n, (k + 1) * w) - k * w);
  };
  Rng rng_a(11), rng_b(11), rng_x(12);
  GaussianActor<float> actor_a(c, rng_a), actor_b(c, rng_b);
  TwinCritic<float> critic_a(c, rng_a), critic_b(c, rng_b);
  const Matrix<float> obs = gofresh::test::random_matrix(rng_x, 4, n).cast<float>();
  const Matrix<float> goal = gofresh::test::random_matrix(rng_x, 3, n).cast<float>();
  const Matrix<float> noise = gofresh::test::random_matrix(rng_x, 2, n).cast<float>();
  const Matrix<float> d_action = gofresh::test::random_matrix(rng_x, 2, n).cast<float>();
  const RowVector<float> d_log_prob = gofresh::test::random_matrix(rng_x, 1, n).cast<float>();
  const Matrix<float> dq = gofresh::test::random_matrix(rng_x, 2, n).cast<float>();

  actor_a.sample(obs, goal, noise);
  actor_b.begin_sample(obs, goal, noise);
  backwards([&](Index, Index c0, Index m) { actor_b.sample_chunk(c0, m); });
  CHECK(same_bits(actor_a.action(), actor_b.action()));
  CHECK(same_bits(Matrix<float>(actor_a.log_prob()), Matrix<float>(actor_b.log_prob())));
  actor_a.backward(d_action, d_log_prob);
  actor_b.begin_backward(d_action, d_log_prob);
  backwards([&](Index k, Index c0, Index m) { actor_b.backward_chunk(k, c0, m); });
  for (Index k = actor_b.reduce_items(); k-- > 0;) actor_b.reduce_item(k);
  const auto pa = actor_a.parameters();
  const auto pb = actor_b.parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) CHECK(same_bits(*pa[i].grad, *pb[i].grad));

  const Matrix<float>& q = critic_a.forward(obs, actor_a.action(), goal);
  critic_b.begin_forward(obs, actor_a.action(), goal);
  backwards([&](Index, Index c0, Index m) {
    critic_b.forward_chunk(obs, actor_a.action(), goal, c0, m);
  });
  CHECK(same_bits(q, critic_b.output()));
  critic_a.backward(dq);
  critic_b.begin_backward(dq);
  backwards([&](Index k, Index c0, Index m) { critic_b.backward_chunk(k, c0, m); });
  for (Index k = critic_b.reduce_items(); k-- > 0;) critic_b.reduce_item(k);
  const auto qa = critic_a.parameters();
  const auto qb = critic_b.parameters();
  for (std::size_t i = 0; i < qa.size(); ++i) CHECK(same_bits(*qa[i].grad, *qb[i].grad));
  const Matrix<float>& da = critic_a.action_gradient(dq);
  critic_b.begin_action_gradient(dq);
  backwards([&](Index, Index c0, Index m) { critic_b.action_gradient_chunk(c0, m); });
  CHECK(same_bits(da, critic_b.action_grad()));
}

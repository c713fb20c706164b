#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <gofresh/core/parallel.hpp>
#include <gofresh/relabel/oracle.hpp>
#include <gofresh/rl/evaluation.hpp>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/offline_trainer.hpp>
#include <gofresh/rl/plain_calls.hpp>
#include <gofresh/rl/sac.hpp>

#include "rl/line_world.hpp"
#include "support/same_bits.hpp"
#include "support/temp_dir.hpp"

using gofresh::GaussianActor;
using gofresh::GoalNetworkConfig;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::Rng;
using gofresh::TwinCritic;
using gofresh::test::same_bits;
using Agent = gofresh::SAC<GaussianActor<float>, TwinCritic<float>>;

namespace {

GoalNetworkConfig line_networks() {
  return {.obs_dim = 1, .act_dim = 1, .head_hidden = 32, .head_features = 16, .hidden = 64};
}

Agent make_agent(std::uint64_t seed, gofresh::SACConfig config) {
  Rng rng(seed);
  GaussianActor<float> actor(line_networks(), rng);
  TwinCritic<float> critic(line_networks(), rng);
  config.seed = seed;
  return Agent(std::move(actor), std::move(critic), config);
}

auto line_distance() {
  return [](const auto& a, const auto& b) { return static_cast<double>(std::abs(a(0) - b(0))); };
}

// Every parameter of both agents' networks and targets is bit-identical.
bool same_parameters(Agent& a, Agent& b) {
  auto same = [](auto pa, auto pb) {
    if (pa.size() != pb.size()) return false;
    for (std::size_t i = 0; i < pa.size(); ++i)
      if (*pa[i].value != *pb[i].value) return false;
    return true;
  };
  return same(a.actor().parameters(), b.actor().parameters()) &&
         same(a.critic().parameters(), b.critic().parameters()) &&
         same(a.target_critic().parameters(), b.target_critic().parameters());
}

template <class Agent>
std::vector<Matrix<float>> all_parameters(Agent& agent) {
  std::vector<Matrix<float>> out;
  for (const auto& p : agent.actor().parameters()) out.push_back(*p.value);
  for (const auto& p : agent.critic().parameters()) out.push_back(*p.value);
  for (const auto& p : agent.target_critic().parameters()) out.push_back(*p.value);
  return out;
}

}  // namespace

TEST_CASE("SAC: target update with tau = 1 copies, tau = 0 keeps", "[rl][sac]") {
  const auto data = gofresh::test::line_dataset(10, 20, 1);
  gofresh::ReplayBuffer buffer(data, 512);
  gofresh::OracleRelabeler relabeler(data, line_distance(), gofresh::OracleReward::kDense, 0.05);
  Rng rng(2);
  gofresh::fill(relabeler, buffer, rng);
  gofresh::TransitionBatch<float> batch;
  buffer.sample(rng, 64, batch);

  Agent copy = make_agent(3, {.tau = 1.0});
  copy.update(batch);
  auto c = copy.critic().parameters();
  auto t = copy.target_critic().parameters();
  for (std::size_t i = 0; i < c.size(); ++i) CHECK(*c[i].value == *t[i].value);

  Agent keep = make_agent(3, {.tau = 0.0});
  auto before = keep.target_critic();
  keep.update(batch);
  auto t0 = before.parameters();
  auto t1 = keep.target_critic().parameters();
  bool changed_critic = false;
  auto c1 = keep.critic().parameters();
  for (std::size_t i = 0; i < t0.size(); ++i) {
    CHECK(*t0[i].value == *t1[i].value);
    changed_critic = changed_critic || *c1[i].value != *t1[i].value;
  }
  CHECK(changed_critic);
}

TEST_CASE("SAC: a resumed run continues bit for bit", "[rl][sac][checkpoint]") {
  const auto data = gofresh::test::line_dataset(10, 20, 4);
  gofresh::ReplayBuffer buffer(data, 1024);
  gofresh::OracleRelabeler relabeler(data, line_distance(), gofresh::OracleReward::kDense, 0.05);
  Rng fill_rng(5);
  gofresh::fill(relabeler, buffer, fill_rng);
  const gofresh::SACConfig config{.auto_alpha = true};
  const int n = 5;
  gofresh::TransitionBatch<float> batch;

  Agent straight = make_agent(6, config);
  Rng batches(7);
  for (int i = 0; i < 2 * n; ++i) {
    buffer.sample(batches, 128, batch);
    straight.update(batch);
  }

  gofresh::test::TempDir dir;
  Rng resumed_batches(7);
  {
    Agent first = make_agent(6, config);
    for (int i = 0; i < n; ++i) {
      buffer.sample(resumed_batches, 128, batch);
      first.update(batch);
    }
    gofresh::save_sac(dir / "agent.bin", first);
  }
  Agent resumed = make_agent(99, config);  // other initial weights and noise stream
  CHECK_FALSE(same_parameters(straight, resumed));
  gofresh::load_sac(dir / "agent.bin", resumed);
  for (int i = 0; i < n; ++i) {
    buffer.sample(resumed_batches, 128, batch);
    resumed.update(batch);
  }
  CHECK(same_parameters(straight, resumed));
  CHECK(straight.alpha() == resumed.alpha());
  CHECK(straight.updates() == resumed.updates());
  CHECK(straight.alpha() != Approx(0.05));  // auto-tuning moved it

  SECTION("a checkpoint of another architecture is refused with the tensor's name") {
    Rng rng(8);
    GoalNetworkConfig wide = line_networks();
    wide.hidden = 32;
    Agent other(GaussianActor<float>(wide, rng), TwinCritic<float>(wide, rng), config);
    CHECK_THROWS_WITH(gofresh::load_sac(dir / "agent.bin", other),
                      Catch::Contains("agent.bin") && Catch::Contains("trunk"));
  }
}

TEST_CASE("SAC: invalid settings name the field", "[rl][sac]") {
  CHECK_THROWS_WITH(make_agent(1, {.gamma = 1.5}), Catch::Contains("gamma"));
  CHECK_THROWS_WITH(make_agent(1, {.tau = -1}), Catch::Contains("tau"));
  CHECK_THROWS_WITH(make_agent(1, {.lr = 0}), Catch::Contains("lr"));
  CHECK_THROWS_WITH(make_agent(1, {.alpha = -0.1}), Catch::Contains("alpha"));
}

TEST_CASE("evaluate: same results on any thread count; groups add up", "[rl][evaluation]") {
  const gofresh::test::LineWorld world;
  // A proportional controller: a = 10 (g - x) clipped, reaches every goal.
  auto controller = [](const Matrix<float>& obs, const Matrix<float>& goal) {
    return Matrix<float>((10.f * (goal - obs)).cwiseMax(-1.f).cwiseMin(1.f));
  };
  const int saved = gofresh::num_threads();
  gofresh::set_num_threads(1);
  const auto one = gofresh::evaluate(world, controller, {.episodes = 101, .seed = 3});
  gofresh::set_num_threads(2);
  const auto two = gofresh::evaluate(world, controller, {.episodes = 101, .seed = 3});
  gofresh::set_num_threads(saved);
  REQUIRE(one.episodes.size() == 101);
  for (std::size_t k = 0; k < one.episodes.size(); ++k) {
    CHECK(one.episodes[k].goal == two.episodes[k].goal);
    CHECK(one.episodes[k].final_distance == two.episodes[k].final_distance);
  }
  CHECK(one.overall.final_success == 1.0);
  CHECK(one.overall.anytime_success == 1.0);
  CHECK(one.groups.at("left").episodes + one.groups.at("right").episodes == 101);
  // Doing nothing succeeds only by luck of the start.
  auto idle = [](const Matrix<float>& obs, const Matrix<float>&) {
    return Matrix<float>(Matrix<float>::Zero(1, obs.cols()));
  };
  const auto none = gofresh::evaluate(world, idle, {.episodes = 101, .seed = 3});
  CHECK(none.overall.final_success < 0.2);
  CHECK(none.overall.final_distance > one.overall.final_distance);
  // The median of the final distances, against the episodes' own.
  std::vector<double> d;
  for (const auto& e : none.episodes) d.push_back(e.final_distance);
  std::sort(d.begin(), d.end());
  CHECK(none.overall.median_final_distance == d[50]);
  std::vector<const gofresh::EpisodeOutcome*> four;
  for (std::size_t k = 0; k < 4; ++k) four.push_back(&none.episodes[k]);
  std::vector<double> d4;
  for (const auto* e : four) d4.push_back(e->final_distance);
  std::sort(d4.begin(), d4.end());
  CHECK(gofresh::summarize(four).median_final_distance == Approx(0.5 * (d4[1] + d4[2])));
  auto wrong = [](const Matrix<float>& obs, const Matrix<float>&) {
    return Matrix<float>(Matrix<float>::Zero(2, obs.cols()));
  };
  CHECK_THROWS_WITH(gofresh::evaluate(world, wrong, {.episodes = 4}),
                    Catch::Contains("2 x 4 actions"));
}

namespace {
// LineWorld whose evaluation takes the goals in order.
struct OrderedLineWorld : gofresh::test::LineWorld {
  static constexpr bool kGoalsInOrder = true;
};
}  // namespace

TEST_CASE("evaluate: an environment with GoalsInOrder gets goal k mod num_goals",
          "[rl][evaluation]") {
  static_assert(gofresh::GoalsInOrder<OrderedLineWorld>);
  static_assert(!gofresh::GoalsInOrder<gofresh::test::LineWorld>);
  const OrderedLineWorld world;
  auto idle = [](const Matrix<float>& obs, const Matrix<float>&) {
    return Matrix<float>(Matrix<float>::Zero(1, obs.cols()));
  };
  const auto r = gofresh::evaluate(world, idle, {.episodes = 3 * world.num_goals() + 1});
  for (std::size_t k = 0; k < r.episodes.size(); ++k)
    CHECK(r.episodes[k].goal == static_cast<gofresh::Index>(k) % world.num_goals());
}

TEST_CASE("OfflineTrainer: SAC learns the 1-D toy offline from random data and oracle rewards",
          "[rl][sac][learning]") {
  const auto data = gofresh::test::line_dataset(200, 100, 10);
  gofresh::ReplayBuffer buffer(data, 100000);
  gofresh::OracleRelabeler relabeler(data, line_distance(), gofresh::OracleReward::kDense, 0.05);
  Agent agent = make_agent(11, {.gamma = 0.9, .alpha = 0.01, .lr = 1e-3});
  gofresh::OfflineTrainer trainer(
      agent, relabeler, buffer,
      {.epochs = 6, .updates_per_epoch = 500, .batch_size = 256, .eval_interval = 0, .seed = 12});
  const gofresh::test::LineWorld world;
  auto evaluate = [&](Agent& a) {
    return gofresh::evaluate(
        world, [&](const Matrix<float>& o, const Matrix<float>& g) { return a.act(o, g); },
        {.episodes = 200, .seed = 13});
  };
  const auto before = evaluate(agent);
  std::optional<gofresh::EvaluationResult> after;
  while (!trainer.done()) {
    auto report = trainer.run_epoch(evaluate);
    if (report.eval) after = report.eval;
  }
  REQUIRE(after);
  INFO("success before " << before.overall.final_success << ", after "
                         << after->overall.final_success);
  CHECK(before.overall.final_success < 0.3);
  CHECK(after->overall.final_success > 0.9);
}

TEST_CASE("OfflineTrainer: resuming from a checkpoint gives the same agent", "[rl][checkpoint]") {
  const auto data = gofresh::test::line_dataset(20, 30, 14);
  gofresh::ReplayBuffer buffer(data, 2000);
  gofresh::OracleRelabeler relabeler(data, line_distance(), gofresh::OracleReward::kDense, 0.05);
  const gofresh::OfflineTrainerConfig config{
      .epochs = 4, .updates_per_epoch = 3, .batch_size = 64, .eval_interval = 0, .seed = 15};
  auto no_eval = [](Agent&) { return gofresh::EvaluationResult{}; };
  Agent straight = make_agent(16, {});
  gofresh::OfflineTrainer a(straight, relabeler, buffer, config);
  while (!a.done()) a.run_epoch(no_eval);

  gofresh::test::TempDir dir;
  {
    Agent first = make_agent(16, {});
    gofresh::OfflineTrainer b(first, relabeler, buffer, config);
    b.run_epoch(no_eval);
    b.run_epoch(no_eval);
    b.save(dir / "trainer.bin");
  }
  Agent resumed = make_agent(17, {});
  gofresh::OfflineTrainer c(resumed, relabeler, buffer, config);
  c.load(dir / "trainer.bin");
  CHECK(c.epoch() == 2);
  while (!c.done()) c.run_epoch(no_eval);
  CHECK(same_parameters(straight, resumed));

  SECTION("a truncated checkpoint is refused and names the file") {
    const std::string bytes = gofresh::read_file(dir / "trainer.bin");
    gofresh::write_file_atomic(dir / "cut.bin", bytes.substr(0, bytes.size() / 2));
    CHECK_THROWS_WITH(c.load(dir / "cut.bin"), Catch::Contains("cut.bin"));
  }
}

TEST_CASE("SAC: the update's chunked form gives the bits of the networks' plain calls",
          "[rl][sac]") {
  using Plain = gofresh::SAC<gofresh::PlainActorCalls<GaussianActor<float>>,
                             gofresh::PlainCriticCalls<TwinCritic<float>>>;
  static_assert(gofresh::ChunkedActor<GaussianActor<float>> &&
                gofresh::ChunkedCritic<TwinCritic<float>>);
  static_assert(!gofresh::ChunkedActor<gofresh::PlainActorCalls<GaussianActor<float>>> &&
                !gofresh::ChunkedCritic<gofresh::PlainCriticCalls<TwinCritic<float>>>);
  const GoalNetworkConfig nets{.obs_dim = 5, .goal_dim = 3, .act_dim = 2};
  const int saved = gofresh::num_threads();
  for (const Index n : {7, 256, 300, 1100}) {  // one chunk, two half chunks, a short last chunk
    for (const int threads : {1, 2}) {
      CAPTURE(n, threads);
      gofresh::set_num_threads(threads);
      Rng rng_a(3), rng_b(3), rng_x(4);
      const gofresh::SACConfig config{.alpha = 0.2, .auto_alpha = true, .seed = 9};
      Agent chunked(GaussianActor<float>(nets, rng_a), TwinCritic<float>(nets, rng_a), config);
      Plain plain(gofresh::PlainActorCalls(GaussianActor<float>(nets, rng_b)),
                  gofresh::PlainCriticCalls(TwinCritic<float>(nets, rng_b)), config);
      gofresh::TransitionBatch<float> b;
      b.obs.resize(5, n);
      b.next_obs.resize(5, n);
      b.goal.resize(3, n);
      b.action.resize(2, n);
      b.reward.resize(n);
      b.not_done.resize(n);
      for (int u = 0; u < 4; ++u) {
        gofresh::fill_uniform(rng_x, b.obs, -1.f, 1.f);
        gofresh::fill_uniform(rng_x, b.next_obs, -1.f, 1.f);
        gofresh::fill_uniform(rng_x, b.goal, -1.f, 1.f);
        gofresh::fill_uniform(rng_x, b.action, -1.f, 1.f);
        gofresh::fill_uniform(rng_x, b.reward, -1.f, 0.f);
        for (Index k = 0; k < n; ++k) b.not_done(k) = k % 5 == 0 ? 0.f : 1.f;
        const auto mc = chunked.update(b);
        const auto mp = plain.update(b);
        CHECK(mc.critic_loss == mp.critic_loss);
        CHECK(mc.actor_loss == mp.actor_loss);
        CHECK(mc.q_mean == mp.q_mean);
        CHECK(mc.target_mean == mp.target_mean);
        CHECK(mc.log_prob == mp.log_prob);
        CHECK(mc.alpha == mp.alpha);
      }
      const auto pc = all_parameters(chunked);
      const auto pp = all_parameters(plain);
      REQUIRE(pc.size() == pp.size());
      for (std::size_t i = 0; i < pc.size(); ++i) CHECK(same_bits(pc[i], pp[i]));
      CHECK(same_bits(chunked.act(b.obs, b.goal), plain.act(b.obs, b.goal)));
    }
  }
  gofresh::set_num_threads(saved);
}

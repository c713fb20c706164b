#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/mujoco/handles.hpp>
#include <gofresh/envs/mujoco/pusher.hpp>
#include <gofresh/rl/evaluation.hpp>

using gofresh::Vector;
using gofresh::mujoco::Pusher;

namespace {
Vector<float> act(float x, float y) {
  Vector<float> a(2);
  a << x, y;
  return a;
}
}  // namespace

TEST_CASE("MuJoCo handles: parser errors carry MuJoCo's message; data copies are deep",
          "[envs][mujoco]") {
  CHECK_THROWS_WITH(gofresh::mujoco::Model::from_string("<mujoco><worldbody><bogus/>", "bad.xml"),
                    Catch::Contains("bad.xml") && Catch::Contains("MuJoCo"));
  CHECK_THROWS_WITH(gofresh::mujoco::Model::from_file("/nonexistent/model.xml"),
                    Catch::Contains("/nonexistent/model.xml"));
  const auto model = Pusher::model();
  gofresh::mujoco::Data a(model);
  a->qpos[0] = 0.25;
  gofresh::mujoco::Data b = a;
  b->qpos[0] = 0.5;
  CHECK(a->qpos[0] == 0.25);
  CHECK(b->qpos[0] == 0.5);
  CHECK_THROWS_WITH(model->id(mjOBJ_BODY, "nope"), Catch::Contains("'nope'"));
}

TEST_CASE("Pusher: the hand moves 2 cm per unit action and stops at its box", "[envs][pusher]") {
  Pusher env;
  CHECK(env.hand()[0] == Approx(-0.02));
  CHECK(env.hand()[1] == Approx(0.55));
  env.step(act(0.5f, 0.f));
  CHECK(env.hand()[0] == Approx(-0.01));
  env.step(act(-1.f, 0.f));
  CHECK(env.hand()[0] == Approx(-0.03));
  env.step(act(0.f, -1.f));  // already at y = 0.55
  CHECK(env.hand()[1] == Approx(0.55));
  for (int i = 0; i < 20; ++i) env.step(act(-3.f, 0.f));  // actions are clipped to [-1, 1]
  CHECK(env.hand()[0] == Approx(-0.1));
  const auto o = env.observation();
  CHECK(static_cast<double>(o(0)) == Approx(-0.1));
  // The hand slid along y = 0.55, below the puck (whose edge is at 0.56): it stays put.
  CHECK(static_cast<double>(o(2)) == Approx(0.0).margin(1e-9));
  CHECK(static_cast<double>(o(3)) == Approx(0.6).margin(1e-9));
}

TEST_CASE("Pusher: a pushed puck moves, stops, and never lets the hand through", "[envs][pusher]") {
  Pusher env;
  env.reset_to({-0.1, 0.6}, {0.0, 0.6});
  // Push toward +x along the puck's centre line for 8 steps (16 cm of hand travel).
  double min_gap = 1;
  for (int i = 0; i < 8; ++i) {
    env.step(act(1.f, 0.f));
    const auto h = env.hand();
    const auto p = env.puck();
    min_gap = std::min(min_gap, std::hypot(h[0] - p[0], h[1] - p[1]));
  }
  const auto p = env.puck();
  INFO("puck " << p[0] << ", " << p[1] << " hand " << env.hand()[0] << " gap " << min_gap);
  CHECK(p[0] > 0.05);                    // the puck was pushed
  CHECK(std::abs(p[1] - 0.6) < 0.01);    // straight ahead
  CHECK(min_gap > 0.04 + 0.01 - 0.005);  // contact, no tunnelling
  CHECK(p[0] > env.hand()[0]);           // still in front of the hand
  // Left alone, it comes to rest.
  for (int i = 0; i < 10; ++i) env.step(act(-1.f, 0.f));
  const auto rest = env.puck();
  env.step(act(-1.f, 0.f));
  CHECK(std::abs(env.puck()[0] - rest[0]) < 1e-6);
  CHECK_THROWS_WITH(env.reset_to({0.0, 0.6}, {0.0, 0.6}), Catch::Contains("overlaps"));
}

TEST_CASE("Pusher: untouched puck does not move; stepping is deterministic", "[envs][pusher]") {
  Pusher a, b;
  for (int i = 0; i < 30; ++i) {
    const auto u = act(static_cast<float>(std::sin(i)), -1.f);  // hand stays at y = 0.55
    a.step(u);
    b.step(u);
  }
  CHECK(a.puck()[0] == 0.0);
  CHECK(a.puck()[1] == 0.6);
  Pusher c = a;  // copies continue independently and identically
  for (int i = 0; i < 10; ++i) {
    a.step(act(0.3f, 1.f));
    c.step(act(0.3f, 1.f));
  }
  CHECK(a.observation() == c.observation());
  CHECK(a.observation() != b.observation());
}

TEST_CASE("Pusher dataset: random actions from the fixed start, thread-count independent",
          "[envs][pusher]") {
  const int saved = gofresh::num_threads();
  gofresh::set_num_threads(1);
  const auto one =
      gofresh::mujoco::generate_pusher_dataset({.episodes = 6, .length = 40, .seed = 2});
  gofresh::set_num_threads(2);
  const auto two =
      gofresh::mujoco::generate_pusher_dataset({.episodes = 6, .length = 40, .seed = 2});
  gofresh::set_num_threads(saved);
  REQUIRE(one.num_episodes() == 6);
  CHECK(one.num_transitions() == 240);
  bool moved = false;
  for (gofresh::Index e = 0; e < 6; ++e) {
    CHECK(one.episode_observations(e) == two.episode_observations(e));
    const auto obs = one.episode_observations(e);
    CHECK(static_cast<double>(obs(2, 0)) == Approx(0.0).margin(1e-7));
    CHECK(static_cast<double>(obs(3, 0)) == Approx(0.6));
    moved = moved || std::abs(obs(2, 40) - obs(2, 0)) > 1e-4f;
    CHECK(obs.row(0).maxCoeff() <= 0.1f + 1e-6f);
    CHECK(obs.row(1).minCoeff() >= 0.55f - 1e-6f);
  }
  CHECK(moved);  // some random walk reaches the puck
}

TEST_CASE("PusherGoalEnv: the reference goals, distances and success", "[envs][pusher]") {
  gofresh::mujoco::PusherGoalEnv env;
  REQUIRE(env.num_goals() == 500);
  CHECK(env.max_steps() == 50);
  gofresh::Rng rng(1);
  env.reset(rng, 0);
  const auto g = env.goal_observation();
  CHECK(static_cast<double>(g(0)) == Approx(0.050584788776708106));
  CHECK(static_cast<double>(g(3)) == Approx(0.6278473527160358));
  // The puck starts at (0, 0.6): its distance to goal 0's puck position.
  CHECK(env.puck_distance() == Approx(std::hypot(0.050408901445071264, 0.0278473527160358)));
  CHECK_FALSE(env.success());
  const auto m = env.metrics();
  REQUIRE(m.size() == 3);
  CHECK(m[2].second == Approx(0.5 * (m[0].second + m[1].second)));
  gofresh::mujoco::PusherGoalEnv here({{-0.02, 0.55, 0.005, 0.6}});
  here.reset(rng, 0);
  CHECK(here.success());  // within 1.5 cm of the puck's start
}

TEST_CASE("read_pusher_goals: named columns; errors name the file", "[envs][pusher]") {
  const auto goals = gofresh::mujoco::read_pusher_goals(GOFRESH_TEST_DATA_DIR "/pusher_goals.csv");
  REQUIRE(goals.size() == 2);
  CHECK(goals[1][2] == 0.1);
  CHECK_THROWS_WITH(gofresh::mujoco::read_pusher_goals(GOFRESH_TEST_DATA_DIR "/npz/savez.npz"),
                    Catch::Contains("savez.npz"));
}

TEST_CASE("PusherGoalEnv: evaluation averages its own metrics", "[envs][pusher]") {
  const gofresh::mujoco::PusherGoalEnv env;
  auto idle = [](const gofresh::Matrix<float>& obs, const gofresh::Matrix<float>&) {
    return gofresh::Matrix<float>(gofresh::Matrix<float>::Zero(2, obs.cols()));
  };
  const auto r = gofresh::evaluate(env, idle, {.episodes = 20, .seed = 4, .max_steps = 3});
  REQUIRE(r.overall.metrics.size() == 3);
  // The puck never moves, so its distance is the oracle distance, averaged the same way.
  CHECK(r.overall.metrics.at("puck_distance") == Approx(r.overall.final_distance));
  CHECK(r.overall.metrics.at("average_distance") ==
        Approx(0.5 * (r.overall.metrics.at("hand_distance") + r.overall.final_distance)));
  CHECK(r.episodes[0].metrics.size() == 3);
}

#include <catch2/catch.hpp>

#include <cmath>
#include <gofresh/envs/mujoco/walker.hpp>
#include <gofresh/io/csv.hpp>

using gofresh::Index;
using gofresh::mujoco::Walker;
using gofresh::mujoco::WalkerPose;

TEST_CASE("Walker: goal observations by forward kinematics match the reference's",
          "[envs][walker]") {
  const auto table = gofresh::io::read_csv(GOFRESH_TEST_DATA_DIR "/walker-eval-goals.csv");
  const Index name = table.column("name"), kind = table.column("kind"), v0 = table.column("v0");
  const auto& goals = gofresh::mujoco::roboyoga_goals();
  REQUIRE(goals.size() == 12);
  int checked = 0;
  for (Index r = 0; r < table.num_rows(); ++r) {
    if (table.cell(r, kind) == "state") {
      INFO(table.cell(r, name));
      for (Index i = 0; i < 9; ++i)
        CHECK(goals[static_cast<std::size_t>(r)].qpos[static_cast<std::size_t>(i)] ==
              Approx(table.number(r, v0 + i)).margin(1e-12));
      continue;
    }
    const auto& goal = goals[static_cast<std::size_t>(r - 12)];
    INFO(goal.name);
    CHECK(table.cell(r, name) == goal.name);
    const auto obs = Walker::observation_of<double>(goal.qpos);
    for (Index i = 0; i < 24; ++i) CHECK(obs(i) == Approx(table.number(r, v0 + i)).margin(1e-3));
    ++checked;
  }
  CHECK(checked == 12);
}

TEST_CASE("Walker: RoboYoga pose distance and success", "[envs][walker]") {
  const WalkerPose goal = {-0.5, 0, 0, 0, -1.57, -0.8, 1.57, -1.57, 0};  // kneel
  CHECK(gofresh::mujoco::walker_pose_distance(goal, goal) == 0);
  // rootx and the ankles do not count.
  WalkerPose q = goal;
  q[1] = 5;
  q[5] = 0.7;
  q[8] = -0.7;
  CHECK(gofresh::mujoco::walker_pose_distance(q, goal) == 0);
  // The largest difference decides.
  q = goal;
  q[3] += 0.3;
  q[7] += 0.6;
  CHECK(gofresh::mujoco::walker_pose_distance(q, goal) == Approx(0.6));
  // Legs swapped: the same pose with left and right exchanged matches.
  const WalkerPose swapped = {-0.5, 0, 0, 1.57, -1.57, 0, 0, -1.57, -0.8};
  CHECK(gofresh::mujoco::walker_pose_distance(swapped, goal) == Approx(0));
  // The torso angle wraps: 2 pi - 0.1 away is 0.1 away.
  q = goal;
  q[2] = 2 * std::numbers::pi - 0.1;
  CHECK(gofresh::mujoco::walker_pose_distance(q, goal) == Approx(0.1));
  q[2] = std::numbers::pi;  // half a turn
  CHECK(gofresh::mujoco::walker_pose_distance(q, goal) == Approx(std::numbers::pi));

  gofresh::mujoco::WalkerGoalEnv env;
  CHECK(env.num_goals() == 12);
  CHECK(env.max_steps() == 500);
  gofresh::Rng rng(1);
  env.reset(rng, 3);
  CHECK(env.goal_group() == "kneel");
  CHECK(env.goal_observation().size() == 24);
}

TEST_CASE("Walker: random starts within the joint ranges; falls; deterministic steps",
          "[envs][walker]") {
  gofresh::Rng rng(2);
  Walker a(2), b(2);
  a.reset(rng);
  const auto q0 = a.pose();
  CHECK(q0[0] == 0);
  CHECK(q0[1] == 0);
  CHECK(std::abs(q0[2]) <= std::numbers::pi);
  for (const std::size_t hip : {3u, 6u}) {
    CHECK(q0[hip] >= -20 * std::numbers::pi / 180);
    CHECK(q0[hip] <= 100 * std::numbers::pi / 180);
  }
  for (const std::size_t knee : {4u, 7u}) CHECK(q0[knee] <= 0);
  b = a;
  gofresh::Vector<float> u(6);
  for (int t = 0; t < 50; ++t) {
    for (Index i = 0; i < 6; ++i) u(i) = static_cast<float>(std::sin(t + i));
    a.step(u);
    b.step(u);
  }
  CHECK(a.observation() == b.observation());
  CHECK(a.observation<double>()(14) < 1.3);  // it fell from its start height
  CHECK(a.observation<double>()(14) > 0.0);  // onto the floor, not through it
  u(2) = NAN;
  CHECK_THROWS_WITH(a.step(u), Catch::Contains("non-finite"));
}

TEST_CASE("Walker dataset: physics states, floor starts, coverage of the goals", "[envs][walker]") {
  const auto data = gofresh::mujoco::generate_walker_dataset(
      {.episodes = 4, .length = 30, .seed = 3, .floor_start_ratio = 1.0});
  REQUIRE(data.num_episodes() == 4);
  CHECK(data.sim_dim() == 18);
  // The simulator state's qpos reproduces the observation.
  const Index s = data.state_index(2, 10);
  WalkerPose q{};
  for (std::size_t i = 0; i < 9; ++i)
    q[i] = static_cast<double>(data.sim_states()(static_cast<Index>(i), s));
  const auto obs = Walker::observation_of<double>(q);
  for (Index i = 0; i < 15; ++i)
    CHECK(obs(i) == Approx(static_cast<double>(data.observation(s)(i))).margin(1e-4));
  // Floor starts begin low (lowest point 1 cm above the floor), not at 1.3.
  CHECK(data.observation(data.state_index(0, 0))(14) < 1.3f);
  const auto again = gofresh::mujoco::generate_walker_dataset(
      {.episodes = 4, .length = 30, .seed = 3, .floor_start_ratio = 1.0});
  CHECK(again.observations() == data.observations());
  // Coverage counts states near each goal; a dataset holding a goal pose counts it.
  gofresh::EpisodeDataset pose_data(24, 6, 18);
  gofresh::Matrix<float> o(24, 2), a = gofresh::Matrix<float>::Zero(6, 1), sim(18, 2);
  sim.setZero();
  const auto& goals = gofresh::mujoco::roboyoga_goals();
  for (Index i = 0; i < 9; ++i)
    sim(i, 1) = static_cast<float>(goals[3].qpos[static_cast<std::size_t>(i)]);
  o.col(0) = Walker::observation_of<float>(WalkerPose{});
  o.col(1) = Walker::observation_of<float>(goals[3].qpos);
  pose_data.add_episode(o, a, sim);
  const auto counts = gofresh::mujoco::walker_goal_coverage(pose_data, goals);
  CHECK(counts[3] == 1);
  CHECK(counts[0] == 0);
  CHECK_THROWS_WITH(gofresh::mujoco::walker_goal_coverage(gofresh::EpisodeDataset(24, 6), goals),
                    Catch::Contains("simulator state"));
}

TEST_CASE("read_walker_goals: named qpos columns", "[envs][walker]") {
  const auto goals = gofresh::mujoco::read_walker_goals(GOFRESH_TEST_DATA_DIR "/walker_goals.csv");
  REQUIRE(goals.size() == 2);
  CHECK(goals[0].name == "crouch");
  CHECK(goals[1].qpos[4] == -1.2);
  CHECK_THROWS_WITH(gofresh::mujoco::read_walker_goals(GOFRESH_TEST_DATA_DIR "/pusher_goals.csv"),
                    Catch::Contains("pusher_goals.csv") && Catch::Contains("'rootz'"));
}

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

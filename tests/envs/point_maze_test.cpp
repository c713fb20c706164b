#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <utility>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/mujoco/point_maze.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <gofresh/rl/evaluation.hpp>

#include "support/temp_dir.hpp"

using gofresh::Rng;
using gofresh::mujoco::MazeCell;
using gofresh::mujoco::PointMaze;
using gofresh::mujoco::PointMazeGoalEnv;
using gofresh::mujoco::PointMazeLayout;
using gofresh::mujoco::PointMazeType;

namespace {

constexpr PointMazeType kAll[] = {PointMazeType::kMedium, PointMazeType::kLarge,
                                  PointMazeType::kGiant, PointMazeType::kTeleport};

// The direction from the point to the centre of the expert's next cell, as a unit vector
// (OGBench's noiseless point expert).
gofresh::Vector<float> expert_action(const PointMaze& env, MazeCell goal) {
  const auto [x, y] = env.xy();
  const MazeCell next = env.layout().next_cell(PointMazeLayout::cell_of(x, y), goal);
  const auto [nx, ny] = PointMazeLayout::xy(next);
  const double norm = std::hypot(nx - x, ny - y) + 1e-6;
  gofresh::Vector<float> a(2);
  a << static_cast<float>((nx - x) / norm), static_cast<float>((ny - y) / norm);
  return a;
}

}  // namespace

TEST_CASE("PointMazeLayout: OGBench's sizes, tasks and cell geometry", "[envs][pointmaze]") {
  const std::pair<int, int> sizes[] = {{8, 8}, {9, 12}, {12, 16}, {9, 12}};
  for (std::size_t t = 0; t < 4; ++t) {
    const PointMazeLayout layout(kAll[t]);
    CAPTURE(gofresh::mujoco::point_maze_name(kAll[t]));
    CHECK(std::pair(layout.rows(), layout.cols()) == sizes[t]);
    CHECK(gofresh::mujoco::parse_point_maze(gofresh::mujoco::point_maze_name(kAll[t])) == kAll[t]);
    REQUIRE(layout.tasks().size() == 5);
    for (const auto& task : layout.tasks()) {
      CHECK_FALSE(layout.wall(task.init));
      CHECK_FALSE(layout.wall(task.goal));
      if (kAll[t] != PointMazeType::kTeleport) CHECK(layout.hops(task.init, task.goal) > 0);
    }
    // The border is wall; every free cell's centre maps back to it.
    for (int i = 0; i < layout.rows(); ++i)
      CHECK((layout.wall(i, 0) && layout.wall(i, layout.cols() - 1)));
    for (const MazeCell c : layout.free_cells()) {
      const auto [x, y] = PointMazeLayout::xy(c);
      CHECK(PointMazeLayout::cell_of(x, y) == c);
      CHECK(PointMazeLayout::cell_of(x + 1.9, y - 1.9) == c);
    }
  }
  // x is the column, y the row: cell (1, 2) is centred at (4, 0).
  CHECK(PointMazeLayout::xy({1, 2}) == std::array<double, 2>{4, 0});
  const PointMazeLayout large(PointMazeType::kLarge);
  // Task 1 of large: (1, 1) to (7, 10), the maze's long way round.
  CHECK(large.hops({1, 1}, {7, 10}) == 15);
  CHECK_THROWS_WITH(gofresh::mujoco::parse_point_maze("huge"), Catch::Contains("'huge'"));
}

TEST_CASE("PointMaze: a step moves the point by exactly 0.2 x action away from walls",
          "[envs][pointmaze]") {
  PointMaze env(PointMazeType::kMedium);
  Rng rng(1);
  // Cell (3, 3) of medium is open on all four sides: (3, 2), (3, 4), (2, 3), (4, 3) are free.
  const auto [cx, cy] = PointMazeLayout::xy({3, 3});
  env.set_xy(cx, cy);
  gofresh::Vector<float> a(2);
  a << 0.5f, -0.25f;
  for (int k = 0; k < 3; ++k) {
    const auto [x0, y0] = env.xy();
    const auto r = env.step(a, rng);
    CHECK_FALSE(r.teleported);
    CHECK(env.xy()[0] == Approx(x0 + 0.2 * 0.5).margin(1e-12));
    CHECK(env.xy()[1] == Approx(y0 - 0.2 * 0.25).margin(1e-12));
    CHECK(env.velocity()[0] == Approx(0).margin(1e-12));
  }
  gofresh::Vector<float> bad(2);
  bad << std::nanf(""), 0.f;
  CHECK_THROWS_WITH(env.step(bad, rng), Catch::Contains("non-finite action"));
}

TEST_CASE("PointMaze: no step crosses a wall", "[envs][pointmaze]") {
  for (const PointMazeType type : kAll) {
    PointMaze env(type);
    const PointMazeLayout& layout = env.layout();
    Rng rng(7);
    const auto cells = layout.free_cells();
    for (int episode = 0; episode < 20; ++episode) {
      const auto start = cells[gofresh::uniform_index(rng, cells.size())];
      const auto [sx, sy] = PointMazeLayout::xy(start);
      env.set_xy(sx, sy);
      MazeCell cell = start;
      for (int t = 0; t < 200; ++t) {
        gofresh::Vector<float> a(2);
        // Full-speed pushes, held for a while, so that the point presses into walls.
        a << (t / 25 % 2 == 0 ? 1.f : -1.f) * (episode % 2 == 0 ? 1.f : 0.3f),
            (t / 40 % 2 == 0 ? 1.f : -1.f);
        const bool teleported = env.step(a, rng).teleported;
        const auto [x, y] = env.xy();
        const MazeCell now = PointMazeLayout::cell_of(x, y);
        CAPTURE(gofresh::mujoco::point_maze_name(type), episode, t, x, y);
        REQUIRE_FALSE(layout.wall(now));
        // Without a teleport the point moves at most 0.2 per axis: to its cell or a neighbour.
        if (!teleported) REQUIRE(std::abs(now.i - cell.i) + std::abs(now.j - cell.j) <= 1);
        cell = now;
      }
    }
  }
}

TEST_CASE("PointMaze: the teleport moves the point to an exit after the step",
          "[envs][pointmaze]") {
  PointMaze env(PointMazeType::kTeleport);
  const PointMazeLayout& layout = env.layout();
  Rng rng(3);
  std::set<std::pair<int, int>> exits;
  for (int k = 0; k < 40; ++k) {
    const auto [ix, iy] =
        PointMazeLayout::xy(layout.teleport_in()[static_cast<std::size_t>(k % 2)]);
    env.set_xy(ix + 0.5, iy);
    gofresh::Vector<float> a = gofresh::Vector<float>::Zero(2);
    const auto r = env.step(a, rng);
    REQUIRE(r.teleported);
    CHECK(r.arrived[0] == Approx(ix + 0.5));
    const auto [x, y] = env.xy();
    const MazeCell at = PointMazeLayout::cell_of(x, y);
    bool is_exit = false;
    for (const MazeCell out : layout.teleport_out()) is_exit = is_exit || out == at;
    CHECK(is_exit);
    exits.insert({at.i, at.j});
  }
  CHECK(exits.size() == 3);  // every exit is drawn
  // The environment returns the observation of before the teleport, as OGBench does.
  PointMazeGoalEnv goal_env(PointMazeType::kTeleport, 1);
  goal_env.reset(rng, 0);
  CHECK(goal_env.goal_group() == "1");
}

TEST_CASE("PointMazeGoalEnv: OGBench's tasks and noise", "[envs][pointmaze]") {
  PointMazeGoalEnv env(PointMazeType::kGiant);
  CHECK(env.num_goals() == 250);
  CHECK(env.max_steps() == 1000);
  Rng rng(5);
  const PointMazeLayout& layout = env.maze().layout();
  for (gofresh::Index g = 0; g < env.num_goals(); g += 7) {
    env.reset(rng, g);
    const auto& task = layout.tasks()[static_cast<std::size_t>(g % 5)];
    CHECK(env.goal_group() == gofresh::cat(g % 5 + 1));
    const auto [gx, gy] = PointMazeLayout::xy(task.goal);
    CHECK(std::abs(env.goal_xy()[0] - gx) <= 1.0);
    CHECK(std::abs(env.goal_xy()[1] - gy) <= 1.0);
    const auto [ix, iy] = PointMazeLayout::xy(task.init);
    CHECK(std::abs(static_cast<double>(env.observation()(0)) - ix) <= 1.0);
    CHECK(std::abs(static_cast<double>(env.observation()(1)) - iy) <= 1.0);
    CHECK_FALSE(env.success());
  }
  CHECK_THROWS_AS(env.reset(rng, 250), std::out_of_range);
  static_assert(gofresh::GoalsInOrder<PointMazeGoalEnv>);
  // Same generator state, same episode.
  Rng a(9), b(9);
  PointMazeGoalEnv e1(PointMazeType::kMedium), e2(PointMazeType::kMedium);
  e1.reset(a, 3);
  e2.reset(b, 3);
  CHECK(e1.goal_observation() == e2.goal_observation());
  CHECK(e1.observation() == e2.observation());
}

TEST_CASE("PointMaze: the noiseless expert reaches every task's goal", "[envs][pointmaze]") {
  for (const PointMazeType type :
       {PointMazeType::kMedium, PointMazeType::kLarge, PointMazeType::kGiant}) {
    PointMaze env(type);
    Rng rng(0);
    for (const auto& task : env.layout().tasks()) {
      const auto [sx, sy] = PointMazeLayout::xy(task.init);
      env.set_xy(sx, sy);
      const auto [gx, gy] = PointMazeLayout::xy(task.goal);
      int t = 0;
      for (; t < 1000; ++t) {
        env.step(expert_action(env, task.goal), rng);
        if (std::hypot(env.xy()[0] - gx, env.xy()[1] - gy) <= 1.0) break;
      }
      CAPTURE(gofresh::mujoco::point_maze_name(type), task.init.i, task.init.j);
      // 20 steps a cell at full speed, and a little for the corners.
      CHECK(t < 1000);
      CHECK(t <= 25 * env.layout().hops(task.init, task.goal));
    }
  }
}

TEST_CASE("generate_point_maze_dataset: OGBench's navigate, stitch and random data",
          "[envs][pointmaze]") {
  using gofresh::mujoco::PointMazeData;
  const PointMazeLayout medium(PointMazeType::kMedium);
  gofresh::mujoco::PointMazeDatasetConfig config{.maze = PointMazeType::kMedium,
                                                 .kind = PointMazeData::kNavigate,
                                                 .episodes = 6,
                                                 .length = 300,
                                                 .noise = 0.5,
                                                 .seed = 4};
  const auto data = gofresh::mujoco::generate_point_maze_dataset(config);
  REQUIRE(data.num_episodes() == 6);
  REQUIRE(data.num_transitions() == 6 * 300);
  REQUIRE(data.sim_dim() == 4);
  CHECK(data.actions().cwiseAbs().maxCoeff() <= 1.f);
  for (gofresh::Index s = 0; s < data.num_states(); ++s) {
    const auto o = data.observations().col(s);
    CHECK_FALSE(medium.wall(PointMazeLayout::cell_of(o(0), o(1))));
    // Without teleports the simulator's qpos is the observation.
    CHECK(data.sim_state(s).head(2) == o);
  }
  // Same seed, same data, on any number of threads.
  gofresh::set_num_threads(1);
  const auto again = gofresh::mujoco::generate_point_maze_dataset(config);
  gofresh::set_num_threads(2);
  CHECK(again.observations() == data.observations());
  CHECK(again.actions() == data.actions());

  // Noiseless stitch data end 4 cells from where they start.
  config.kind = PointMazeData::kStitch;
  config.noise = 0;
  config.length = 200;
  const auto stitch = gofresh::mujoco::generate_point_maze_dataset(config);
  for (gofresh::Index e = 0; e < stitch.num_episodes(); ++e) {
    const auto obs = stitch.episode_observations(e);
    const MazeCell first = PointMazeLayout::cell_of(obs(0, 0), obs(1, 0));
    const MazeCell last = PointMazeLayout::cell_of(obs(0, obs.cols() - 1), obs(1, obs.cols() - 1));
    CHECK(medium.hops(first, last) == 4);
  }
  // Random actions spread over [-1, 1].
  config.kind = PointMazeData::kRandom;
  const auto random = gofresh::mujoco::generate_point_maze_dataset(config);
  CHECK(random.actions().minCoeff() < -0.9f);
  CHECK(random.actions().maxCoeff() > 0.9f);
  CHECK_THROWS_WITH(gofresh::mujoco::parse_point_maze_data("explore"),
                    Catch::Contains("'explore'"));
}

TEST_CASE("PointMaze data round-trip through OGBench's layout", "[envs][pointmaze][io]") {
  const gofresh::test::TempDir dir;
  const auto data = gofresh::mujoco::generate_point_maze_dataset(
      {.maze = PointMazeType::kTeleport, .episodes = 3, .length = 50, .seed = 1});
  gofresh::io::save_ogbench(data, dir / "pointmaze-teleport-navigate-v0.npz", {.qpos_dim = 2});
  const auto npz = gofresh::io::read_npz(dir / "pointmaze-teleport-navigate-v0.npz");
  CHECK(npz.at("qpos", {3 * 51, 2}).shape[1] == 2);
  CHECK(npz.at("qvel", {3 * 51, 2}).shape[1] == 2);
  const auto back = gofresh::io::load_ogbench(dir / "pointmaze-teleport-navigate-v0.npz");
  CHECK(back.num_episodes() == 3);
  CHECK(back.observations() == data.observations());
  CHECK(back.actions() == data.actions());
  CHECK(back.sim_states() == data.sim_states());
}

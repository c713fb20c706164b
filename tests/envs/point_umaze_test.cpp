#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>

#include <cmath>
#include <numbers>

using gofresh::envs::Point2;
using gofresh::envs::PointUMaze;
using gofresh::envs::Pose2;
using gofresh::envs::UMaze;

namespace {

// Inside a wall cell grown by the collision radius (the region the centre must never enter),
// or outside the free space.
bool inside_grown_wall(double x, double y) {
  if (x < -2.0 + 0.4 - 1e-9 || x > 26.0 - 0.4 + 1e-9 || y < -26.0 + 0.4 - 1e-9 ||
      y > 2.0 - 0.4 + 1e-9)
    return true;
  for (int i = 0; i < UMaze::kRows; ++i)
    for (int j = 0; j < UMaze::kCols; ++j) {
      if (!UMaze::is_wall_cell(i, j)) continue;
      const Point2 c = UMaze::cell_centre(i, j);
      if (std::abs(x - c.x) < 2.4 - 1e-9 && std::abs(y - c.y) < 2.4 - 1e-9) return true;
    }
  return false;
}

}  // namespace

TEST_CASE("UMaze: rooms, validity and geometry", "[envs][umaze]") {
  CHECK(UMaze::room_of(0, 0) == 1);
  CHECK(UMaze::room_of(5, -20) == 2);
  CHECK(UMaze::room_of(20, -20) == 3);
  CHECK(UMaze::room_of(20, -5) == 4);
  CHECK(UMaze::room_of(12.5, -12.5) == 3);  // boundaries: x >= 12.5, y <= -12.5
  CHECK(UMaze::is_valid(0, 0));
  CHECK(UMaze::is_valid(4, -12));    // the 1-2 door
  CHECK(!UMaze::is_valid(12, -4));   // the wall between rooms 1 and 4
  CHECK(!UMaze::is_valid(-1.7, 0));  // outside (-1.6, 25.6)
  CHECK(!UMaze::is_valid(8, -12));   // next to the door, in the wall
  CHECK(UMaze::is_wall_cell(6, 4));  // the U's wall cell that the 4Rooms maze leaves open
  gofresh::Rng rng(1);
  for (int k = 0; k < 2000; ++k) {
    const Point2 p = UMaze::sample_valid_point(rng);
    REQUIRE(UMaze::is_valid(p.x, p.y));
  }
}

TEST_CASE("UMaze: oracle distance on hand-checked points", "[envs][umaze]") {
  // Same and consecutive rooms: Euclidean (through walls too).
  CHECK(UMaze::oracle_distance({0, 0}, {3, -4}) == Approx(5.0));
  CHECK(UMaze::oracle_distance({0, 0}, {5, -20}) == Approx(std::hypot(5.0, 20.0)));
  // Room 1 -> room 4 goes round the U: (0, 0) -> c1, c1 -> c2, c2 -> c3, then c3 -> (20, -5).
  CHECK(UMaze::oracle_distance({0, 0}, {20, -5}) == Approx(std::hypot(5.0, 10.0) + 10 + 15 + 15));
  // Room 1 -> room 3: to c1 (5, -10), c1 -> c2 = 10, then c2 -> (20, -20) = 15.
  CHECK(UMaze::oracle_distance({5, 0}, {20, -20}) == Approx(10.0 + 10.0 + 15.0));
  // Room 1 -> room 4 through rooms 2 and 3: from c1, legs 10 + 15 + |c3 - p|.
  CHECK(UMaze::oracle_distance({5, -10}, {20, -10}) == Approx(10.0 + 15.0 + 10.0));
  // Symmetric.
  CHECK(UMaze::oracle_distance({20, -10}, {5, -10}) == Approx(35.0));
}

TEST_CASE("PointUMaze: kinematics turn first, then move along the new heading", "[envs][umaze]") {
  PointUMaze env;
  env.reset_to({0, 0, 0});
  env.step(1.0, 1.0);  // turn by 0.25 rad, then move 1 along it
  CHECK(env.pose().ori == Approx(0.25));
  CHECK(env.pose().x == Approx(std::cos(0.25)));
  CHECK(env.pose().y == Approx(std::sin(0.25)));
  CHECK(env.time() == 1);
  const auto obs = env.observation<double>();
  CHECK(obs.size() == 7);
  CHECK(obs(6) == Approx(0.001));
  CHECK(obs.segment(3, 3).isZero());
  // Orientation wraps into [-pi, pi].
  env.reset_to({0, 0, std::numbers::pi - 0.1});
  env.step(0.0, 1.0);
  CHECK(env.pose().ori == Approx(std::numbers::pi - 0.1 + 0.25 - 2 * std::numbers::pi));
  CHECK_THROWS_AS(env.step(std::nan(""), 0.0), std::invalid_argument);
}

TEST_CASE("PointUMaze: a move into a wall reflects with restitution 0.8", "[envs][umaze]") {
  // The outer wall at row 8 has its grown face at y = 2 - 0.4 = 1.6 (cell (8, 1) centre y = 4).
  PointUMaze env;
  env.reset_to({0, 1.0, std::numbers::pi / 2});
  env.step(1.0, 0.0);  // would reach y = 2.0; crosses y = 1.6 at 0.6 of the way
  CHECK(env.pose().x == Approx(0.0).margin(1e-12));
  // Reflected target y' = 1.6 - 0.4 = 1.2; new = p + 0.8 (y' - p) = 1.6 - 0.32.
  CHECK(env.pose().y == Approx(1.28));
  // A move whose bounce would also cross a wall stays put: into the corner at (-1.6, 1.6).
  env.reset_to({-1.4, 1.4, 3 * std::numbers::pi / 4});
  env.step(3.0, 0.0);
  CHECK(env.pose().x == Approx(-1.4));
  CHECK(env.pose().y == Approx(1.4));
}

TEST_CASE("PointUMaze: the point never enters a wall (property test)", "[envs][umaze]") {
  gofresh::Rng rng(7);
  PointUMaze env;
  for (int episode = 0; episode < 300; ++episode) {
    const Point2 p = UMaze::sample_valid_point(rng);
    env.reset_to({p.x, p.y, gofresh::uniform(rng, -std::numbers::pi, std::numbers::pi)});
    for (int t = 0; t < 200; ++t) {
      // Mostly forward, biased moves so that walls and corners are hit often.
      env.step(gofresh::uniform(rng, -1.0, 1.0), gofresh::uniform(rng, -1.0, 1.0));
      const auto& q = env.pose();
      INFO("episode " << episode << " step " << t << " at (" << q.x << ", " << q.y << ")");
      REQUIRE(!inside_grown_wall(q.x, q.y));
    }
  }
}

TEST_CASE("UMaze: it is a U — room 4 is reached from room 1 only through rooms 2 and 3",
          "[envs][umaze]") {
  const UMaze maze;
  // No straight move from room 1 into room 4 gets through the dividing wall.
  gofresh::Rng rng(3);
  for (int k = 0; k < 2000; ++k) {
    const Point2 a{gofresh::uniform(rng, -1.5, 9.5), gofresh::uniform(rng, -9.5, 1.5)};
    const Point2 b{gofresh::uniform(rng, 14.5, 25.5), gofresh::uniform(rng, -9.5, 1.5)};
    REQUIRE(maze.detect(a, b).has_value());
  }
  // Breadth-first search over free cells: the cell path from the start room to room 4 visits
  // rooms 1, 2, 3, 4 in that order.
  std::array<std::array<int, 9>, 9> prev{};
  for (auto& row : prev) row.fill(-1);
  std::vector<std::pair<int, int>> queue{{7, 1}};
  prev[7][1] = 7 * 9 + 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto [i, j] = queue[q];
    const int di[] = {1, -1, 0, 0};
    const int dj[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int ni = i + di[k], nj = j + dj[k];
      if (UMaze::is_wall_cell(ni, nj) ||
          prev[static_cast<std::size_t>(ni)][static_cast<std::size_t>(nj)] != -1)
        continue;
      prev[static_cast<std::size_t>(ni)][static_cast<std::size_t>(nj)] = i * 9 + j;
      queue.emplace_back(ni, nj);
    }
  }
  std::vector<int> rooms;
  int cell = 7 * 9 + 7;  // a room-4 cell
  while (true) {
    const Point2 c = UMaze::cell_centre(cell / 9, cell % 9);
    const int r = UMaze::room_of(c.x, c.y);
    if (rooms.empty() || rooms.back() != r) rooms.push_back(r);
    const int p = prev[static_cast<std::size_t>(cell / 9)][static_cast<std::size_t>(cell % 9)];
    if (p == cell) break;
    cell = p;
  }
  CHECK(rooms == std::vector<int>{4, 3, 2, 1});
}

TEST_CASE("UMaze: evaluation goals are valid, cover all rooms and are seeded", "[envs][umaze]") {
  gofresh::Rng a(5);
  gofresh::Rng b(5);
  const auto goals = UMaze::make_eval_goals(500, a);
  const auto again = UMaze::make_eval_goals(500, b);
  REQUIRE(goals.size() == 500);
  std::array<int, 5> per_room{};
  for (std::size_t k = 0; k < goals.size(); ++k) {
    const auto& g = goals[k];
    REQUIRE(UMaze::is_valid(g.pose.x, g.pose.y));
    REQUIRE(g.room == UMaze::room_of(g.pose.x, g.pose.y));
    REQUIRE(g.pose.x == again[k].pose.x);
    ++per_room[static_cast<std::size_t>(g.room)];
  }
  for (int r = 1; r <= 4; ++r) CHECK(per_room[static_cast<std::size_t>(r)] > 80);
}

TEST_CASE("generate_umaze_dataset: seeded, thread-count independent, valid", "[envs][umaze]") {
  const gofresh::envs::UMazeDatasetConfig config{.episodes = 40, .length = 30, .seed = 11};
  gofresh::set_num_threads(1);
  const auto one = gofresh::envs::generate_umaze_dataset(config);
  gofresh::set_num_threads(2);
  gofresh::Index calls = 0;
  const auto two =
      gofresh::envs::generate_umaze_dataset(config, [&](gofresh::Index done, gofresh::Index total) {
        ++calls;
        CHECK(done <= total);
      });
  CHECK(calls >= 1);
  CHECK(one.observations() == two.observations());
  CHECK(one.actions() == two.actions());
  CHECK(one.num_episodes() == 40);
  CHECK(one.common_episode_length() == 30);
  CHECK(one.actions().cwiseAbs().maxCoeff() <= 1.f);
  for (gofresh::Index s = 0; s < one.num_states(); ++s)
    REQUIRE(!inside_grown_wall(one.observation(s)(0), one.observation(s)(1)));
  const auto other =
      gofresh::envs::generate_umaze_dataset({.episodes = 40, .length = 30, .seed = 12});
  CHECK(other.observations() != one.observations());
}

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <gofresh/rl/goal_gain.hpp>

using Catch::Matchers::Contains;
using gofresh::GoalGainConfig;
using gofresh::Matrix;

namespace {

// A policy that stops 1.1 short of its goal, as a GO-FRESH policy does where its reward is
// flat: it closes half the gap to 1.1 short of the goal each step, at most 1.
Matrix<float> stops_short(const Matrix<float>& obs, const Matrix<float>& goals) {
  Matrix<float> a = Matrix<float>::Zero(2, obs.cols());
  for (Eigen::Index k = 0; k < obs.cols(); ++k) {
    // Scalars, not a 2-vector: GCC 12 warns of out-of-bounds packet loads on one.
    const float dx = goals(0, k) - obs(0, k), dy = goals(1, k) - obs(1, k);
    const float n = std::hypot(dx, dy);
    if (n <= 1.1f) continue;
    const float step = std::min(1.f, 0.5f * (n - 1.1f)) / n;
    a(0, k) = dx * step;
    a(1, k) = dy * step;
  }
  return a;
}

}  // namespace

TEST_CASE("apply_goal_gain: moves near goals along the offset, and nothing else",
          "[rl][goal_gain]") {
  Matrix<float> obs(3, 3), goals(3, 3);
  obs << 0, 0, 0,  //
      0, 0, 0,     //
      7, 7, 7;
  goals << 1, 5, 0.5f,  //
      1, 0, 0,          //
      9, 9, 9;
  const GoalGainConfig c{.gain = 2.0, .radius = 3.0, .dims = 2};
  const Matrix<float> g = gofresh::apply_goal_gain(c, obs, goals);
  CHECK(g(0, 0) == 2.f);  // within the radius: twice as far, the same direction
  CHECK(g(1, 0) == 2.f);
  CHECK(g(0, 1) == 5.f);  // beyond the radius: as given
  CHECK(g(0, 2) == 1.f);
  CHECK(g.row(2) == goals.row(2));  // entries past `dims` are left alone
  // The defaults, a gain of 1, or no dims leave every goal as it is.
  for (const GoalGainConfig off :
       {GoalGainConfig{}, GoalGainConfig{.gain = 1.0, .radius = 3.0, .dims = 2},
        GoalGainConfig{.gain = 2.0, .radius = 3.0, .dims = 0}}) {
    CHECK(!off.active());
    CHECK(gofresh::apply_goal_gain(off, obs, goals) == goals);
  }
  CHECK_THROWS_WITH(gofresh::apply_goal_gain({.gain = 2.0, .radius = 1.0, .dims = 4}, obs, goals),
                    Contains("for a gain over 4 entries"));
}

TEST_CASE("GoalGainPolicy: a policy that stops short of the goal ends inside the radius",
          "[rl][goal_gain]") {
  auto run = [](const GoalGainConfig& c) {
    gofresh::GoalGainPolicy policy(c, stops_short);
    Matrix<float> obs = Matrix<float>::Zero(2, 1), goal(2, 1);
    goal << 6, 8;  // 10 away
    for (int t = 0; t < 40; ++t) obs += policy(obs, goal);
    return std::hypot(goal(0, 0) - obs(0, 0), goal(1, 0) - obs(1, 0));
  };
  CHECK(run({}) == Approx(1.1f).margin(1e-4));  // alone: 1.1 short, outside a radius of 1
  CHECK(run({.gain = 2.0, .radius = 3.0, .dims = 2}) == Approx(0.55f).margin(1e-3));
  CHECK(run({.gain = 3.0, .radius = 3.0, .dims = 2}) < 0.4f);
}

TEST_CASE("GoalGainConfig: names the bad field", "[rl][goal_gain]") {
  CHECK_THROWS_WITH((GoalGainConfig{.gain = 0.0}.validate()), Contains("gain must be"));
  CHECK_THROWS_WITH((GoalGainConfig{.gain = std::nan("")}.validate()), Contains("gain must be"));
  CHECK_THROWS_WITH((GoalGainConfig{.radius = -1.0}.validate()), Contains("radius must be"));
  CHECK_THROWS_WITH((GoalGainConfig{.dims = -1}.validate()), Contains("dims must be"));
  CHECK_THROWS_WITH(gofresh::GoalGainPolicy(GoalGainConfig{.gain = -2.0}, stops_short),
                    Contains("gain must be"));
}

/// @file
/// The U-maze as a goal-conditioned evaluation environment, and its goal files.
#pragma once

#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/envs/point_umaze.hpp"
#include "gofresh/io/csv.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh::envs {

/// The point-mass U-maze toward goals of a fixed set (as go_fresh/eval.py of the authors'
/// facebookresearch/go-fresh evaluates): episodes start at (0, 0, 0) plus reset noise, last
/// `max_steps` policy steps (100), and succeed when the room-aware oracle distance to the goal is
/// below 1. Goals are grouped by room ("1" .. "4"). The goal observation is the goal pose's
/// observation at step 0 with zero velocities.
class UMazeGoalEnv {
 public:
  static constexpr Index kMaxSteps = 100;

  /// @throws std::invalid_argument for an empty goal set or a non-positive episode length.
  explicit UMazeGoalEnv(std::vector<MazeGoal> goals, Index max_steps = kMaxSteps,
                        double success_threshold = UMaze::kSuccessThreshold)
      : goals_(std::make_shared<const std::vector<MazeGoal>>(std::move(goals))),
        max_steps_(max_steps),
        threshold_(success_threshold) {
    GOFRESH_EXPECTS(!goals_->empty(), "UMazeGoalEnv: the goal set is empty");
    GOFRESH_EXPECTS(max_steps >= 1, cat("UMazeGoalEnv: max_steps must be >= 1, got ", max_steps));
  }

  [[nodiscard]] Index num_goals() const noexcept { return static_cast<Index>(goals_->size()); }
  [[nodiscard]] Index max_steps() const noexcept { return max_steps_; }
  [[nodiscard]] static constexpr Index obs_dim() noexcept { return PointUMaze::kObsDim; }
  [[nodiscard]] static constexpr Index act_dim() noexcept { return PointUMaze::kActDim; }
  [[nodiscard]] const std::vector<MazeGoal>& goals() const noexcept { return *goals_; }

  /// Starts an episode toward goal `goal`.
  /// @throws std::out_of_range for a goal index outside the set.
  void reset(Rng& rng, Index goal) {
    goal_ = &goals_->at(static_cast<std::size_t>(goal));
    env_.reset(rng);
  }

  /// One policy step.
  void step(const Vector<float>& action) { env_.step(action); }

  [[nodiscard]] Vector<float> observation() const { return env_.observation<float>(); }
  [[nodiscard]] Vector<float> goal_observation() const {
    return PointUMaze::observation_of<float>(goal_->pose);
  }
  [[nodiscard]] double distance() const {
    const Pose2& p = env_.pose();
    return UMaze::oracle_distance({p.x, p.y}, {goal_->pose.x, goal_->pose.y});
  }
  [[nodiscard]] bool success() const { return distance() < threshold_; }
  [[nodiscard]] std::string goal_group() const { return std::to_string(goal_->room); }
  [[nodiscard]] const PointUMaze& maze_env() const noexcept { return env_; }

 private:
  std::shared_ptr<const std::vector<MazeGoal>> goals_;
  Index max_steps_;
  double threshold_;
  PointUMaze env_;
  const MazeGoal* goal_ = nullptr;
};

static_assert(GoalEnvironment<UMazeGoalEnv>);

/// Reads maze goals from CSV rows with a header and columns `x`, `y` and optionally `ori`
/// (radians, 0 when absent); other columns are ignored. Each goal's room follows from its
/// position. `rows`, when known, sizes the result.
/// @throws IoError naming the file, line and column of a missing or bad value, or a goal
/// outside the maze's free space.
[[nodiscard]] inline std::vector<MazeGoal> read_umaze_goals(io::CsvReader csv, Index rows = 0) {
  const std::string& path = csv.source();
  const Index cx = csv.column("x");
  const Index cy = csv.column("y");
  const Index co = csv.find_column("ori");
  auto goals = io::CsvReader::vector_with_room<MazeGoal>(rows, path, "goals");
  while (csv.next()) {
    const double x = csv.number(cx);
    const double y = csv.number(cy);
    const double ori = co >= 0 ? csv.number(co) : 0.0;
    if (!UMaze::is_valid(x, y))
      throw IoError(cat(path, ":", csv.line(), ": goal at (", x, ", ", y,
                        ") is not a valid position in the maze"));
    goals.push_back({{x, y, ori}, UMaze::room_of(x, y)});
  }
  if (goals.empty()) throw IoError(cat(path, ": no goals"));
  return goals;
}

/// Reads maze goals from a CSV file (see the overload above).
/// @throws IoError naming the file, line and column of a missing or bad value, or a goal
/// outside the maze's free space.
[[nodiscard]] inline std::vector<MazeGoal> read_umaze_goals(const std::filesystem::path& path) {
  // Counted first, so that the goals take their own size and no more (a growing vector peaks
  // at one and a half times it).
  return read_umaze_goals(io::CsvReader::open(path), io::CsvReader::count_rows(path));
}

}  // namespace gofresh::envs

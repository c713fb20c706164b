/// @file
/// OGBench's PointMaze (Park et al., "OGBench: Benchmarking Offline Goal-Conditioned RL", ICLR
/// 2025; ogbench/locomaze/maze.py, point.py and assets/point.xml of seohongpark/ogbench): a
/// point mass of radius 0.7 on two slide joints, moved by setting its position, in mazes of
/// 4-unit cells.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/collect.hpp"
#include "gofresh/envs/mujoco/handles.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh::mujoco {

/// The PointMaze layouts of OGBench (`maze_type`).
enum class PointMazeType { kMedium, kLarge, kGiant, kTeleport };

/// The layout's name as OGBench spells it ("medium", "large", "giant", "teleport").
[[nodiscard]] inline std::string_view point_maze_name(PointMazeType type) noexcept {
  switch (type) {
    case PointMazeType::kMedium:
      return "medium";
    case PointMazeType::kLarge:
      return "large";
    case PointMazeType::kGiant:
      return "giant";
    case PointMazeType::kTeleport:
      return "teleport";
  }
  return "medium";
}

/// The layout of a name.
/// @throws std::invalid_argument naming the value and the choices.
[[nodiscard]] inline PointMazeType parse_point_maze(std::string_view name) {
  for (auto t : {PointMazeType::kMedium, PointMazeType::kLarge, PointMazeType::kGiant,
                 PointMazeType::kTeleport})
    if (point_maze_name(t) == name) return t;
  throw std::invalid_argument(
      cat("'", name, "' is not a PointMaze layout (medium, large, giant or teleport)"));
}

/// A maze cell: row i, column j (OGBench's ij).
struct MazeCell {
  int i = 0;
  int j = 0;
  friend bool operator==(const MazeCell&, const MazeCell&) = default;
};

/// An evaluation task: start and goal cells (OGBench's `init_ij`, `goal_ij`).
struct PointMazeTask {
  MazeCell init;
  MazeCell goal;
};

/// A layout: its walls, evaluation tasks and teleports, and the geometry that maps cells to
/// positions. Cell (i, j) is centred at x = 4j - 4, y = 4i - 4, so x is the column and y the
/// row.
class PointMazeLayout {
 public:
  static constexpr double kUnit = 4.0;        ///< cell size (`maze_unit`)
  static constexpr double kOffset = 4.0;      ///< `_offset_x`, `_offset_y`
  static constexpr double kWallHeight = 0.5;  ///< in cells (`maze_height`)
  static constexpr double kNoise = 1.0;  ///< start and goal noise, uniform in +-kNoise per axis
  static constexpr double kTeleportRadius = 1.0;

  explicit PointMazeLayout(PointMazeType type) : type_(type) {
    switch (type) {
      case PointMazeType::kMedium:
        map_ = {"########", "#  ##  #", "#  #   #", "##   ###",
                "#  #   #", "# #  # #", "#   #  #", "########"};
        tasks_ = {{{1, 1}, {6, 6}},
                  {{6, 1}, {1, 6}},
                  {{5, 3}, {4, 2}},
                  {{6, 5}, {6, 1}},
                  {{2, 6}, {1, 1}}};
        break;
      case PointMazeType::kLarge:
        map_ = {"############", "#    #     #", "# ## # # # #", "#      #   #", "# #### ### #",
                "#  # #     #", "## # # # ###", "#  #   #   #", "############"};
        tasks_ = {{{1, 1}, {7, 10}},
                  {{5, 4}, {7, 1}},
                  {{7, 4}, {1, 10}},
                  {{3, 8}, {5, 4}},
                  {{1, 1}, {5, 4}}};
        break;
      case PointMazeType::kGiant:
        map_ = {"################", "# #      ##    #", "# # ## # #  ## #", "#   #  #   #   #",
                "# ### ###### # #", "#   #   #    # #", "### # #  # # ###", "#   #  #   #   #",
                "# # # ###### # #", "# ###   #   ## #", "#     #   #    #", "################"};
        tasks_ = {{{1, 1}, {10, 14}},
                  {{1, 14}, {10, 1}},
                  {{8, 14}, {1, 1}},
                  {{8, 3}, {5, 12}},
                  {{5, 9}, {3, 8}}};
        break;
      case PointMazeType::kTeleport:
        map_ = {"############", "#     # #  #", "## #   #  ##", "## ###     #", "#    # # # #",
                "# ## # # # #", "# ## # # # #", "#    #   # #", "############"};
        tasks_ = {{{1, 10}, {7, 1}},
                  {{1, 1}, {7, 10}},
                  {{5, 6}, {7, 10}},
                  {{7, 1}, {7, 10}},
                  {{5, 6}, {7, 1}}};
        teleport_in_ = {{4, 6}, {5, 1}};
        teleport_out_ = {{1, 7}, {6, 1}, {6, 10}};
        break;
    }
    // Every pair's hops, once: the expert, the oracle and the metrics ask for them at every
    // step.
    const std::size_t n = static_cast<std::size_t>(rows() * cols());
    hops_.assign(n * n, -1);
    for (const MazeCell c : free_cells()) {
      const std::vector<int> row = breadth_first(c);
      std::copy(row.begin(), row.end(), hops_.begin() + static_cast<std::ptrdiff_t>(index(c) * n));
    }
  }

  /// The layout of a type, made once and shared.
  [[nodiscard]] static const std::shared_ptr<const PointMazeLayout>& shared(PointMazeType type) {
    static const std::array<std::shared_ptr<const PointMazeLayout>, 4> layouts = [] {
      std::array<std::shared_ptr<const PointMazeLayout>, 4> l;
      for (std::size_t t = 0; t < 4; ++t)
        l[t] = std::make_shared<const PointMazeLayout>(static_cast<PointMazeType>(t));
      return l;
    }();
    return layouts[static_cast<std::size_t>(type)];
  }

  [[nodiscard]] PointMazeType type() const noexcept { return type_; }
  [[nodiscard]] int rows() const noexcept { return static_cast<int>(map_.size()); }
  [[nodiscard]] int cols() const noexcept { return static_cast<int>(map_.front().size()); }
  /// Whether (i, j) is a wall; cells outside the map are walls.
  [[nodiscard]] bool wall(int i, int j) const noexcept {
    return i < 0 || j < 0 || i >= rows() || j >= cols() ||
           map_[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] == '#';
  }
  [[nodiscard]] bool wall(MazeCell c) const noexcept { return wall(c.i, c.j); }
  [[nodiscard]] const std::vector<PointMazeTask>& tasks() const noexcept { return tasks_; }
  /// Teleport entrances and exits (the teleport layout only).
  [[nodiscard]] const std::vector<MazeCell>& teleport_in() const noexcept { return teleport_in_; }
  [[nodiscard]] const std::vector<MazeCell>& teleport_out() const noexcept { return teleport_out_; }

  /// The centre of a cell (`ij_to_xy`).
  [[nodiscard]] static std::array<double, 2> xy(MazeCell c) noexcept {
    return {c.j * kUnit - kOffset, c.i * kUnit - kOffset};
  }
  /// The cell of a position (`xy_to_ij`, truncating as Python's int()).
  [[nodiscard]] static MazeCell cell_of(double x, double y) noexcept {
    return {static_cast<int>((y + kOffset + 0.5 * kUnit) / kUnit),
            static_cast<int>((x + kOffset + 0.5 * kUnit) / kUnit)};
  }

  /// Every free cell, row by row (the data generator's `all_cells`).
  [[nodiscard]] std::vector<MazeCell> free_cells() const {
    std::vector<MazeCell> out;
    for (int i = 0; i < rows(); ++i)
      for (int j = 0; j < cols(); ++j)
        if (!wall(i, j)) out.push_back({i, j});
    return out;
  }
  /// The free cells that are not straight hallway cells (the navigate dataset's goal cells,
  /// `vertex_cells`).
  [[nodiscard]] std::vector<MazeCell> vertex_cells() const {
    std::vector<MazeCell> out;
    for (const MazeCell c : free_cells()) {
      const bool vertical =
          !wall(c.i - 1, c.j) && !wall(c.i + 1, c.j) && wall(c.i, c.j - 1) && wall(c.i, c.j + 1);
      const bool horizontal =
          !wall(c.i, c.j - 1) && !wall(c.i, c.j + 1) && wall(c.i - 1, c.j) && wall(c.i + 1, c.j);
      if (!vertical && !horizontal) out.push_back(c);
    }
    return out;
  }

  /// Breadth-first hops from `from` to every cell over free 4-neighbours, row-major; -1 for walls
  /// and cells it cannot reach.
  [[nodiscard]] std::vector<int> hops_from(MazeCell from) const {
    if (wall(from)) return std::vector<int>(static_cast<std::size_t>(rows() * cols()), -1);
    const auto row = hops_.begin() + static_cast<std::ptrdiff_t>(index(from) * cells());
    return {row, row + static_cast<std::ptrdiff_t>(cells())};
  }

  /// The hops between two cells along free cells; -1 when either is a wall or they are not
  /// connected (teleports are not paths).
  [[nodiscard]] int hops(MazeCell a, MazeCell b) const {
    if (wall(a) || wall(b)) return -1;
    return hops_[index(a) * cells() + index(b)];
  }

  /// The expert's next cell toward `goal` (`get_oracle_subgoal`): of the free 4-neighbours of
  /// `from`, in the order up, left, down, right, the first with the fewest hops to the goal,
  /// if fewer than from's own; else `from` itself.
  [[nodiscard]] MazeCell next_cell(MazeCell from, MazeCell goal) const {
    // A wall's -1 is OGBench's BFS map value too.
    auto value = [&](MazeCell c) { return hops(goal, c); };
    MazeCell best = from;
    for (const auto& [di, dj] : kSteps) {
      const MazeCell n{from.i + di, from.j + dj};
      if (!wall(n) && value(n) < value(best)) best = n;
    }
    return best;
  }

  /// The maze's MJCF: point.xml's point mass (a sphere of radius 0.7, density 100, on slide
  /// joints x and y; time step 0.02 s, RK4), a floor sized to the maze, and a box of 4 x 4 x 2
  /// for each wall cell at (4j - 4, 4i - 4, 1). The target and teleport discs of OGBench's
  /// model collide with nothing and are left out.
  [[nodiscard]] std::string mjcf() const {
    std::string xml =
        "<mujoco model=\"gofresh_pointmaze\">\n"
        "  <compiler inertiafromgeom=\"true\" angle=\"degree\" coordinate=\"local\"/>\n"
        "  <option timestep=\"0.02\" integrator=\"RK4\"/>\n"
        "  <default>\n"
        "    <joint limited=\"false\" armature=\"0\" damping=\"0\"/>\n"
        "    <geom condim=\"3\" conaffinity=\"0\" margin=\"0\" friction=\"1 0.5 0.5\" "
        "density=\"100\"/>\n"
        "  </default>\n"
        "  <worldbody>\n";
    char line[256];
    std::snprintf(line, sizeof line,
                  "    <geom name=\"floor\" type=\"plane\" pos=\"%g %g 0\" size=\"%g %g 0.2\" "
                  "conaffinity=\"1\" condim=\"3\"/>\n",
                  2.0 * (cols() - 3), 2.0 * (rows() - 3), 2.0 * cols(), 2.0 * rows());
    xml += line;
    xml +=
        "    <body name=\"torso\" pos=\"0 0 0\">\n"
        "      <geom name=\"pointbody\" type=\"sphere\" size=\"0.7\" pos=\"0 0 0.7\"/>\n"
        "      <joint name=\"ballx\" type=\"slide\" axis=\"1 0 0\" pos=\"0 0 0\"/>\n"
        "      <joint name=\"bally\" type=\"slide\" axis=\"0 1 0\" pos=\"0 0 0\"/>\n"
        "    </body>\n";
    const double half = kUnit / 2, z = kWallHeight / 2 * kUnit;
    for (int i = 0; i < rows(); ++i)
      for (int j = 0; j < cols(); ++j) {
        if (!wall(i, j)) continue;
        const auto [x, y] = xy({i, j});
        std::snprintf(line, sizeof line,
                      "    <geom name=\"block_%d_%d\" type=\"box\" pos=\"%g %g %g\" "
                      "size=\"%g %g %g\" contype=\"1\" conaffinity=\"1\"/>\n",
                      i, j, x, y, z, half, half, z);
        xml += line;
      }
    xml +=
        "  </worldbody>\n"
        "  <actuator>\n"
        "    <motor joint=\"ballx\" ctrlrange=\"-1 1\" ctrllimited=\"true\"/>\n"
        "    <motor joint=\"bally\" ctrlrange=\"-1 1\" ctrllimited=\"true\"/>\n"
        "  </actuator>\n"
        "</mujoco>\n";
    return xml;
  }

 private:
  static constexpr std::array<std::pair<int, int>, 4> kSteps = {{{-1, 0}, {0, -1}, {1, 0}, {0, 1}}};
  [[nodiscard]] std::size_t index(MazeCell c) const noexcept {
    return static_cast<std::size_t>(c.i * cols() + c.j);
  }
  [[nodiscard]] std::size_t cells() const noexcept {
    return static_cast<std::size_t>(rows() * cols());
  }
  // Hops from `from` (a free cell) to every cell.
  [[nodiscard]] std::vector<int> breadth_first(MazeCell from) const {
    std::vector<int> hops(cells(), -1);
    std::deque<MazeCell> queue{from};
    hops[index(from)] = 0;
    while (!queue.empty()) {
      const MazeCell c = queue.front();
      queue.pop_front();
      for (const auto& [di, dj] : kSteps) {
        const MazeCell n{c.i + di, c.j + dj};
        if (wall(n) || hops[index(n)] >= 0) continue;
        hops[index(n)] = hops[index(c)] + 1;
        queue.push_back(n);
      }
    }
    return hops;
  }

  PointMazeType type_;
  std::vector<std::string> map_;
  std::vector<PointMazeTask> tasks_;
  std::vector<MazeCell> teleport_in_, teleport_out_;
  std::vector<int> hops_;  ///< hops_[index(a) * cells() + index(b)]
};

/// The point mass in a maze, stepped as OGBench's PointEnv: `qpos += 0.2 * action`, `qvel = 0`,
/// then 5 physics steps, in which the contacts push the sphere out of the walls. In the teleport
/// layout, ending a step within 1.5 of an entrance moves the point to an exit drawn uniformly.
class PointMaze {
 public:
  static constexpr Index kObsDim = 2;
  static constexpr Index kActDim = 2;
  static constexpr double kActionScale = 0.2;
  static constexpr int kFrameSkip = 5;

  /// The shared compiled model of a layout.
  [[nodiscard]] static const std::shared_ptr<const Model>& model(PointMazeType type) {
    static const std::array<std::shared_ptr<const Model>, 4> models = [] {
      std::array<std::shared_ptr<const Model>, 4> m;
      for (int t = 0; t < 4; ++t) {
        const PointMazeLayout& layout = *PointMazeLayout::shared(static_cast<PointMazeType>(t));
        m[static_cast<std::size_t>(t)] = Model::from_string(
            layout.mjcf(), cat("pointmaze-", point_maze_name(layout.type()), " model"));
      }
      return m;
    }();
    return models[static_cast<std::size_t>(type)];
  }

  explicit PointMaze(PointMazeType type)
      : layout_(PointMazeLayout::shared(type)), data_(model(type)) {
    mj_resetData(model(type)->get(), data_.get());
    mj_forward(model(type)->get(), data_.get());
  }

  [[nodiscard]] const PointMazeLayout& layout() const noexcept { return *layout_; }

  /// Places the point (OGBench's `set_xy`: the velocity is kept).
  /// @throws std::invalid_argument for a non-finite position.
  void set_xy(double x, double y) {
    GOFRESH_EXPECTS(std::isfinite(x) && std::isfinite(y),
                    cat("PointMaze::set_xy: non-finite position (", x, ", ", y, ")"));
    data_->qpos[0] = x;
    data_->qpos[1] = y;
    mj_forward(model(layout_->type())->get(), data_.get());
  }
  /// Sets the velocity (a reset draws it; it is zeroed before every step).
  void set_velocity(double vx, double vy) {
    data_->qvel[0] = vx;
    data_->qvel[1] = vy;
  }

  /// What a step did: where the physics left the point, and whether it then teleported.
  struct StepResult {
    std::array<double, 2> arrived{};  ///< the position after the physics, before any teleport
    bool teleported = false;
  };

  /// One step; `rng` draws the exit of a teleport (teleport layout only).
  /// @throws std::invalid_argument for a non-finite or wrongly sized action.
  template <class Derived>
  StepResult step(const Eigen::MatrixBase<Derived>& action, Rng& rng) {
    GOFRESH_EXPECTS(action.size() == kActDim,
                    cat("PointMaze::step: action has ", action.size(), " entries, expected 2"));
    const double ax = static_cast<double>(action(0)), ay = static_cast<double>(action(1));
    GOFRESH_EXPECTS(std::isfinite(ax) && std::isfinite(ay),
                    cat("PointMaze::step: non-finite action (", ax, ", ", ay, ")"));
    const mjModel* m = model(layout_->type())->get();
    data_->qpos[0] += kActionScale * ax;
    data_->qpos[1] += kActionScale * ay;
    data_->qvel[0] = data_->qvel[1] = 0;
    for (int k = 0; k < kFrameSkip; ++k) mj_step(m, data_.get());
    StepResult result{xy(), false};
    for (const MazeCell in : layout_->teleport_in()) {
      const auto [tx, ty] = PointMazeLayout::xy(in);
      if (std::hypot(result.arrived[0] - tx, result.arrived[1] - ty) >
          PointMazeLayout::kTeleportRadius * 1.5)
        continue;
      const auto& outs = layout_->teleport_out();
      const auto [ox, oy] = PointMazeLayout::xy(outs[uniform_index(rng, outs.size())]);
      set_xy(ox, oy);
      result.teleported = true;
      break;
    }
    return result;
  }

  [[nodiscard]] std::array<double, 2> xy() const noexcept {
    return {data_->qpos[0], data_->qpos[1]};
  }
  [[nodiscard]] std::array<double, 2> velocity() const noexcept {
    return {data_->qvel[0], data_->qvel[1]};
  }
  /// The observation: the position (x, y).
  template <Scalar S = float>
  [[nodiscard]] Vector<S> observation() const {
    Vector<S> o(kObsDim);
    o << static_cast<S>(data_->qpos[0]), static_cast<S>(data_->qpos[1]);
    return o;
  }

 private:
  std::shared_ptr<const PointMazeLayout> layout_;
  Data data_;
};

/// A position near a cell's centre with OGBench's noise: uniform in +-1 on each axis
/// (`add_noise`: +-kNoise * kUnit / 4).
[[nodiscard]] inline std::array<double, 2> noisy_xy(MazeCell c, Rng& rng) {
  const auto [x, y] = PointMazeLayout::xy(c);
  const double r = PointMazeLayout::kNoise * PointMazeLayout::kUnit / 4;
  const double dx = uniform<double>(rng, -r, r);
  const double dy = uniform<double>(rng, -r, r);
  return {x + dx, y + dy};
}

/// PointMaze as OGBench evaluates it: goal index g is task g mod 5 (5 tasks, 50 episodes each
/// by default, taken in order by evaluate(), so any number of episodes spreads evenly over the
/// tasks); each episode starts near the task's start cell and aims at a
/// point near its goal cell (both with the noise of noisy_xy), lasts up to 1,000 steps and
/// succeeds when the point ends a step within 1.0 of the goal (OGBench ends the episode there;
/// its success is this environment's anytime success). The goal observation is the goal
/// position. The distance is the straight-line distance to the goal; metrics add the cell hops.
/// In the teleport layout the observation after a step that teleported is the position before
/// the teleport, as OGBench returns it.
class PointMazeGoalEnv {
 public:
  static constexpr Index kMaxSteps = 1000;
  static constexpr double kSuccessThreshold = 1.0;
  static constexpr Index kEpisodesPerTask = 50;
  static constexpr bool kGoalsInOrder = true;  ///< each task equally often (GoalsInOrder)

  /// @throws std::invalid_argument for non-positive episode counts or step limits.
  explicit PointMazeGoalEnv(PointMazeType type, Index episodes_per_task = kEpisodesPerTask,
                            Index max_steps = kMaxSteps)
      : env_(type), episodes_per_task_(episodes_per_task), max_steps_(max_steps) {
    GOFRESH_EXPECTS(
        episodes_per_task >= 1,
        cat("PointMazeGoalEnv: episodes_per_task must be >= 1, got ", episodes_per_task));
    GOFRESH_EXPECTS(max_steps >= 1,
                    cat("PointMazeGoalEnv: max_steps must be >= 1, got ", max_steps));
  }

  [[nodiscard]] Index num_goals() const noexcept {
    return episodes_per_task_ * static_cast<Index>(env_.layout().tasks().size());
  }
  [[nodiscard]] Index max_steps() const noexcept { return max_steps_; }
  [[nodiscard]] static constexpr Index obs_dim() noexcept { return PointMaze::kObsDim; }
  [[nodiscard]] static constexpr Index act_dim() noexcept { return PointMaze::kActDim; }
  [[nodiscard]] const PointMaze& maze() const noexcept { return env_; }

  /// Starts episode `goal`: its task, then the start's noise, the goal's noise and the
  /// reset's velocity noise (as OGBench's reset_model, N(0, 0.1) per axis) from `rng`, which
  /// also draws teleport exits during the episode.
  /// @throws std::out_of_range for a goal index outside [0, num_goals()).
  void reset(Rng& rng, Index goal) {
    if (goal < 0 || goal >= num_goals())
      throw std::out_of_range(
          cat("PointMazeGoalEnv::reset: goal ", goal, " outside [0, ", num_goals(), ")"));
    task_ = goal % static_cast<Index>(env_.layout().tasks().size());
    const PointMazeTask& t = env_.layout().tasks()[static_cast<std::size_t>(task_)];
    const auto start = noisy_xy(t.init, rng);
    goal_ = noisy_xy(t.goal, rng);
    env_.set_velocity(0.1 * normal<double>(rng), 0.1 * normal<double>(rng));
    env_.set_xy(start[0], start[1]);
    obs_ = env_.observation<float>();
    rng_ = rng.split(static_cast<std::uint64_t>(goal));
  }

  /// One step. OGBench judges success after the physics and before a teleport, and returns the
  /// observation of that moment: so do observation() and success() here.
  void step(const Vector<float>& action) {
    const auto [x, y] = env_.step(action, rng_).arrived;
    obs_ << static_cast<float>(x), static_cast<float>(y);
  }

  [[nodiscard]] Vector<float> observation() const { return obs_; }
  [[nodiscard]] Vector<float> goal_observation() const {
    Vector<float> g(2);
    g << static_cast<float>(goal_[0]), static_cast<float>(goal_[1]);
    return g;
  }
  [[nodiscard]] std::array<double, 2> goal_xy() const noexcept { return goal_; }
  [[nodiscard]] double distance() const {
    return std::hypot(static_cast<double>(obs_(0)) - goal_[0],
                      static_cast<double>(obs_(1)) - goal_[1]);
  }
  [[nodiscard]] bool success() const { return distance() <= kSuccessThreshold; }
  [[nodiscard]] std::string goal_group() const { return cat(task_ + 1); }
  [[nodiscard]] std::vector<std::pair<std::string, double>> metrics() const {
    const auto& layout = env_.layout();
    const MazeCell at = PointMazeLayout::cell_of(obs_(0), obs_(1));
    const MazeCell to = PointMazeLayout::cell_of(goal_[0], goal_[1]);
    return {{"cell_hops", static_cast<double>(layout.hops(at, to))}};
  }

 private:
  PointMaze env_;
  Index episodes_per_task_;
  Index max_steps_;
  Index task_ = 0;
  std::array<double, 2> goal_{};
  Vector<float> obs_ = Vector<float>::Zero(2);
  Rng rng_{0};
};

static_assert(GoalEnvironmentWithMetrics<PointMazeGoalEnv>);

/// The kinds of PointMaze data (OGBench's `dataset_type`, and one of random actions).
enum class PointMazeData {
  kNavigate,  ///< the noisy expert toward goal cells drawn anew on arrival
  kStitch,    ///< the noisy expert toward one goal 4 cells away
  kRandom,    ///< uniformly random actions from random starts
};

/// The data kind of a name ("navigate", "stitch", "random").
/// @throws std::invalid_argument naming the value and the choices.
[[nodiscard]] inline PointMazeData parse_point_maze_data(std::string_view name) {
  if (name == "navigate") return PointMazeData::kNavigate;
  if (name == "stitch") return PointMazeData::kStitch;
  if (name == "random") return PointMazeData::kRandom;
  throw std::invalid_argument(
      cat("'", name, "' is not a PointMaze dataset (navigate, stitch or random)"));
}

/// Settings of a PointMaze dataset; the defaults are OGBench's navigate data of the medium maze
/// (data_gen_scripts/commands.sh): 1,000 episodes of 1,001 states, action noise 0.5. OGBench's
/// giant navigate has 500 episodes of 2,001 states, and every stitch dataset 5,000 of 201.
struct PointMazeDatasetConfig {
  PointMazeType maze = PointMazeType::kMedium;
  PointMazeData kind = PointMazeData::kNavigate;
  Index episodes = 1000;
  Index length = 1000;  ///< transitions per episode (OGBench's max_episode_steps - 1)
  double noise = 0.5;   ///< standard deviation of the expert's Gaussian action noise
  std::uint64_t seed = 0;
};

/// Collects PointMaze episodes as OGBench's generate_locomaze.py does for the point mass:
/// starts drawn from every free cell with the start noise; navigate aims at a vertex cell (not a
/// straight hallway) and draws the next on arrival, stitch at a cell 4 hops away (the start cell
/// if there is none), and random draws each action uniformly in [-1, 1]^2. The expert's action
/// is the unit direction to the centre of the next cell toward the goal cell, plus N(0, noise)
/// per axis, clipped to [-1, 1]. Observations are positions (after a teleport, the position
/// before it, as OGBench records them); simulator states are qpos (2) then qvel (2) before each
/// step. Episode e uses stream split(e) of Rng(seed), so the data do not depend on the thread
/// count.
/// @throws std::invalid_argument for non-positive sizes or a negative noise.
[[nodiscard]] inline EpisodeDataset generate_point_maze_dataset(
    const PointMazeDatasetConfig& config, const std::function<void(Index, Index)>& progress = {}) {
  GOFRESH_EXPECTS(config.episodes >= 1,
                  cat("PointMazeDatasetConfig: episodes must be >= 1, got ", config.episodes));
  GOFRESH_EXPECTS(config.length >= 1,
                  cat("PointMazeDatasetConfig: length must be >= 1, got ", config.length));
  GOFRESH_EXPECTS(config.noise >= 0 && std::isfinite(config.noise),
                  cat("PointMazeDatasetConfig: noise must be finite and >= 0, got ", config.noise));
  const PointMazeLayout& layout = *PointMazeLayout::shared(config.maze);
  const std::vector<MazeCell> cells = layout.free_cells();
  const std::vector<MazeCell> vertices = layout.vertex_cells();
  auto pick = [](const std::vector<MazeCell>& from, Rng& rng) {
    return from[uniform_index(rng, from.size())];
  };
  return collect_episodes(
      {PointMaze::kObsDim, PointMaze::kActDim, 4}, config.episodes, config.length, config.seed,
      [&](Rng& rng, Matrix<float>& o, Matrix<float>& a, Matrix<float>& sim) {
        PointMaze env(config.maze);
        const MazeCell start = pick(cells, rng);
        MazeCell goal_cell = start;
        if (config.kind == PointMazeData::kNavigate) goal_cell = pick(vertices, rng);
        if (config.kind == PointMazeData::kStitch) {
          std::vector<MazeCell> near;
          for (const MazeCell c : cells)
            if (layout.hops(start, c) == 4) near.push_back(c);
          if (!near.empty()) goal_cell = pick(near, rng);
        }
        // The start's noise, then the goal's, in the order of OGBench's reset.
        const auto init = noisy_xy(start, rng);
        auto goal = noisy_xy(goal_cell, rng);
        env.set_velocity(0.1 * normal<double>(rng), 0.1 * normal<double>(rng));
        env.set_xy(init[0], init[1]);
        auto record_sim = [&](Index t) {
          const auto p = env.xy(), v = env.velocity();
          sim(0, t) = static_cast<float>(p[0]);
          sim(1, t) = static_cast<float>(p[1]);
          sim(2, t) = static_cast<float>(v[0]);
          sim(3, t) = static_cast<float>(v[1]);
        };
        // Entries one by one: GCC 12 misreads Eigen's packet copies of 2-vectors as reads past
        // their end (-Warray-bounds) in builds without AVX.
        const auto [x0, y0] = env.xy();
        o(0, 0) = static_cast<float>(x0);
        o(1, 0) = static_cast<float>(y0);
        for (Index t = 0; t < config.length; ++t) {
          record_sim(t);
          if (config.kind == PointMazeData::kRandom) {
            a(0, t) = uniform<float>(rng, -1.f, 1.f);
            a(1, t) = uniform<float>(rng, -1.f, 1.f);
          } else {
            const auto [x, y] = env.xy();
            const MazeCell next = layout.next_cell(PointMazeLayout::cell_of(x, y),
                                                   PointMazeLayout::cell_of(goal[0], goal[1]));
            const auto [nx, ny] = PointMazeLayout::xy(next);
            const double norm = std::hypot(nx - x, ny - y) + 1e-6;
            for (Index k = 0; k < 2; ++k) {
              const double dir = (k == 0 ? nx - x : ny - y) / norm;
              a(k, t) = static_cast<float>(
                  std::clamp(dir + config.noise * normal<double>(rng), -1.0, 1.0));
            }
          }
          const auto [ax, ay] = env.step(a.col(t), rng).arrived;
          o(0, t + 1) = static_cast<float>(ax);
          o(1, t + 1) = static_cast<float>(ay);
          // A navigate goal reached (after the step, before a teleport) is replaced.
          if (config.kind == PointMazeData::kNavigate &&
              std::hypot(ax - goal[0], ay - goal[1]) <= PointMazeGoalEnv::kSuccessThreshold)
            goal = noisy_xy(pick(vertices, rng), rng);
        }
        record_sim(config.length);
      },
      progress);
}

}  // namespace gofresh::mujoco

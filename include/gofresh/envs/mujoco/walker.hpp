/// @file
/// The planar walker of the DeepMind Control Suite and the RoboYoga goal poses of LEXA, as the
/// authors' facebookresearch/go-fresh evaluates them (go_fresh/envs/dmc2gym).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/core/utf8.hpp"
#include "gofresh/data/collect.hpp"
#include "gofresh/envs/mujoco/handles.hpp"
#include "gofresh/io/csv.hpp"
#include "gofresh/reachability/rnet_config.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh::mujoco {

/// The walker's RNet (the reference's): encoder on 15 of the 24 dims, 15 -> 128 -> 128 -> 128;
/// comparator 256 -> 128 -> 128 -> 128 -> 1.
[[nodiscard]] inline RNetConfig walker_rnet_config() { return {24, 15, 128, 128, 3, 4}; }

/// The walker's MJCF, written from the control suite model's facts: a torso on two slides and a
/// hinge, two legs of thigh, leg and foot capsules, six motors. Bodies collide with the floor
/// only. Time step 0.0025 s.
inline constexpr std::string_view kWalkerXml = R"(<mujoco model="gofresh_planar_walker">
  <option timestep="0.0025"/>
  <default>
    <joint damping="0.1" armature="0.01" limited="true" solimplimit="0 0.99 0.01"/>
    <geom contype="1" conaffinity="0" friction="0.7 0.1 0.1"/>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
    <default class="walker">
      <geom type="capsule"/>
      <joint axis="0 -1 0"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" conaffinity="1" pos="248 0 0" size="250 0.8 0.2"/>
    <body name="torso" pos="0 0 1.3" childclass="walker">
      <joint name="rootz" axis="0 0 1" type="slide" limited="false" armature="0" damping="0"/>
      <joint name="rootx" axis="1 0 0" type="slide" limited="false" armature="0" damping="0"/>
      <joint name="rooty" axis="0 1 0" type="hinge" limited="false" armature="0" damping="0"/>
      <geom name="torso" size="0.07 0.3"/>
      <body name="right_thigh" pos="0 -0.05 -0.3">
        <joint name="right_hip" range="-20 100"/>
        <geom name="right_thigh" pos="0 0 -0.225" size="0.05 0.225"/>
        <body name="right_leg" pos="0 0 -0.7">
          <joint name="right_knee" pos="0 0 0.25" range="-150 0"/>
          <geom name="right_leg" size="0.04 0.25"/>
          <body name="right_foot" pos="0.06 0 -0.25">
            <joint name="right_ankle" pos="-0.06 0 0" range="-45 45"/>
            <geom name="right_foot" zaxis="1 0 0" size="0.05 0.1"/>
          </body>
        </body>
      </body>
      <body name="left_thigh" pos="0 0.05 -0.3">
        <joint name="left_hip" range="-20 100"/>
        <geom name="left_thigh" pos="0 0 -0.225" size="0.05 0.225"/>
        <body name="left_leg" pos="0 0 -0.7">
          <joint name="left_knee" pos="0 0 0.25" range="-150 0"/>
          <geom name="left_leg" size="0.04 0.25"/>
          <body name="left_foot" pos="0.06 0 -0.25">
            <joint name="left_ankle" pos="-0.06 0 0" range="-45 45"/>
            <geom name="left_foot" zaxis="1 0 0" size="0.05 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="right_hip" joint="right_hip" gear="100"/>
    <motor name="right_knee" joint="right_knee" gear="50"/>
    <motor name="right_ankle" joint="right_ankle" gear="20"/>
    <motor name="left_hip" joint="left_hip" gear="100"/>
    <motor name="left_knee" joint="left_knee" gear="50"/>
    <motor name="left_ankle" joint="left_ankle" gear="20"/>
  </actuator>
</mujoco>
)";

/// A walker pose: qpos (rootz, rootx, rooty, right hip, knee, ankle, left hip, knee, ankle).
using WalkerPose = std::array<double, 9>;

/// A RoboYoga goal: its name and pose.
struct WalkerGoal {
  std::string name;
  WalkerPose qpos;
};

/// The 12 RoboYoga goals in the reference's order (its eval_goals/walker.npy).
[[nodiscard]] inline const std::vector<WalkerGoal>& roboyoga_goals() {
  static const std::vector<WalkerGoal> goals = {
      {"lie_back", {-1.2, 0, -1.57, 0, 0, 0, 0, 0, 0}},
      {"lie_front", {-1.2, 0, 1.57, 0, 0, 0, 0, 0, 0}},
      {"legs_up", {-1.24, 0, -1.57, 1.57, 0, 0, 1.57, 0, 0}},
      {"kneel", {-0.5, 0, 0, 0, -1.57, -0.8, 1.57, -1.57, 0}},
      {"side_angle", {-0.3, 0, 0.9, 0, 0, -0.7, 1.87, -1.07, 0}},
      {"stand_up", {-0.15, 0, 0.34, 0.74, -1.34, 0, 1.1, -0.66, -0.1}},
      {"lean_back", {-0.27, 0, -0.45, 0.22, -1.5, 0.86, 0.6, -0.8, -0.4}},
      {"boat", {-1.04, 0, -0.8, 1.6, 0, 0, 1.6, 0, 0}},
      {"bridge", {-1.1, 0, -2.2, -0.3, -1.5, 0, -0.3, -0.8, -0.4}},
      {"one_feet", {-0.2, 0, 0, 0.7, -1.34, 0.5, 1.5, -0.6, 0.1}},
      {"head_stand", {-1, 0, -3, 0.6, -1, -0.3, 0.9, -0.5, 0.3}},
      {"arabesque", {-0.34, 0, 1.57, 1.57, 0, 0, 0, 0, 0}},
  };
  return goals;
}

/// LEXA's pose distance (as go_fresh/envs/dmc2gym computes it): the largest absolute difference
/// over rootz, rooty (wrapped to [0, pi]), both hips and both knees; rootx and the ankles are
/// ignored. The distance is the smaller of that to the goal and to the goal with its legs swapped.
[[nodiscard]] inline double walker_pose_distance(const WalkerPose& q, const WalkerPose& goal) {
  auto one = [&](const WalkerPose& g) {
    double d = 0;
    for (const std::size_t i : {0u, 2u, 3u, 4u, 6u, 7u}) {
      double e = std::abs(q[i] - g[i]);
      if (i == 2) {
        e = std::fmod(e, 2 * std::numbers::pi);
        if (e > std::numbers::pi) e = 2 * std::numbers::pi - e;
      }
      d = std::max(d, e);
    }
    return d;
  };
  const WalkerPose swapped = {goal[0], goal[1], goal[2], goal[6], goal[7],
                              goal[8], goal[3], goal[4], goal[5]};
  return std::min(one(goal), one(swapped));
}

/// The walker: 24-D observation (xx and xz of the world rotation of torso, right thigh, leg,
/// foot, left thigh, leg, foot; torso height; the 9 joint velocities), 6-D actions in [-1, 1]
/// repeated for `action_repeat` control steps of 0.025 s (10 physics steps each). The data of
/// the reference runs at 1 control step per action, its evaluation at 2.
class Walker {
 public:
  static constexpr Index kObsDim = 24;
  static constexpr Index kActDim = 6;
  static constexpr Index kPoseDims = 15;  ///< what the RNet sees: orientations and height
  static constexpr int kPhysicsPerControl = 10;
  static constexpr std::array<const char*, 7> kBodies = {
      "torso", "right_thigh", "right_leg", "right_foot", "left_thigh", "left_leg", "left_foot"};

  /// The shared compiled model.
  [[nodiscard]] static const std::shared_ptr<const Model>& model() {
    static const std::shared_ptr<const Model> m = Model::from_string(kWalkerXml, "walker model");
    return m;
  }

  /// @throws std::invalid_argument for an action repeat below 1.
  explicit Walker(int action_repeat = 1) : data_(model()), repeat_(action_repeat) {
    GOFRESH_EXPECTS(action_repeat >= 1,
                    cat("Walker: action_repeat must be >= 1, got ", action_repeat));
    for (std::size_t i = 0; i < kBodies.size(); ++i)
      bodies_[i] = model()->id(mjOBJ_BODY, kBodies[i]);
    mj_forward(model()->get(), data_.get());
  }

  [[nodiscard]] int action_repeat() const noexcept { return repeat_; }

  /// The control suite's episode start: every limited hinge uniform in its range, rooty uniform
  /// in [-pi, pi], slides at 0, at rest; the walker then falls under gravity.
  void reset(Rng& rng) {
    const mjModel* m = model()->get();
    mj_resetData(m, data_.get());
    for (int j = 0; j < m->njnt; ++j) {
      if (m->jnt_type[j] != mjJNT_HINGE) continue;
      const int a = m->jnt_qposadr[j];
      data_->qpos[a] = m->jnt_limited[j]
                           ? uniform(rng, m->jnt_range[2 * j], m->jnt_range[2 * j + 1])
                           : uniform(rng, -std::numbers::pi, std::numbers::pi);
    }
    mj_forward(m, data_.get());
  }

  /// A random pose resting just above the floor: hinges as reset(), then the torso height set
  /// so that the lowest point of the body is 1 cm above the floor. Starts lying, kneeling or
  /// sitting that a fall from the standard start rarely reaches.
  void reset_near_floor(Rng& rng) {
    reset(rng);
    const mjModel* m = model()->get();
    double lowest = INFINITY;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] != mjGEOM_CAPSULE) continue;
      // A capsule's lowest point: its centre minus the half-length along its (unit) axis's
      // vertical component, minus the radius.
      const double axis_z = data_->geom_xmat[9 * g + 8];
      lowest =
          std::min(lowest, data_->geom_xpos[3 * g + 2] -
                               std::abs(axis_z) * m->geom_size[3 * g + 1] - m->geom_size[3 * g]);
    }
    data_->qpos[0] += 0.01 - lowest;
    mj_forward(m, data_.get());
  }

  /// Places the walker in a pose at rest (no simulation).
  void set_pose(const WalkerPose& q) {
    mj_resetData(model()->get(), data_.get());
    std::copy(q.begin(), q.end(), data_->qpos);
    mj_forward(model()->get(), data_.get());
  }

  /// One policy step: the action (clipped to [-1, 1]) held for action_repeat control steps.
  /// @throws std::invalid_argument for a wrong size or a non-finite entry.
  template <class Derived>
  void step(const Eigen::MatrixBase<Derived>& action) {
    GOFRESH_EXPECTS(action.size() == kActDim,
                    cat("Walker::step: action has ", action.size(), " entries, expected 6"));
    for (Index i = 0; i < kActDim; ++i) {
      const auto v = static_cast<double>(action(i));
      GOFRESH_EXPECTS(std::isfinite(v), cat("Walker::step: non-finite action entry ", i));
      data_->ctrl[i] = std::clamp(v, -1.0, 1.0);
    }
    for (int k = 0; k < repeat_ * kPhysicsPerControl; ++k) mj_step(model()->get(), data_.get());
    // mj_step leaves the kinematics of the state before its last integration: bring them up
    // to date so the observation describes qpos (as the control suite's step does).
    mj_kinematics(model()->get(), data_.get());
  }

  [[nodiscard]] WalkerPose pose() const {
    WalkerPose q{};
    std::copy(data_->qpos, data_->qpos + 9, q.begin());
    return q;
  }

  /// The 24-D observation of the current state.
  template <Scalar S = float>
  [[nodiscard]] Vector<S> observation() const {
    Vector<S> o(kObsDim);
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const mjtNum* r = data_->xmat + 9 * bodies_[i];
      o(static_cast<Index>(2 * i)) = static_cast<S>(r[0]);
      o(static_cast<Index>(2 * i + 1)) = static_cast<S>(r[2]);
    }
    o(14) = static_cast<S>(data_->xpos[3 * bodies_[0] + 2]);
    for (Index i = 0; i < 9; ++i) o(15 + i) = static_cast<S>(data_->qvel[i]);
    return o;
  }

  /// The observation of a pose at rest (forward kinematics), as the reference's goal
  /// observations.
  template <Scalar S = float>
  [[nodiscard]] static Vector<S> observation_of(const WalkerPose& q) {
    Walker w;
    w.set_pose(q);
    return w.observation<S>();
  }

  [[nodiscard]] const Data& data() const noexcept { return data_; }

 private:
  Data data_;
  int repeat_;
  std::array<int, 7> bodies_{};
};

/// The walker toward the RoboYoga goals as an evaluation environment: action repeat 2, 500
/// policy steps (1,000 control steps), success when the pose distance is below 0.7 at the final
/// step; goals are grouped by name.
class WalkerGoalEnv {
 public:
  static constexpr Index kMaxSteps = 500;
  static constexpr double kSuccessThreshold = 0.7;

  /// The 12 RoboYoga goals.
  WalkerGoalEnv() : WalkerGoalEnv(roboyoga_goals()) {}

  /// @throws std::invalid_argument for an empty goal set.
  explicit WalkerGoalEnv(std::vector<WalkerGoal> goals, Index max_steps = kMaxSteps,
                         int action_repeat = 2)
      : goals_(std::make_shared<const std::vector<WalkerGoal>>(std::move(goals))),
        max_steps_(max_steps),
        env_(action_repeat) {
    GOFRESH_EXPECTS(!goals_->empty(), "WalkerGoalEnv: the goal set is empty");
    GOFRESH_EXPECTS(max_steps >= 1, cat("WalkerGoalEnv: max_steps must be >= 1, got ", max_steps));
    for (const auto& g : *goals_) goal_obs_.push_back(Walker::observation_of<float>(g.qpos));
  }

  [[nodiscard]] Index num_goals() const noexcept { return static_cast<Index>(goals_->size()); }
  [[nodiscard]] Index max_steps() const noexcept { return max_steps_; }
  [[nodiscard]] static constexpr Index obs_dim() noexcept { return Walker::kObsDim; }
  [[nodiscard]] static constexpr Index act_dim() noexcept { return Walker::kActDim; }

  void reset(Rng& rng, Index goal) {
    goal_ = static_cast<std::size_t>(goal);
    GOFRESH_EXPECTS(goal_ < goals_->size(), cat("WalkerGoalEnv: no goal ", goal));
    env_.reset(rng);
  }
  void step(const Vector<float>& action) { env_.step(action); }
  [[nodiscard]] Vector<float> observation() const { return env_.observation<float>(); }
  [[nodiscard]] Vector<float> goal_observation() const { return goal_obs_[goal_]; }
  [[nodiscard]] double distance() const {
    return walker_pose_distance(env_.pose(), (*goals_)[goal_].qpos);
  }
  [[nodiscard]] bool success() const { return distance() < kSuccessThreshold; }
  [[nodiscard]] std::string goal_group() const { return (*goals_)[goal_].name; }

 private:
  std::shared_ptr<const std::vector<WalkerGoal>> goals_;
  std::vector<Vector<float>> goal_obs_;
  Index max_steps_;
  Walker env_;
  std::size_t goal_ = 0;
};

static_assert(GoalEnvironment<WalkerGoalEnv>);

/// Reads walker goals from a CSV file with a header and the qpos columns rootz, rootx, rooty,
/// right_hip, right_knee, right_ankle, left_hip, left_knee, left_ankle, and optionally `name`
/// (other columns are ignored); unnamed goals are called goal0, goal1, ...
/// @throws IoError naming the file, line and column of a missing or bad value.
[[nodiscard]] inline std::vector<WalkerGoal> read_walker_goals(const std::filesystem::path& path) {
  io::CsvReader csv = io::CsvReader::open(path);
  static constexpr std::array<const char*, 9> kColumns = {"rootz",     "rootx",      "rooty",
                                                          "right_hip", "right_knee", "right_ankle",
                                                          "left_hip",  "left_knee",  "left_ankle"};
  std::array<Index, 9> cols{};
  for (std::size_t i = 0; i < 9; ++i) cols[i] = csv.column(kColumns[i]);
  const Index name = csv.find_column("name");
  auto goals = io::CsvReader::vector_for_rows<WalkerGoal>(path);
  while (csv.next()) {
    const Index r = static_cast<Index>(goals.size());
    WalkerGoal g{name >= 0 ? std::string(csv.cell(name)) : cat("goal", r), {}};
    // Goal names become keys of results.json, which must be UTF-8.
    if (const std::size_t at = invalid_utf8_at(g.name); at != std::string::npos)
      throw IoError(
          cat(path.string(), ":", csv.line(), ": column 'name': byte ", at, " is not valid UTF-8"));
    for (std::size_t i = 0; i < 9; ++i) g.qpos[i] = csv.number(cols[i]);
    goals.push_back(std::move(g));
  }
  if (goals.empty()) throw IoError(cat(path.string(), ": no goals"));
  return goals;
}

/// Settings of the walker exploration data. The reference trains on ExORL's walker/proto
/// buffer, which cannot be obtained here; this collects data at 1 control step per action,
/// with temporally correlated action noise (an Ornstein-Uhlenbeck process, which swings the
/// limbs through their ranges where independent uniform actions mostly jitter) and a share of
/// episodes that start from random poses resting on the floor (so lying, kneeling and sitting
/// poses are visited, not only what a fall from the standard start reaches).
struct WalkerDatasetConfig {
  Index episodes = 10000;
  Index length = 1000;  ///< transitions (control steps) per episode
  std::uint64_t seed = 0;
  double noise_theta = 0.15;       ///< mean reversion of the action noise per step
  double noise_sigma = 0.3;        ///< scale of the noise increments per step
  double floor_start_ratio = 0.5;  ///< fraction of episodes that start from reset_near_floor()
};

/// The walker dataset: observations (24-D), actions (6-D) and simulator states (qpos then
/// qvel, 18 values, as ExORL's `physics`), from episode streams split(e) of Rng(seed).
/// @throws std::invalid_argument for invalid settings.
[[nodiscard]] inline EpisodeDataset generate_walker_dataset(
    const WalkerDatasetConfig& c, const std::function<void(Index, Index)>& progress = {}) {
  GOFRESH_EXPECTS(c.episodes >= 1,
                  cat("WalkerDatasetConfig: episodes must be >= 1, got ", c.episodes));
  GOFRESH_EXPECTS(c.length >= 1, cat("WalkerDatasetConfig: length must be >= 1, got ", c.length));
  GOFRESH_EXPECTS(c.noise_theta >= 0 && c.noise_theta <= 1,
                  cat("WalkerDatasetConfig: noise_theta must be in [0, 1], got ", c.noise_theta));
  GOFRESH_EXPECTS(c.noise_sigma >= 0,
                  cat("WalkerDatasetConfig: noise_sigma must be >= 0, got ", c.noise_sigma));
  GOFRESH_EXPECTS(
      c.floor_start_ratio >= 0 && c.floor_start_ratio <= 1,
      cat("WalkerDatasetConfig: floor_start_ratio must be in [0, 1], got ", c.floor_start_ratio));
  return collect_episodes(
      {Walker::kObsDim, Walker::kActDim, 18}, c.episodes, c.length, c.seed,
      [&](Rng& rng, Matrix<float>& o, Matrix<float>& a, Matrix<float>& sim) {
        Walker env(1);
        if (bernoulli(rng, c.floor_start_ratio))
          env.reset_near_floor(rng);
        else
          env.reset(rng);
        auto record = [&](Index t) {
          o.col(t) = env.observation<float>();
          for (Index i = 0; i < 9; ++i) {
            sim(i, t) = static_cast<float>(env.data()->qpos[i]);
            sim(9 + i, t) = static_cast<float>(env.data()->qvel[i]);
          }
        };
        Vector<double> u(Walker::kActDim);
        for (Index i = 0; i < u.size(); ++i) u(i) = uniform(rng, -1.0, 1.0);
        record(0);
        for (Index t = 0; t < c.length; ++t) {
          for (Index i = 0; i < u.size(); ++i)
            u(i) = std::clamp(u(i) - c.noise_theta * u(i) + c.noise_sigma * normal(rng), -1.0, 1.0);
          a.col(t) = u.cast<float>();
          env.step(u);
          record(t + 1);
        }
      },
      progress);
}

/// For each goal, how many dataset states are within `threshold` of it by the RoboYoga pose
/// distance, read from the simulator states (the first 9 entries are qpos).
/// @throws std::invalid_argument if the dataset has no simulator states.
[[nodiscard]] inline std::vector<Index> walker_goal_coverage(const EpisodeDataset& data,
                                                             const std::vector<WalkerGoal>& goals,
                                                             double threshold = 0.7) {
  GOFRESH_EXPECTS(data.sim_dim() >= 9, cat("walker_goal_coverage: the dataset has ", data.sim_dim(),
                                           " simulator state entries, needs qpos (9)"));
  constexpr Index kChunk = 1 << 14;
  const Index n = data.num_states();
  const Index chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<Index>> parts(static_cast<std::size_t>(chunks),
                                        std::vector<Index>(goals.size(), 0));
  const auto sims = data.sim_states();
  parallel_for_chunks(n, kChunk, [&](Index c, Index b, Index e) {
    for (Index s = b; s < e; ++s) {
      WalkerPose q{};
      for (std::size_t i = 0; i < 9; ++i)
        q[i] = static_cast<double>(sims(static_cast<Index>(i), s));
      for (std::size_t g = 0; g < goals.size(); ++g)
        if (walker_pose_distance(q, goals[g].qpos) < threshold)
          ++parts[static_cast<std::size_t>(c)][g];
    }
  });
  std::vector<Index> counts(goals.size(), 0);
  for (const auto& p : parts)
    for (std::size_t g = 0; g < goals.size(); ++g) counts[g] += p[g];
  return counts;
}

}  // namespace gofresh::mujoco

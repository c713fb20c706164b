/// @file
/// A table-top pusher in the spirit of multiworld's SawyerPushAndReachXYEasy (go_fresh/envs/pusher
/// of facebookresearch/go-fresh): a hand moved in the table plane pushes a sliding puck.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/collect.hpp"
#include "gofresh/envs/mujoco/handles.hpp"
#include "gofresh/envs/mujoco/pusher_goals.hpp"
#include "gofresh/io/csv.hpp"
#include "gofresh/reachability/rnet_config.hpp"
#include "gofresh/rl/concepts.hpp"

namespace gofresh::mujoco {

/// The pusher's RNet (the reference's): encoder 4 -> 64 -> 64 -> 16; comparator 32 -> 16 -> 1.
[[nodiscard]] inline RNetConfig pusher_rnet_config() { return {4, 4, 16, 64, 3, 2}; }

/// The pusher's MJCF. The hand is a mocap body (a thin vertical cylinder, like the Sawyer's
/// claw) that the environment moves kinematically; the puck (radius 0.04, half-height 0.015,
/// mass 0.1) slides on x and y joints without rotating, with viscous and dry friction so it
/// stops when no longer pushed. Only hand-puck contacts exist; the table is drawn, not
/// simulated. Time step 0.002 s, Euler, 50 solver iterations, as the reference.
inline constexpr std::string_view kPusherXml = R"(<mujoco model="gofresh_pusher">
  <option timestep="0.002" integrator="Euler" iterations="50" gravity="0 0 0"/>
  <worldbody>
    <geom name="table" type="box" size="0.3 0.2 0.01" pos="0 0.6 -0.01" contype="0"
          conaffinity="0" rgba="0.8 0.7 0.6 1"/>
    <body name="hand" mocap="true" pos="0 0.55 0.015">
      <geom name="hand" type="cylinder" size="0.01 0.03" contype="1" conaffinity="1"
            solref="0.004 1" solimp="0.99 0.999 0.001"
            rgba="0.2 0.2 0.8 1"/>
    </body>
    <body name="puck" pos="0 0 0.015">
      <joint name="puck_x" type="slide" axis="1 0 0" damping="0.5" frictionloss="0.01"/>
      <joint name="puck_y" type="slide" axis="0 1 0" damping="0.5" frictionloss="0.01"/>
      <geom name="puck" type="cylinder" size="0.04 0.015" mass="0.1" contype="1"
            conaffinity="1" friction="0.5 0.005 0.0001" solref="0.004 1"
            solimp="0.99 0.999 0.001" rgba="0.8 0.2 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
)";

/// The pusher: observation (hand x, hand y, puck x, puck y); a 2-D action in [-1, 1] (clipped)
/// moves the hand target by 2 cm per unit, clipped to the box x in [-0.1, 0.1],
/// y in [0.55, 0.65]; one step is 0.1 s (50 physics steps), over which the hand moves linearly
/// to its target, so it never jumps into the puck. Episodes start with the puck at (0, 0.6) and
/// the hand at (-0.02, 0.55): the reference's start (-0.02, 0.50) pulled into the box.
class Pusher {
 public:
  static constexpr Index kObsDim = 4;
  static constexpr Index kActDim = 2;
  static constexpr double kStepSize = 0.02;  ///< hand displacement per unit action
  static constexpr int kFrameSkip = 50;
  static constexpr std::array<double, 2> kHandLow = {-0.1, 0.55};
  static constexpr std::array<double, 2> kHandHigh = {0.1, 0.65};
  static constexpr std::array<double, 2> kPuckStart = {0.0, 0.6};
  static constexpr std::array<double, 2> kHandStart = {-0.02, 0.55};
  static constexpr double kPuckRadius = 0.04;
  static constexpr double kHandRadius = 0.01;

  /// The shared compiled model.
  [[nodiscard]] static const std::shared_ptr<const Model>& model() {
    static const std::shared_ptr<const Model> m = Model::from_string(kPusherXml, "pusher model");
    return m;
  }

  Pusher() : data_(model()) {
    puck_x_ = model()->get()->jnt_qposadr[model()->id(mjOBJ_JOINT, "puck_x")];
    puck_y_ = model()->get()->jnt_qposadr[model()->id(mjOBJ_JOINT, "puck_y")];
    reset();
  }

  /// The reference start: puck at (0, 0.6), hand at (-0.02, 0.55), at rest.
  void reset() { reset_to({kHandStart[0], kHandStart[1]}, {kPuckStart[0], kPuckStart[1]}); }

  /// Starts from given hand and puck positions (the hand is clipped to its box).
  /// @throws std::invalid_argument for non-finite positions or overlapping hand and puck.
  void reset_to(std::array<double, 2> hand, std::array<double, 2> puck) {
    GOFRESH_EXPECTS(std::isfinite(hand[0]) && std::isfinite(hand[1]) && std::isfinite(puck[0]) &&
                        std::isfinite(puck[1]),
                    "Pusher::reset_to: non-finite position");
    hand = clip_hand(hand);
    GOFRESH_EXPECTS(std::hypot(hand[0] - puck[0], hand[1] - puck[1]) >= kPuckRadius + kHandRadius,
                    cat("Pusher::reset_to: hand (", hand[0], ", ", hand[1], ") overlaps the puck (",
                        puck[0], ", ", puck[1], ")"));
    mj_resetData(model()->get(), data_.get());
    data_->qpos[puck_x_] = puck[0];
    data_->qpos[puck_y_] = puck[1];
    set_hand(hand);
    mj_forward(model()->get(), data_.get());
    hand_ = hand;
  }

  /// One 0.1 s step.
  /// @throws std::invalid_argument for a non-finite action.
  template <class Derived>
  void step(const Eigen::MatrixBase<Derived>& action) {
    GOFRESH_EXPECTS(action.size() == kActDim,
                    cat("Pusher::step: action has ", action.size(), " entries, expected 2"));
    const double ax = static_cast<double>(action(0));
    const double ay = static_cast<double>(action(1));
    GOFRESH_EXPECTS(std::isfinite(ax) && std::isfinite(ay),
                    cat("Pusher::step: non-finite action (", ax, ", ", ay, ")"));
    const std::array<double, 2> from = hand_;
    const std::array<double, 2> to = clip_hand({from[0] + kStepSize * std::clamp(ax, -1.0, 1.0),
                                                from[1] + kStepSize * std::clamp(ay, -1.0, 1.0)});
    for (int k = 1; k <= kFrameSkip; ++k) {
      const double f = static_cast<double>(k) / kFrameSkip;
      set_hand({from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])});
      mj_step(model()->get(), data_.get());
    }
    hand_ = to;
  }

  [[nodiscard]] std::array<double, 2> hand() const noexcept { return hand_; }
  [[nodiscard]] std::array<double, 2> puck() const noexcept {
    return {data_->qpos[puck_x_], data_->qpos[puck_y_]};
  }

  /// (hand x, hand y, puck x, puck y).
  template <Scalar S = float>
  [[nodiscard]] Vector<S> observation() const {
    Vector<S> o(kObsDim);
    const auto p = puck();
    o << static_cast<S>(hand_[0]), static_cast<S>(hand_[1]), static_cast<S>(p[0]),
        static_cast<S>(p[1]);
    return o;
  }

  [[nodiscard]] static std::array<double, 2> clip_hand(std::array<double, 2> p) noexcept {
    return {std::clamp(p[0], kHandLow[0], kHandHigh[0]),
            std::clamp(p[1], kHandLow[1], kHandHigh[1])};
  }

  [[nodiscard]] const Data& data() const noexcept { return data_; }

 private:
  void set_hand(std::array<double, 2> p) {
    data_->mocap_pos[0] = p[0];
    data_->mocap_pos[1] = p[1];
  }

  Data data_;
  int puck_x_ = 0, puck_y_ = 0;
  std::array<double, 2> hand_{};
};

/// The pusher as a goal-conditioned evaluation environment (as go_fresh/eval.py evaluates it):
/// episodes of 50 steps from the fixed start toward a goal observation (hand x, hand y, puck x,
/// puck y); the oracle distance is the puck's distance to its goal position, success is below 0.015
/// at the final step, and hand_distance, puck_distance and their average are reported.
class PusherGoalEnv {
 public:
  using Goal = std::array<double, 4>;
  static constexpr Index kMaxSteps = 50;
  static constexpr double kSuccessThreshold = 0.015;

  /// The reference's 500 goals.
  PusherGoalEnv()
      : PusherGoalEnv(std::vector<Goal>(kPusherEvalGoals.begin(), kPusherEvalGoals.end())) {}

  /// @throws std::invalid_argument for an empty goal set.
  explicit PusherGoalEnv(std::vector<Goal> goals, Index max_steps = kMaxSteps)
      : goals_(std::make_shared<const std::vector<Goal>>(std::move(goals))), max_steps_(max_steps) {
    GOFRESH_EXPECTS(!goals_->empty(), "PusherGoalEnv: the goal set is empty");
    GOFRESH_EXPECTS(max_steps >= 1, cat("PusherGoalEnv: max_steps must be >= 1, got ", max_steps));
  }

  [[nodiscard]] Index num_goals() const noexcept { return static_cast<Index>(goals_->size()); }
  [[nodiscard]] Index max_steps() const noexcept { return max_steps_; }
  [[nodiscard]] static constexpr Index obs_dim() noexcept { return Pusher::kObsDim; }
  [[nodiscard]] static constexpr Index act_dim() noexcept { return Pusher::kActDim; }

  /// The start is fixed; `rng` is not used.
  void reset(Rng&, Index goal) {
    goal_ = &goals_->at(static_cast<std::size_t>(goal));
    env_.reset();
  }
  void step(const Vector<float>& action) { env_.step(action); }
  [[nodiscard]] Vector<float> observation() const { return env_.observation<float>(); }
  [[nodiscard]] Vector<float> goal_observation() const {
    Vector<float> g(4);
    for (Index i = 0; i < 4; ++i) g(i) = static_cast<float>((*goal_)[static_cast<std::size_t>(i)]);
    return g;
  }
  [[nodiscard]] double hand_distance() const {
    const auto h = env_.hand();
    return std::hypot(h[0] - (*goal_)[0], h[1] - (*goal_)[1]);
  }
  [[nodiscard]] double puck_distance() const {
    const auto p = env_.puck();
    return std::hypot(p[0] - (*goal_)[2], p[1] - (*goal_)[3]);
  }
  [[nodiscard]] double distance() const { return puck_distance(); }
  [[nodiscard]] bool success() const { return puck_distance() < kSuccessThreshold; }
  [[nodiscard]] std::string goal_group() const { return "all"; }
  [[nodiscard]] std::vector<std::pair<std::string, double>> metrics() const {
    const double h = hand_distance(), p = puck_distance();
    return {{"hand_distance", h}, {"puck_distance", p}, {"average_distance", 0.5 * (h + p)}};
  }

 private:
  std::shared_ptr<const std::vector<Goal>> goals_;
  Index max_steps_;
  Pusher env_;
  const Goal* goal_ = nullptr;
};

static_assert(GoalEnvironmentWithMetrics<PusherGoalEnv>);

/// Reads pusher goals from a CSV file with a header and columns hand_x, hand_y, puck_x,
/// puck_y (other columns are ignored), like the reference's pusher evaluation goals. Hands
/// must lie in the hand's box and pucks on the table (within a table's size of the box).
/// @throws IoError naming the file, line and column of a missing, bad or out-of-range value.
[[nodiscard]] inline std::vector<PusherGoalEnv::Goal> read_pusher_goals(
    const std::filesystem::path& path) {
  io::CsvReader csv = io::CsvReader::open(path);
  static constexpr std::array<const char*, 4> kColumns = {"hand_x", "hand_y", "puck_x", "puck_y"};
  std::array<Index, 4> cols{};
  for (std::size_t c = 0; c < 4; ++c) cols[c] = csv.column(kColumns[c]);
  auto goals = io::CsvReader::vector_for_rows<PusherGoalEnv::Goal>(path);
  while (csv.next()) {
    PusherGoalEnv::Goal g{};
    for (std::size_t c = 0; c < 4; ++c) {
      g[c] = csv.number(cols[c]);
      // The puck may be pushed beyond the hand's box, but not off a table of that size.
      const std::size_t axis = c % 2;
      const double margin = c < 2 ? 0.0 : Pusher::kHandHigh[axis] - Pusher::kHandLow[axis];
      const double low = Pusher::kHandLow[axis] - margin, high = Pusher::kHandHigh[axis] + margin;
      if (g[c] < low || g[c] > high) {
        char range[64];
        std::snprintf(range, sizeof range, "[%g, %g]", low, high);
        throw IoError(cat(path.string(), ":", csv.line(), ": column '", kColumns[c],
                          "': ", csv.cell(cols[c]), " is outside ", range));
      }
    }
    goals.push_back(g);
  }
  if (goals.empty()) throw IoError(cat(path.string(), ": no goals"));
  return goals;
}

/// Settings of the random-action pusher dataset; defaults are the reference's.
struct PusherDatasetConfig {
  Index episodes = 10000;
  Index length = 200;  ///< transitions per episode
  std::uint64_t seed = 0;
};

/// Random-action episodes from the fixed start, as the reference's generator: actions
/// ~ U(-1, 1)^2. Episode e uses stream split(e) of Rng(seed) and its own simulation, so the
/// dataset does not depend on the thread count.
/// @throws std::invalid_argument for non-positive sizes.
[[nodiscard]] inline EpisodeDataset generate_pusher_dataset(
    const PusherDatasetConfig& config, const std::function<void(Index, Index)>& progress = {}) {
  GOFRESH_EXPECTS(config.episodes >= 1,
                  cat("PusherDatasetConfig: episodes must be >= 1, got ", config.episodes));
  GOFRESH_EXPECTS(config.length >= 1,
                  cat("PusherDatasetConfig: length must be >= 1, got ", config.length));
  return collect_episodes(
      {Pusher::kObsDim, Pusher::kActDim}, config.episodes, config.length, config.seed,
      [&](Rng& rng, Matrix<float>& o, Matrix<float>& a, Matrix<float>&) {
        Pusher env;
        o.col(0) = env.observation<float>();
        for (Index t = 0; t < config.length; ++t) {
          a(0, t) = uniform<float>(rng, -1.f, 1.f);
          a(1, t) = uniform<float>(rng, -1.f, 1.f);
          env.step(a.col(t));
          o.col(t + 1) = env.observation<float>();
        }
      },
      progress);
}

}  // namespace gofresh::mujoco

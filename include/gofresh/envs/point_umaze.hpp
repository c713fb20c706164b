/// @file
/// The point-mass U-maze ("U4rooms") of the GO-FRESH paper, in plain C++.
///
/// A 9 x 9 grid of 4 x 4 cells: four 3 x 3-cell rooms joined in a U, 1 -> 2 -> 3 -> 4, with
/// room 4 next to room 1 but walled off from it. Cell (i, j) is centred at x = 4j - 4,
/// y = 4i - 28; the free space is x in [-2, 26], y in [-26, 2], and "up the grid" is negative y.
/// The start is (0, 0) in room 1.
///
/// Dynamics (one step, action a in [-1, 1]^2): the orientation turns by 0.25 a[1] rad and is
/// wrapped to [-pi, pi]; the point then moves by a[0] along the new heading. A move that
/// crosses a wall (walls are grown by the collision radius 0.4) is reflected across the wall
/// with restitution 0.8; if the reflected move crosses a wall too, the point stays where it was.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/collect.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/reachability/rnet_config.hpp"

namespace gofresh::envs {

/// The U-maze's RNet (the reference's): encoder 3 -> 64 -> 64 -> 16 on (x, y, ori) of the
/// 7-D observation; comparator 32 -> 16 -> 1.
[[nodiscard]] inline RNetConfig umaze_rnet_config() { return {7, 3, 16, 64, 3, 2}; }

/// A 2-D point.
struct Point2 {
  double x = 0;
  double y = 0;
  friend constexpr bool operator==(const Point2&, const Point2&) = default;
};

/// Position and heading of the point mass.
struct Pose2 {
  double x = 0;
  double y = 0;
  double ori = 0;  ///< heading in radians, in [-pi, pi]
};

/// A goal of the evaluation set: a valid pose and its room.
struct MazeGoal {
  Pose2 pose;
  int room = 0;
};

/// Geometry, rules and metrics of the U-maze, independent of any episode.
class UMaze {
 public:
  static constexpr int kRows = 9;
  static constexpr int kCols = 9;
  static constexpr double kScaling = 4.0;
  static constexpr double kCollisionRadius = 0.4;
  static constexpr double kRestitution = 0.8;
  static constexpr double kSuccessThreshold = 1.0;
  static constexpr double kRoomSplit = 12.5;
  /// Row i of the layout: 'B' wall, 'E' empty, 'R' the start cell.
  static constexpr std::array<std::string_view, kRows> kLayout = {
      "BBBBBBBBB", "BEEEBEEEB", "BEEEEEEEB", "BEEEBEEEB", "BBEBBBEBB",
      "BEEEBEEEB", "BEEEBEEEB", "BREEBEEEB", "BBBBBBBBB"};
  /// Room centres used by the oracle distance, rooms 1..4 at index 0..3.
  static constexpr std::array<Point2, 4> kRoomCentres = {Point2{5, -10}, Point2{5, -20},
                                                         Point2{20, -20}, Point2{20, -10}};

  UMaze() { build_walls(); }

  /// True for a wall cell; cells outside the grid count as walls.
  [[nodiscard]] static constexpr bool is_wall_cell(int i, int j) noexcept {
    if (i < 0 || i >= kRows || j < 0 || j >= kCols) return true;
    return kLayout[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] == 'B';
  }

  /// Centre of cell (i, j).
  [[nodiscard]] static constexpr Point2 cell_centre(int i, int j) noexcept {
    return {kScaling * j - kScaling, kScaling * i - 7 * kScaling};
  }

  /// Grid cell holding (x, y), by the reference's lookup j = int((x + 4) / 4 + 0.5),
  /// i = int((y + 28) / 4 + 0.5) (truncation toward zero, as Python's int()).
  [[nodiscard]] static std::array<int, 2> cell_of(double x, double y) noexcept {
    return {static_cast<int>((y + 7 * kScaling) / kScaling + 0.5),
            static_cast<int>((x + kScaling) / kScaling + 0.5)};
  }

  /// Room 1..4 of a position: 1 if x < 12.5 and y > -12.5; 2 if x < 12.5 and y <= -12.5;
  /// 3 if x >= 12.5 and y <= -12.5; 4 if x >= 12.5 and y > -12.5.
  [[nodiscard]] static constexpr int room_of(double x, double y) noexcept {
    if (x < kRoomSplit) return y > -kRoomSplit ? 1 : 2;
    return y > -kRoomSplit ? 4 : 3;
  }

  /// Valid start or goal position: strictly inside (-1.6, 25.6) x (-25.6, 1.6) and none of the
  /// four points (x +- 0.4, y +- 0.4) in a wall cell.
  [[nodiscard]] static bool is_valid(double x, double y) noexcept {
    if (!(x > -1.6 && x < 25.6 && y > -25.6 && y < 1.6)) return false;
    for (const double dx : {-kCollisionRadius, kCollisionRadius})
      for (const double dy : {-kCollisionRadius, kCollisionRadius}) {
        const auto [i, j] = cell_of(x + dx, y + dy);
        if (is_wall_cell(i, j)) return false;
      }
    return true;
  }

  /// Uniformly random valid position: x ~ U(-2, 26), y ~ U(-26, 2), rejected until valid.
  [[nodiscard]] static Point2 sample_valid_point(Rng& rng) {
    while (true) {
      const double x = uniform(rng, -2.0, 26.0);
      const double y = uniform(rng, -26.0, 2.0);
      if (is_valid(x, y)) return {x, y};
    }
  }

  /// Room-aware oracle distance on (x, y): Euclidean within a room or between consecutive
  /// rooms (even through a wall, as the reference does); otherwise from the lower-room point to
  /// its room's centre, on to the next room's centre, and recursively from there.
  [[nodiscard]] static double oracle_distance(Point2 a, Point2 b) noexcept {
    int ra = room_of(a.x, a.y);
    int rb = room_of(b.x, b.y);
    if (std::abs(ra - rb) < 2) return std::hypot(a.x - b.x, a.y - b.y);
    if (ra > rb) {
      std::swap(a, b);
      std::swap(ra, rb);
    }
    const Point2 c = kRoomCentres[static_cast<std::size_t>(ra - 1)];
    const Point2 next = kRoomCentres[static_cast<std::size_t>(ra)];
    return std::hypot(a.x - c.x, a.y - c.y) + std::hypot(c.x - next.x, c.y - next.y) +
           oracle_distance(next, b);
  }

  /// A wall segment of the collision model (a side of a wall cell grown by the radius).
  struct Segment {
    Point2 a;
    Point2 b;
  };

  /// Where a move first crosses a wall, and the move's end reflected across that wall.
  struct Collision {
    Point2 point;
    Point2 reflection;
  };

  /// The first wall the move old -> target crosses (the crossing nearest `old`), if any.
  /// Moves shorter than 1e-8 never collide.
  [[nodiscard]] std::optional<Collision> detect(Point2 old, Point2 target) const noexcept {
    if (std::hypot(target.x - old.x, target.y - old.y) <= 1e-8) return std::nullopt;
    std::optional<Collision> best;
    double best_dist = 0;
    for (const auto& w : walls_) {
      if (!(straddles(w, old, target) && straddles({old, target}, w.a, w.b))) continue;
      const Point2 p = cross_point(w, old, target);
      const double d = std::hypot(p.x - old.x, p.y - old.y);
      if (!best || d < best_dist) {
        best = Collision{p, reflect(w, target)};
        best_dist = d;
      }
    }
    return best;
  }

  /// Resolves a move with the maze's collision rule: the new position.
  [[nodiscard]] Point2 resolve_move(Point2 old, Point2 target) const noexcept {
    const auto hit = detect(old, target);
    if (!hit) return target;
    const Point2 bounced{hit->point.x + kRestitution * (hit->reflection.x - hit->point.x),
                         hit->point.y + kRestitution * (hit->reflection.y - hit->point.y)};
    return detect(old, bounced) ? old : bounced;
  }

  /// The wall segments (for drawing and tests).
  [[nodiscard]] const std::vector<Segment>& walls() const noexcept { return walls_; }

  /// `n` goals drawn uniformly over the valid free space, each with a random heading in
  /// [-pi, pi) and its room. The reference's goal file is not public; this is the set its
  /// generator would make.
  [[nodiscard]] static std::vector<MazeGoal> make_eval_goals(Index n, Rng& rng) {
    GOFRESH_EXPECTS(n >= 1, cat("make_eval_goals: n must be >= 1, got ", n));
    std::vector<MazeGoal> goals;
    goals.reserve(static_cast<std::size_t>(n));
    for (Index k = 0; k < n; ++k) {
      const Point2 p = sample_valid_point(rng);
      const double ori = uniform(rng, -std::numbers::pi, std::numbers::pi);
      goals.push_back({{p.x, p.y, ori}, room_of(p.x, p.y)});
    }
    return goals;
  }

 private:
  // Segment s straddles the line through p and q: p and q are on opposite sides of s (or on it),
  // by the sign of the cross products, as the reference's test (product <= 0).
  static bool straddles(const Segment& s, Point2 p, Point2 q) noexcept {
    const double vx = s.b.x - s.a.x;
    const double vy = s.b.y - s.a.y;
    const double c1 = vx * (p.y - s.a.y) - vy * (p.x - s.a.x);
    const double c2 = vx * (q.y - s.a.y) - vy * (q.x - s.a.x);
    return c1 * c2 <= 0.0;
  }

  static Point2 cross_point(const Segment& s, Point2 p, Point2 q) noexcept {
    const double rx = s.b.x - s.a.x, ry = s.b.y - s.a.y;
    const double ux = q.x - p.x, uy = q.y - p.y;
    const double denom = rx * uy - ry * ux;
    if (denom == 0.0) return p;  // collinear: the move starts on the wall line
    const double t = ((p.x - s.a.x) * uy - (p.y - s.a.y) * ux) / denom;
    return {s.a.x + t * rx, s.a.y + t * ry};
  }

  static Point2 reflect(const Segment& s, Point2 p) noexcept {
    const double vx = s.b.x - s.a.x, vy = s.b.y - s.a.y;
    const double t = ((p.x - s.a.x) * vx + (p.y - s.a.y) * vy) / (vx * vx + vy * vy);
    const Point2 foot{s.a.x + t * vx, s.a.y + t * vy};
    return {2 * foot.x - p.x, 2 * foot.y - p.y};
  }

  void build_walls() {
    const double offset = kScaling / 2 + kCollisionRadius;  // 2.4
    auto empty = [](int i, int j) { return !is_wall_cell(i, j); };
    for (int i = 0; i < kRows; ++i)
      for (int j = 0; j < kCols; ++j) {
        if (!is_wall_cell(i, j)) continue;
        const Point2 c = cell_centre(i, j);
        const double x0 = c.x - offset, x1 = c.x + offset, y0 = c.y - offset, y1 = c.y + offset;
        if (empty(i - 1, j)) walls_.push_back({{x0, y0}, {x1, y0}});
        if (empty(i + 1, j)) walls_.push_back({{x0, y1}, {x1, y1}});
        if (empty(i, j - 1)) walls_.push_back({{x0, y0}, {x0, y1}});
        if (empty(i, j + 1)) walls_.push_back({{x1, y0}, {x1, y1}});
      }
  }

  std::vector<Segment> walls_;
};

/// One episode of the point mass in the U-maze.
///
/// Observation (7-D, as the reference's MazeEnv): [x, y, ori, vx, vy, v_ori, 0.001 t], t the
/// step count since reset. The reference's velocity entries are MuJoCo's residual joint
/// velocities (reset noise changed only by contacts), which a kinematic point does not have:
/// here they are always 0. The RNet ignores them (it keeps x, y, ori).
class PointUMaze {
 public:
  static constexpr Index kObsDim = 7;
  static constexpr Index kActDim = 2;
  static constexpr Index kPoseDims = 3;       ///< (x, y, ori): what the RNet sees
  static constexpr double kTurnScale = 0.25;  ///< rad per unit of a[1]

  PointUMaze() = default;

  /// Reference reset: (0, 0, 0) plus U(-0.1, 0.1) noise on each of x, y, ori.
  void reset(Rng& rng) {
    reset_to({uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1)});
  }

  /// Starts an episode at a given pose.
  /// @throws std::invalid_argument for a non-finite pose.
  void reset_to(const Pose2& pose) {
    GOFRESH_EXPECTS(
        std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.ori),
        cat("PointUMaze::reset_to: non-finite pose (", pose.x, ", ", pose.y, ", ", pose.ori, ")"));
    pose_ = pose;
    t_ = 0;
  }

  /// Advances one step; a[0] moves forward, a[1] turns. Actions are not clipped (the
  /// reference does not clip); the data and the policies produce actions in [-1, 1].
  /// @throws std::invalid_argument for a non-finite action.
  void step(double forward, double turn) {
    GOFRESH_EXPECTS(std::isfinite(forward) && std::isfinite(turn),
                    cat("PointUMaze::step: non-finite action (", forward, ", ", turn, ")"));
    double ori = pose_.ori + kTurnScale * turn;
    if (ori < -std::numbers::pi) ori += 2 * std::numbers::pi;
    if (ori > std::numbers::pi) ori -= 2 * std::numbers::pi;
    const Point2 old{pose_.x, pose_.y};
    const Point2 target{old.x + std::cos(ori) * forward, old.y + std::sin(ori) * forward};
    const Point2 p = maze().resolve_move(old, target);
    pose_ = {p.x, p.y, ori};
    ++t_;
  }

  /// Advances one step with a 2-vector action.
  template <class Derived>
  void step(const Eigen::MatrixBase<Derived>& action) {
    GOFRESH_EXPECTS(action.size() == kActDim,
                    cat("PointUMaze::step: action has ", action.size(), " entries, expected 2"));
    step(static_cast<double>(action(0)), static_cast<double>(action(1)));
  }

  [[nodiscard]] const Pose2& pose() const noexcept { return pose_; }
  [[nodiscard]] Index time() const noexcept { return t_; }

  /// The 7-D observation of the current state.
  template <Scalar S = float>
  [[nodiscard]] Vector<S> observation() const {
    return observation_of<S>(pose_, t_);
  }

  /// The 7-D observation of a pose at step t (velocities 0).
  template <Scalar S = float>
  [[nodiscard]] static Vector<S> observation_of(const Pose2& pose, Index t = 0) {
    Vector<S> o(kObsDim);
    o << static_cast<S>(pose.x), static_cast<S>(pose.y), static_cast<S>(pose.ori), S(0), S(0), S(0),
        static_cast<S>(0.001 * static_cast<double>(t));
    return o;
  }

  /// The shared maze geometry.
  [[nodiscard]] static const UMaze& maze() {
    static const UMaze instance;
    return instance;
  }

 private:
  Pose2 pose_{};
  Index t_ = 0;
};

}  // namespace gofresh::envs

namespace gofresh::envs {

/// Settings of the random-action UMaze dataset; defaults are the paper's.
struct UMazeDatasetConfig {
  Index episodes = 10000;
  Index length = 1000;  ///< transitions per episode
  std::uint64_t seed = 0;
};

/// Collects random-action episodes in the U-maze, as the reference's generator: each episode
/// starts from a uniformly random valid position with a heading ~ U(-pi, pi) and takes
/// `length` actions ~ U(-1, 1)^2. Episodes are generated in parallel, episode e from stream
/// split(e) of Rng(seed), so the dataset depends on the seed only, never on the thread count.
/// `progress(done, total)` is called from the calling thread as episodes complete (optional).
/// @throws std::invalid_argument for non-positive sizes.
[[nodiscard]] inline EpisodeDataset generate_umaze_dataset(
    const UMazeDatasetConfig& config, const std::function<void(Index, Index)>& progress = {}) {
  GOFRESH_EXPECTS(config.episodes >= 1,
                  cat("UMazeDatasetConfig: episodes must be >= 1, got ", config.episodes));
  GOFRESH_EXPECTS(config.length >= 1,
                  cat("UMazeDatasetConfig: length must be >= 1, got ", config.length));
  return collect_episodes(
      {PointUMaze::kObsDim, PointUMaze::kActDim}, config.episodes, config.length, config.seed,
      [&](Rng& rng, Matrix<float>& o, Matrix<float>& a, Matrix<float>&) {
        PointUMaze env;
        const Point2 start = UMaze::sample_valid_point(rng);
        env.reset_to({start.x, start.y, uniform(rng, -std::numbers::pi, std::numbers::pi)});
        o.col(0) = env.observation<float>();
        for (Index t = 0; t < config.length; ++t) {
          const double forward = uniform(rng, -1.0, 1.0);
          const double turn = uniform(rng, -1.0, 1.0);
          a(0, t) = static_cast<float>(forward);
          a(1, t) = static_cast<float>(turn);
          env.step(forward, turn);
          o.col(t + 1) = env.observation<float>();
        }
      },
      progress);
}

}  // namespace gofresh::envs

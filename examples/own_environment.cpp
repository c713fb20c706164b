// own_environment: GO-FRESH on an environment of your own, from the installed library alone.
//
//   own_environment [EPISODES [RNET_EPOCHS [THRESHOLD [POLICY_EPOCHS]]]]   (defaults 400 30 2 30)
//
// A point mass in two rooms, a wall between them with one door. The steps are the ones any new
// environment needs: a GoalEnvironment for evaluation, reward-free data from collect_episodes,
// an RNet sized for the observation, a graph memory checked with graph_quality and the world's
// own distance (and build_graph's warnings), then relabeling, offline SAC and evaluation per
// room. examples/README.md, "Your own environment", explains how the threshold, the capacity
// and the RNet's budget interact, with this program's measurements.
#include <gofresh/gofresh.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vector;

// The world: x in [0, 10], y in [0, 5]; a wall fills x in [4.5, 5.5] except for a door, y in
// [2, 3]. An action in [-1, 1]^2 moves the point by a quarter of it; a move into the wall or out
// of the world is not taken.
struct TwoRooms {
  static constexpr double kStep = 0.25, kWallLow = 4.5, kWallHigh = 5.5, kDoorLow = 2.0,
                          kDoorHigh = 3.0, kMiddle = 5.0;
  double x = 1, y = 1;

  static bool in_wall(double px, double py) {
    return px > kWallLow && px < kWallHigh && (py < kDoorLow || py > kDoorHigh);
  }
  static bool inside(double px, double py) {
    return px >= 0 && px <= 10 && py >= 0 && py <= 5 && !in_wall(px, py);
  }
  void step(double ax, double ay) {
    const double nx = x + kStep * std::clamp(ax, -1.0, 1.0);
    const double ny = y + kStep * std::clamp(ay, -1.0, 1.0);
    if (!inside(nx, ny)) return;
    x = nx;
    y = ny;
  }
  // The oracle distance: straight within a room, through the door's middle between rooms.
  static double distance(double ax, double ay, double bx, double by) {
    if ((ax < kMiddle) == (bx < kMiddle)) return std::hypot(ax - bx, ay - by);
    const double mid = (kDoorLow + kDoorHigh) / 2;
    return std::hypot(ax - kMiddle, ay - mid) + std::hypot(bx - kMiddle, by - mid);
  }
};

// The evaluation environment: start in the left room, goals in both.
class TwoRoomsGoals {
 public:
  explicit TwoRoomsGoals(std::vector<std::pair<double, double>> goals) : goals_(std::move(goals)) {}

  [[nodiscard]] Index num_goals() const { return static_cast<Index>(goals_.size()); }
  [[nodiscard]] Index max_steps() const { return 80; }
  [[nodiscard]] Index obs_dim() const { return 2; }
  [[nodiscard]] Index act_dim() const { return 2; }
  void reset(gofresh::Rng& rng, Index goal) {
    world_ = {.x = gofresh::uniform(rng, 0.5, 1.5), .y = gofresh::uniform(rng, 0.5, 1.5)};
    goal_ = goals_[static_cast<std::size_t>(goal)];
  }
  void step(const Vector<float>& a) {
    GOFRESH_EXPECTS(a.size() == 2, gofresh::cat("TwoRooms: an action of size ", a.size()));
    world_.step(static_cast<double>(a.coeff(0)), static_cast<double>(a.coeff(1)));
  }
  [[nodiscard]] Vector<float> observation() const { return point(world_.x, world_.y); }
  [[nodiscard]] Vector<float> goal_observation() const { return point(goal_.first, goal_.second); }
  [[nodiscard]] double distance() const {
    return TwoRooms::distance(world_.x, world_.y, goal_.first, goal_.second);
  }
  [[nodiscard]] bool success() const { return distance() < 0.5; }
  [[nodiscard]] std::string goal_group() const {
    return goal_.first < TwoRooms::kMiddle ? "left" : "right";
  }

  static Vector<float> point(double x, double y) {
    return (Vector<float>(2) << static_cast<float>(x), static_cast<float>(y)).finished();
  }

 private:
  std::vector<std::pair<double, double>> goals_;
  std::pair<double, double> goal_;
  TwoRooms world_;
};
static_assert(gofresh::check_goal_environment<TwoRoomsGoals>());

}  // namespace

int main(int argc, char** argv) try {
  using namespace gofresh;
  const Index episodes = argc > 1 ? std::atol(argv[1]) : 400;
  const Index rnet_epochs = argc > 2 ? std::atol(argv[2]) : 30;
  const double threshold = argc > 3 ? std::atof(argv[3]) : 2.0;
  const Index policy_epochs = argc > 4 ? std::atol(argv[4]) : 30;
  const std::uint64_t seed = 0;

  // 1. Reward-free data: random actions from random places, 200 steps each.
  const EpisodeShape shape{.obs_dim = 2, .act_dim = 2};
  const EpisodeDataset data =
      collect_episodes(shape, episodes, 200, seed,
                       [](Rng& rng, auto& obs, auto& act, auto&) {
                         TwoRooms w{.x = uniform(rng, 0.0, 10.0), .y = uniform(rng, 0.0, 5.0)};
                         while (!TwoRooms::inside(w.x, w.y))
                           w = {uniform(rng, 0.0, 10.0), uniform(rng, 0.0, 5.0)};
                         for (Index t = 0; t < act.cols(); ++t) {
                           obs.col(t) = TwoRoomsGoals::point(w.x, w.y);
                           act.col(t) << static_cast<float>(uniform(rng, -1.0, 1.0)),
                               static_cast<float>(uniform(rng, -1.0, 1.0));
                           w.step(static_cast<double>(act(0, t)), static_cast<double>(act(1, t)));
                         }
                         obs.col(act.cols()) = TwoRoomsGoals::point(w.x, w.y);
                       },
                       {});
  std::printf("data: %lld transitions\n", static_cast<long long>(data.num_transitions()));

  // 2. The RNet for 2-D observations: both entries kept, a small encoder. tau_reach is the
  //    number of steps within which a state counts as reachable.
  Rng rng(seed);
  SiameseRNet<float> rnet(RNetConfig{.obs_dim = 2,
                                     .dims_to_keep = 2,
                                     .feat_size = 16,
                                     .hidden_size = 64,
                                     .n_layers = 3,
                                     .comp_n_layers = 2},
                          rng);
  const PairSampler pairs(data, {.tau_reach = 4});
  const auto history =
      train_rnet(rnet, data, pairs, {.epochs = rnet_epochs, .train_pairs = 50000, .seed = seed});
  std::printf("rnet: validation accuracy %.3f\n", history.back().val_accuracy);
  const FoldedRNet<float> model = rnet.fold();

  // 3. The graph memory; its log ends with warnings when the memory looks wrong. Then the world's
  //    own distance: a graph that follows the rooms has hops that rank like the distance and no
  //    far edge (an edge through the wall spans the way round through the door).
  const ReachabilityGraph graph =
      build_graph(model, data, {.capacity = 1000, .threshold = threshold, .seed = seed},
                  [](const std::string& line) { std::printf("graph: %s\n", line.c_str()); });
  const Matrix<double> at = graph.node_observations().cast<double>();
  const auto quality = graph_quality(
      graph.paths, at,
      [](const auto& a, const auto& b) { return TwoRooms::distance(a(0), a(1), b(0), b(1)); },
      {.far_distance = 2.0});
  std::printf(
      "graph: %d nodes, %lld edges, %lld far edges (%.2f units at most), hops vs "
      "distance %.3f\n",
      graph.num_nodes(), static_cast<long long>(graph.num_edges()),
      static_cast<long long>(quality.far_edges), quality.max_edge_distance,
      quality.rank_correlation);

  // 4. Relabeling and offline SAC, with relative goals (the goal as an offset).
  const Matrix<float> embeddings = embed_states(model, data);
  GoFreshRelabeler relabeler(data, graph, model, embeddings,
                             {.reward_scale = 0.1, .rnet_weight = 1.0});
  const GoalNetworkConfig nets{.obs_dim = 2, .act_dim = 2, .relative_goal_dims = 2};
  SAC agent(GaussianActor<float>(nets, rng), TwinCritic<float>(nets, rng),
            {.gamma = 0.9, .alpha = 0.01, .lr = 3e-4, .seed = seed});
  ReplayBuffer buffer(data, 1'000'000);
  OfflineTrainer trainer(agent, relabeler, buffer,
                         {.epochs = policy_epochs,
                          .updates_per_epoch = 500,
                          .batch_size = 256,
                          .eval_interval = 0,
                          .seed = seed});

  // 5. Evaluation: goals on a grid over both rooms, start near the left room's corner.
  std::vector<std::pair<double, double>> goals;
  for (double gx = 0.5; gx < 10; gx += 1.0)
    for (double gy = 0.5; gy < 5; gy += 1.0)
      if (TwoRooms::inside(gx, gy)) goals.emplace_back(gx, gy);
  const TwoRoomsGoals env(goals);
  auto evaluate_agent = [&](auto& a) {
    return evaluate(
        env, [&](const Matrix<float>& obs, const Matrix<float>& goal) { return a.act(obs, goal); },
        {.episodes = env.num_goals(), .seed = seed});
  };
  EvaluationResult result;
  while (!trainer.done()) {
    const EpochReport report = trainer.run_epoch(evaluate_agent);
    if (report.eval) result = *report.eval;
  }
  for (const auto& [room, s] : result.groups)
    std::printf("room %s: final success %.3f\n", room.c_str(), s.final_success);
  std::printf("overall: final success %.3f\n", result.overall.final_success);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "own_environment: error: %s\n", e.what());
  return 1;
}

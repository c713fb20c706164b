// pusher: the GO-FRESH pipeline on the table-top pusher (MuJoCo).
//
//   pusher [--method gofresh|her|heru|am|rnet-only|undirected|oracle] [--preset tiny|small|paper]
//          [--data DIR | --episodes N --length T] [--seed S] [--threads K] [--out DIR]
//          [--eval-goals FILE] [--epochs E] [--stop-after rnet|graph|policy]
//          [--nearest-candidates K] [--trajectory-consistent true|false]
//   pusher compare RESULTS.json... [--picture FILE]
//
// The same stages, caches and outputs as umaze (see examples/umaze.cpp), with the reference's
// pusher settings: random-action episodes of 200 steps from the fixed start, tau_reach 10,
// the reward's RNet weight 100, and evaluation on the reference's 500 goals (or a CSV file
// with columns hand_x, hand_y, puck_x, puck_y) for 50 steps. results.json has
// eval.final.hand_distance, eval.final.puck_distance, eval.final.average_distance and
// eval.final.success (puck within 1.5 cm).
#include <CLI/CLI.hpp>

#include <gofresh/envs/mujoco/pusher.hpp>

#include "harness/cli.hpp"
#include "harness/pipeline.hpp"

namespace {

using gofresh::examples::Method;
using gofresh::examples::Preset;
using nlohmann::json;

// paper: the reference's pusher settings (conf/exp/pusher_ours.yaml and pusher_baseline.yaml of
// facebookresearch/go-fresh). small: a tenth of the dataset and 200k updates at batch 256. tiny: a
// smoke run.
Preset preset(const std::string& name) {
  const gofresh::GraphBuilderConfig graph{.capacity = 1000};
  if (name == "paper")
    return {.episodes = 10000,
            .length = 200,
            .rnet = {.lr = 1e-3, .epochs = 100, .train_pairs = 500000, .val_pairs = 100000},
            .graph = graph,
            .trainer = {.epochs = 1001,
                        .updates_per_epoch = 1000,
                        .batch_size = 2048,
                        .eval_interval = 20},
            .buffer_capacity = 1000000,
            .eval_episodes = 500};
  if (name == "small")
    return {.episodes = 10000,
            .length = 200,
            .rnet = {.lr = 1e-3, .epochs = 100, .train_pairs = 500000, .val_pairs = 100000},
            .graph = graph,
            .trainer = {.epochs = 200,
                        .updates_per_epoch = 1000,
                        .batch_size = 256,
                        .eval_interval = 20},
            .buffer_capacity = 1000000,
            .eval_episodes = 500};
  return {.episodes = 50,
          .length = 50,
          .rnet = {.lr = 1e-3, .epochs = 2, .train_pairs = 20000, .val_pairs = 5000},
          .graph = graph,
          .trainer = {.epochs = 2, .updates_per_epoch = 20, .batch_size = 256, .eval_interval = 1},
          .buffer_capacity = 20000,
          .eval_episodes = 50};
}

void report(const json& results) {
  const auto& f = results["eval"]["final"];
  std::printf("hand distance %.4f  puck distance %.4f  average %.4f  success %.3f\n",
              f["hand_distance"].get<double>(), f["puck_distance"].get<double>(),
              f["average_distance"].get<double>(), f["success"].get<double>());
}

// Graph quality against the hand + puck distance between node observations. An edge joins
// nodes within tau_reach = 10 steps of one transition, and a step moves the hand (and the puck
// it pushes) at most 2 cm along each axis: farther than 2 x 21 x 2 cm x sqrt(2) is far.
// The hand's plus the puck's distance between two observations (the oracle of the quality
// measure and of --method oracle).
double hand_puck_distance(const auto& a, const auto& b) {
  return std::hypot(a(0) - b(0), a(1) - b(1)) + std::hypot(a(2) - b(2), a(3) - b(3));
}

json graph_quality(const gofresh::ReachabilityGraph& graph, const gofresh::EpisodeDataset&) {
  const double far = 2 * 21 * gofresh::mujoco::Pusher::kStepSize * std::sqrt(2.0);
  const auto q = gofresh::graph_quality(
      graph.paths, graph.node_observations(),
      [](const auto& a, const auto& b) { return hand_puck_distance(a, b); }, {.far_distance = far});
  json j = gofresh::examples::graph_quality_json(q, far);
  gofresh::examples::print_graph_quality("pusher", j);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  const gofresh::examples::EnvironmentSpec<gofresh::mujoco::PusherGoalEnv> spec{
      .program = "pusher",
      .groups_key = "groups",
      .group_label = "goals",
      .rnet = gofresh::mujoco::pusher_rnet_config(),
      .tau_reach = 10,
      .preset = preset,
      // The reference's "ours" and "baseline" settings (conf/exp/pusher_ours.yaml and
      // pusher_baseline.yaml of facebookresearch/go-fresh).
      .hyper = {.ours_sac = {.gamma = 0.95, .alpha = 1e-4, .lr = 5e-4},
                .ours = {.reward_scale = 0.01, .rnet_weight = 100.0},
                .baseline_sac = {.gamma = 0.99, .alpha = 0.005, .lr = 1e-4},
                .baseline = {.reward_scale = 1.0}},
      .generate =
          [](const Preset& p, std::uint64_t seed) {
            return gofresh::mujoco::generate_pusher_dataset(
                {.episodes = p.episodes, .length = p.length, .seed = seed});
          },
      .check_data = {},
      .oracle_distance =
          [](const gofresh::EpisodeDataset& data, gofresh::Index s, gofresh::Index g) {
            return hand_puck_distance(data.observation(s), data.observation(g));
          },
      .graph_quality = graph_quality,
      .planner_pictures = {},
      .pictures = {},
      .report = report};
  return gofresh::examples::pipeline_main(
      argc, argv, "GO-FRESH on the table-top pusher",
      "evaluation goals: CSV with a header and columns hand_x, hand_y, puck_x, puck_y", spec,
      [](const gofresh::examples::PipelineOptions& o) {
        return o.eval_goals.empty() ? gofresh::mujoco::PusherGoalEnv()
                                    : gofresh::mujoco::PusherGoalEnv(
                                          gofresh::mujoco::read_pusher_goals(o.eval_goals));
      });
}

// umaze: the GO-FRESH pipeline on the point-mass U-maze.
//
//   umaze [--method gofresh|her|heru|am|rnet-only|undirected|oracle] [--preset tiny|small|paper]
//         [--data DIR | --episodes N --length T] [--seed S] [--threads K] [--out DIR]
//         [--eval-goals FILE] [--epochs E] [--stop-after rnet|graph|policy]
//         [--nearest-candidates K] [--trajectory-consistent true|false]
//         [--planner none|graph] [--planner-lookahead L] [--planner-reach-logit X] [--eval-only]
//         [--updates-per-epoch U] [--batch-size B] [--sac-lr LR] [--sac-alpha A]
//         [--reward-temperature T]
//   umaze compare RESULTS.json... [--picture FILE]
//
// Stages: the dataset (generated, or loaded with --data), the reachability network, the graph
// memory, offline SAC on relabeled data, and evaluation in the maze. The trained RNet
// (DIR/rnet.bin) and the graph (DIR/graph.bin) are reused by later runs with the same inputs
// (DIR/rnet.json and DIR/graph.json record what they were made from), so a second method
// reuses them; the undirected ablation has its own (DIR/rnet-undirected.bin,
// DIR/graph-undirected.bin). The graph is also exported as DIR/graph.npz and drawn in
// DIR/graph.svg with the reward heatmaps of the paper's Figure 3 toward a goal in room 4
// (DIR/reward_rnet.svg, DIR/reward_graph.svg). Each method writes DIR/<method>/results.json,
// metrics.jsonl (one line per epoch) and checkpoint.bin (an interrupted run resumes from it).
// `compare` averages result files per method and prints the per-room table; --picture draws
// it as an SVG bar chart.
#include <CLI/CLI.hpp>

#include <cmath>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/envs/umaze_goals.hpp>
#include <gofresh/envs/umaze_graph_quality.hpp>
#include <gofresh/reachability/node_query.hpp>

#include "harness/cli.hpp"
#include "harness/maze_pictures.hpp"
#include "harness/pipeline.hpp"

namespace {

namespace fs = std::filesystem;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::examples::Method;
using gofresh::examples::Preset;
using nlohmann::json;

// The settings that measured best on the U-maze (examples/README.md), where they
// depart from the reference's.
Preset with_best_settings(Preset p) {
  // The RNet term spread over the last units before the goal (sigmoid(logit / 4)) and weighted
  // as the reference weights the pusher's (c w = 1): the reference's maze term pays for the
  // heading and hardly for the last two units, which success counts.
  p.reward_temperature = 4.0;
  p.rnet_weight = 10.0;
  // The reference's alpha 0.05 is too large an entropy bonus for this budget.
  p.sac_alpha = 0.01;
  // Standardised inputs and goals as offsets: raw positions of up to 26 units saturate the
  // heads' first Tanh, and relative goals carry short-range skill from one place to the next.
  p.normalize_observations = true;
  p.relative_goal_dims = 2;
  return p;
}

// paper: the reference's maze settings (the paper's appendix tables), reward, inputs and all.
// small: the paper's dataset and RNet budget (the graph needs them: with a tenth of the data and a
// fifth of the RNet updates some seeds give edges through walls), a policy budget for 2 cores
// (120k updates at batch 256 instead of 1M at batch 2048) and the best settings. tiny: a smoke
// run with the best settings.
Preset preset(const std::string& name) {
  // The graph scans every state and transition (the reference subsamples 1% of each).
  const gofresh::GraphBuilderConfig graph{.capacity = 1000};
  if (name == "paper")
    return {.episodes = 10000,
            .length = 1000,
            .rnet = {.lr = 1e-3, .epochs = 100, .train_pairs = 500000, .val_pairs = 100000},
            .graph = graph,
            .trainer = {.epochs = 1001,
                        .updates_per_epoch = 1000,
                        .batch_size = 2048,
                        .eval_interval = 10},
            .buffer_capacity = 1000000,
            .eval_episodes = 500};
  if (name == "small")
    return with_best_settings(
        {.episodes = 10000,
         .length = 1000,
         .rnet = {.lr = 1e-3, .epochs = 100, .train_pairs = 500000, .val_pairs = 100000},
         .graph = graph,
         .trainer =
             {.epochs = 120, .updates_per_epoch = 1000, .batch_size = 256, .eval_interval = 20},
         .buffer_capacity = 1000000,
         .eval_episodes = 500});
  return with_best_settings(
      {.episodes = 100,
       .length = 200,
       .rnet = {.lr = 1e-3, .epochs = 2, .train_pairs = 20000, .val_pairs = 5000},
       .graph = graph,
       .trainer = {.epochs = 2, .updates_per_epoch = 20, .batch_size = 256, .eval_interval = 1},
       .buffer_capacity = 20000,
       .eval_episodes = 50});
}

// Graph quality against the room-aware oracle distance: edges through walls, hops from the
// start room.
json graph_quality(const gofresh::ReachabilityGraph& graph, const gofresh::EpisodeDataset&) {
  const auto q = gofresh::envs::umaze_graph_quality(graph);
  json j = gofresh::examples::graph_quality_json(q.oracle, gofresh::envs::kUMazeFarEdgeDistance);
  j["non_adjacent_room_edges"] = q.non_adjacent_room_edges;
  j["nodes_per_room"] = q.nodes_per_room;
  j["median_hops_from_start_room"] = q.median_hops_from_start_room;
  const auto& h = q.median_hops_from_start_room;
  gofresh::examples::print_graph_quality(
      "umaze", j,
      gofresh::cat(", ", q.non_adjacent_room_edges,
                   " between rooms a wall separates; median hops from room 1 to rooms 1-4: ", h[0],
                   " / ", h[1], " / ", h[2], " / ", h[3]));
  return j;
}

// The graph over the maze, and rewards toward a goal in room 4 (Figure 3 b, c), with unit
// weight and scale: RNet only, sigmoid(R(s -> g)) - 1; graph, -d_g(s, g) + that.
void pictures(const fs::path& out, const gofresh::ReachabilityGraph& graph,
              const gofresh::FoldedRNet<float>& folded, json& results) {
  gofresh::examples::draw_graph_svg(out / "graph.svg", graph);
  const gofresh::envs::Point2 goal{20, -4};
  const Matrix<float> goal_obs =
      gofresh::envs::PointUMaze::observation_of<float>({goal.x, goal.y, 0});
  const Matrix<float> goal_emb = folded.embed(goal_obs);
  const gofresh::NodeQuery<gofresh::FoldedRNet<float>> query(folded, graph.node_embeddings());
  gofresh::RowVector<float> scratch;
  const gofresh::Vertex goal_node = static_cast<gofresh::Vertex>(
      query.best(goal_emb.col(0), gofresh::Direction::kIn, scratch).first);
  auto embed_at = [&](double x, double y) {
    return Matrix<float>(folded.embed(gofresh::envs::PointUMaze::observation_of<float>({x, y, 0})));
  };
  auto rnet_term = [&](const Matrix<float>& e) {
    const double logit = folded.logits(e, goal_emb)(0);
    return 1.0 / (1.0 + std::exp(-logit)) - 1.0;
  };
  gofresh::examples::draw_heatmap_svg(
      out / "reward_rnet.svg", "RNet-only reward toward the goal", goal,
      [&](double x, double y) { return rnet_term(embed_at(x, y)); });
  gofresh::examples::draw_heatmap_svg(
      out / "reward_graph.svg", "graph reward toward the goal", goal, [&](double x, double y) {
        const Matrix<float> e = embed_at(x, y);  // one embedding serves both terms
        const gofresh::Vertex from = static_cast<gofresh::Vertex>(
            query.best(e.col(0), gofresh::Direction::kOut, scratch).first);
        return -static_cast<double>(graph.paths.hops(from, goal_node)) + rnet_term(e);
      });
  results["graph"]["pictures"] = {"graph.svg", "reward_rnet.svg", "reward_graph.svg"};
}

// One episode toward a goal in room 4 with and without the planner: the paths driven and the
// waypoints (DIR/<method>/planner.svg).
void planner_pictures(const fs::path& dir,
                      const gofresh::GraphPlanner<gofresh::FoldedRNet<float>>& planner,
                      const gofresh::examples::BatchPolicy& policy, json& results) {
  using gofresh::envs::Point2;
  const gofresh::envs::MazeGoal goal{{20, -4, 0}, 4};
  std::vector<gofresh::examples::EpisodeTrace> traces;
  for (const bool plan : {false, true}) {
    gofresh::envs::UMazeGoalEnv env({goal});
    gofresh::Rng rng(7);
    env.reset(rng, 0);
    auto ep = planner.start(env.goal_observation());
    gofresh::examples::EpisodeTrace trace{
        plan ? "with the planner" : "goal only", plan ? "#1f77b4" : "#ff7f0e", {}, {}};
    gofresh::Vertex last = -1;
    for (Index t = 0; t < env.max_steps(); ++t) {
      const gofresh::Vector<float> obs = env.observation();
      trace.path.push_back({obs(0), obs(1)});
      const gofresh::Vector<float> target =
          plan ? planner.goal_for(ep, obs) : env.goal_observation();
      if (plan && ep.waypoint >= 0 && ep.waypoint != last) {
        const auto& w = planner.graph().graph.node(ep.waypoint).observation;
        trace.waypoints.push_back({w(0), w(1)});
        last = ep.waypoint;
      }
      env.step(gofresh::Vector<float>(policy(Matrix<float>(obs), Matrix<float>(target)).col(0)));
    }
    const gofresh::Vector<float> obs = env.observation();
    trace.path.push_back({obs(0), obs(1)});
    trace.label +=
        gofresh::cat(": final distance ", gofresh::examples::detail::significant(env.distance()));
    traces.push_back(std::move(trace));
  }
  gofresh::examples::draw_episodes_svg(dir / "planner.svg", "toward a goal in room 4",
                                       {goal.pose.x, goal.pose.y}, traces);
  results["planner_pictures"] = {"planner.svg"};
}

}  // namespace

int main(int argc, char** argv) {
  const gofresh::examples::EnvironmentSpec<gofresh::envs::UMazeGoalEnv> spec{
      .program = "umaze",
      .groups_key = "rooms",
      .group_label = "room",
      .rnet = gofresh::envs::umaze_rnet_config(),
      .tau_reach = 5,
      .preset = preset,
      // The reference's "ours" and "baseline" settings (conf/exp/maze_ours.yaml and
      // maze_baseline.yaml of facebookresearch/go-fresh).
      .hyper = {.ours_sac = {.gamma = 0.9, .alpha = 0.05, .lr = 3e-4},
                .ours = {.reward_scale = 0.1, .rnet_weight = 1.0},
                .baseline_sac = {.gamma = 0.99, .alpha = 0.01, .lr = 1e-4},
                .baseline = {.reward_scale = 1.0}},
      .generate =
          [](const Preset& p, std::uint64_t seed) {
            return gofresh::envs::generate_umaze_dataset(
                {.episodes = p.episodes, .length = p.length, .seed = seed});
          },
      .check_data = {},
      .oracle_distance =
          [](const gofresh::EpisodeDataset& data, Index s, Index g) {
            const auto a = data.observation(s), b = data.observation(g);
            return gofresh::envs::UMaze::oracle_distance({a(0), a(1)}, {b(0), b(1)});
          },
      .graph_quality = graph_quality,
      .planner_pictures = planner_pictures,
      .pictures = pictures,
      .report = {}};
  return gofresh::examples::pipeline_main(
      argc, argv, "GO-FRESH on the point-mass U-maze",
      "evaluation goals: CSV with a header and columns x, y and optionally ori", spec,
      [](const gofresh::examples::PipelineOptions& o) {
        // The evaluation goals: a file, or the built-in set (500 valid poses, the same for
        // every run so that methods and seeds are compared on the same goals).
        gofresh::Rng goal_rng(20221215);
        return gofresh::envs::UMazeGoalEnv(
            o.eval_goals.empty() ? gofresh::envs::UMaze::make_eval_goals(500, goal_rng)
                                 : gofresh::envs::read_umaze_goals(o.eval_goals));
      });
}

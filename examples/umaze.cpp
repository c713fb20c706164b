// umaze: the GO-FRESH pipeline on the point-mass U-maze.
//
//   umaze [--method gofresh|her|heru|am|rnet-only|undirected] [--preset tiny|small|paper]
//         [--data DIR | --episodes N --length T] [--seed S] [--threads K] [--out DIR]
//         [--eval-goals FILE] [--epochs E] [--stop-after rnet|graph|policy]
//   umaze compare RESULTS.json... [--picture FILE]
//
// Stages: the dataset (generated, or loaded with --data), the reachability network, the graph
// memory, offline SAC on relabeled data, and evaluation in the maze. The trained RNet
// (DIR/rnet.bin) and the graph (DIR/graph.bin) are reused by later runs with the same inputs
// (DIR/rnet.json and DIR/graph.json record what they were made from), so a second method
// reuses them; the undirected ablation has its own (DIR/rnet-symmetric.bin,
// DIR/graph-undirected.bin). The graph is also exported as DIR/graph.npz and drawn in
// DIR/graph.svg with the reward heatmaps of the paper's Figure 3 toward a goal in room 4
// (DIR/reward_rnet.svg, DIR/reward_graph.svg). Each method writes DIR/<method>/results.json,
// metrics.jsonl (one line per epoch) and checkpoint.bin (an interrupted run resumes from it).
// `compare` averages result files per method and prints the per-room table; --picture draws
// it as an SVG bar chart.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/envs/umaze_goals.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <gofresh/reachability/node_query.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.hpp"
#include "compare.hpp"
#include "maze_pictures.hpp"
#include "policy_stage.hpp"

namespace {

namespace fs = std::filesystem;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::examples::Method;
using nlohmann::json;

struct Preset {
  Index episodes;
  Index length;
  gofresh::RNetTrainerConfig rnet;
  gofresh::GraphBuilderConfig graph;
  gofresh::OfflineTrainerConfig trainer;
  Index buffer_capacity;
  Index eval_episodes;
};

// paper: the reference's maze settings (gofresh-reference.md section 3.3). small: a reduced
// budget for 2 cores: a tenth of the dataset, 200k updates at batch 256 instead of 1M at
// batch 2048 (about 20 minutes of policy training per method). tiny: a smoke run.
Preset preset(const std::string& name) {
  // The graph scans every state and transition (the reference subsamples 1% of each).
  const gofresh::GraphBuilderConfig graph{.capacity = 1000};
  if (name == "paper")
    return {10000,
            1000,
            {.lr = 1e-3, .epochs = 100, .train_pairs = 500000, .val_pairs = 100000},
            graph,
            {.epochs = 1001, .updates_per_epoch = 1000, .batch_size = 2048, .eval_interval = 10},
            1000000,
            500};
  if (name == "small")
    return {1000,
            1000,
            {.lr = 1e-3, .epochs = 20, .train_pairs = 250000, .val_pairs = 50000},
            graph,
            {.epochs = 200, .updates_per_epoch = 1000, .batch_size = 256, .eval_interval = 20},
            1000000,
            500};
  return {100,
          200,
          {.lr = 1e-3, .epochs = 2, .train_pairs = 20000, .val_pairs = 5000},
          graph,
          {.epochs = 2, .updates_per_epoch = 20, .batch_size = 256, .eval_interval = 1},
          20000,
          50};
}

// The reference's maze hyper-parameters: "ours" (GO-FRESH and its ablations) and "baseline"
// (HER, HERu, AM), gofresh-reference.md section 3.3.
gofresh::examples::PolicySettings policy_settings(Method method, const Preset& p) {
  gofresh::examples::PolicySettings s;
  s.trainer = p.trainer;
  s.buffer_capacity = p.buffer_capacity;
  s.eval = {.episodes = p.eval_episodes};
  if (gofresh::examples::uses_rnet(method)) {
    s.sac = {.gamma = 0.9, .alpha = 0.05, .lr = 3e-4};
    s.gofresh = {.reward_scale = 0.1, .rnet_weight = 1.0};
    if (method == Method::kRNetOnly)
      s.gofresh = {.reward = gofresh::GoFreshReward::kRNetOnly,
                   .reward_scale = 0.1,
                   .subgoals = false,
                   .edges = false};
  } else {
    s.sac = {.gamma = 0.99, .alpha = 0.01, .lr = 1e-4};
    s.hindsight = {.reward_scale = 1.0};
  }
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int compare(const std::vector<std::string>& files, const std::string& picture) {
  const auto summaries = gofresh::examples::summarize_results(files, "rooms");
  std::printf("%s", gofresh::examples::results_table(summaries, "room").c_str());
  if (!picture.empty()) {
    gofresh::examples::draw_comparison_svg(picture, summaries, "room");
    std::fprintf(stderr, "umaze: wrote %s\n", picture.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return gofresh::examples::run_main("umaze", [&] {
    CLI::App app{"GO-FRESH on the point-mass U-maze"};
    std::string preset_name = "small";
    std::string method_name = "gofresh";
    std::string data_dir;
    std::string eval_goals;
    std::optional<Index> episodes, length, rnet_epochs, policy_epochs;
    std::uint64_t seed = 0;
    int threads = gofresh::num_threads();
    std::string out = "out/umaze";
    std::string stop_after = "policy";
    app.add_option("--method", method_name, "policy learning method")
        ->check(CLI::IsMember(gofresh::examples::method_names()));
    app.add_option("--preset", preset_name, "budget")
        ->check(CLI::IsMember({"tiny", "small", "paper"}));
    app.add_option("--data", data_dir, "load this dataset instead of generating one");
    app.add_option("--episodes", episodes, "episodes to generate")->check(CLI::PositiveNumber);
    app.add_option("--length", length, "steps per generated episode")->check(CLI::PositiveNumber);
    app.add_option("--rnet-epochs", rnet_epochs, "override the preset's RNet epochs")
        ->check(CLI::PositiveNumber);
    app.add_option("--epochs", policy_epochs, "override the preset's policy epochs")
        ->check(CLI::PositiveNumber);
    app.add_option("--eval-goals", eval_goals,
                   "evaluation goals: CSV with a header and columns x, y and optionally ori");
    app.add_option("--seed", seed, "random seed");
    app.add_option("--threads", threads, "worker threads")->check(CLI::PositiveNumber);
    app.add_option("--out", out, "output directory");
    app.add_option("--stop-after", stop_after, "last stage to run")
        ->check(CLI::IsMember({"rnet", "graph", "policy"}));
    auto* cmp = app.add_subcommand("compare", "tabulate and draw result files of several runs");
    std::vector<std::string> compare_files;
    std::string picture;
    cmp->add_option("results", compare_files, "results.json files")->required();
    cmp->add_option("--picture", picture, "write a bar chart of success per room (SVG)");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    if (cmp->parsed()) return compare(compare_files, picture);
    gofresh::set_num_threads(threads);
    const Method method = gofresh::examples::parse_method(method_name);
    Preset p = preset(preset_name);
    if (episodes) p.episodes = *episodes;
    if (length) p.length = *length;
    if (rnet_epochs) p.rnet.epochs = *rnet_epochs;
    if (policy_epochs) p.trainer.epochs = *policy_epochs;
    p.rnet.seed = seed;
    // The evaluation goals: a file, or the built-in set (500 valid poses, the same for every
    // run so that methods and seeds are compared on the same goals).
    gofresh::Rng goal_rng(20221215);
    const std::vector<gofresh::envs::MazeGoal> goals =
        eval_goals.empty() ? gofresh::envs::UMaze::make_eval_goals(500, goal_rng)
                           : gofresh::envs::read_umaze_goals(eval_goals);
    const gofresh::envs::UMazeGoalEnv env(goals);
    fs::create_directories(out);
    json results;
    results["config"] = {{"preset", preset_name}, {"method", method_name},
                         {"seed", seed},          {"threads", threads},
                         {"data", data_dir},      {"episodes", p.episodes},
                         {"length", p.length},    {"eval_goals", eval_goals}};
    const fs::path method_dir = fs::path(out) / method_name;
    const fs::path results_path =
        stop_after == "policy" ? method_dir / "results.json" : fs::path(out) / "results.json";
    auto finish = [&] {
      fs::create_directories(results_path.parent_path());
      gofresh::examples::write_json(results_path, results);
      std::fprintf(stderr, "umaze: wrote %s\n", results_path.c_str());
      return 0;
    };

    // Stage 1: the dataset.
    auto start = std::chrono::steady_clock::now();
    const gofresh::EpisodeDataset data =
        data_dir.empty() ? gofresh::envs::generate_umaze_dataset(
                               {.episodes = p.episodes, .length = p.length, .seed = seed})
                         : gofresh::io::load_dataset(data_dir);
    if (data.obs_dim() != gofresh::envs::PointUMaze::kObsDim ||
        data.act_dim() != gofresh::envs::PointUMaze::kActDim)
      throw gofresh::IoError(gofresh::cat(data_dir, ": observations have ", data.obs_dim(),
                                          " dimensions and actions ", data.act_dim(),
                                          ", the maze has 7 and 2"));
    results["dataset"] = {{"episodes", data.num_episodes()},
                          {"transitions", data.num_transitions()},
                          {"seconds", seconds_since(start)}};
    std::fprintf(stderr, "umaze: dataset of %lld episodes, %lld transitions (%.1f s)\n",
                 static_cast<long long>(data.num_episodes()),
                 static_cast<long long>(data.num_transitions()), seconds_since(start));

    const gofresh::examples::PolicySettings settings = policy_settings(method, p);
    json run_config = results["config"];
    run_config.erase("threads");  // results do not depend on it
    const json policy_key = {{"config", run_config},
                             {"settings", gofresh::examples::settings_json(settings)},
                             {"eval_goals_count", goals.size()}};
    if (!gofresh::examples::uses_rnet(method)) {
      if (stop_after == "policy") {
        const json r = gofresh::examples::run_policy_stage<gofresh::envs::UMazeGoalEnv,
                                                           gofresh::FoldedRNet<float>>(
            "umaze", method_dir, method, data, env, nullptr, nullptr, nullptr, settings, "rooms",
            policy_key, seed);
        results.update(r);
      }
      finish();
      if (stop_after == "policy")
        std::printf("%s", gofresh::examples::results_table(gofresh::examples::summarize_results(
                                                               {results_path.string()}, "rooms"),
                                                           "room")
                              .c_str());
      return 0;
    }

    // Stage 2: the RNet, reused when trained before on the same data and settings.
    start = std::chrono::steady_clock::now();
    const bool directed = method != Method::kUndirected;
    const gofresh::PairSamplerConfig sampler_config{.tau_reach = 5, .symmetric = !directed};
    const std::string suffix = directed ? "" : "-symmetric";
    json rnet_key = {{"data", data_dir.empty() ? json(results["config"]) : json(data_dir)},
                     {"seed", seed},
                     {"tau_reach", sampler_config.tau_reach},
                     {"epochs", p.rnet.epochs},
                     {"train_pairs", p.rnet.train_pairs},
                     {"lr", p.rnet.lr}};
    rnet_key["data"].erase("method");
    rnet_key["data"].erase("threads");
    rnet_key["data"].erase("eval_goals");
    if (!directed) rnet_key["symmetric"] = true;
    const fs::path rnet_path = fs::path(out) / ("rnet" + suffix + ".bin");
    const fs::path rnet_meta = fs::path(out) / ("rnet" + suffix + ".json");
    json rnet_json;
    gofresh::SiameseRNet<float> rnet;
    if (fs::exists(rnet_path) && fs::exists(rnet_meta) &&
        (rnet_json = json::parse(gofresh::read_file(rnet_meta)), rnet_json["key"] == rnet_key)) {
      rnet = gofresh::load_rnet<float>(rnet_path);
      rnet_json["cached"] = true;
      std::fprintf(stderr, "umaze: reusing %s\n", rnet_path.c_str());
    } else {
      gofresh::Rng rng(seed);
      rnet = gofresh::SiameseRNet<float>(gofresh::RNetConfig::maze(), rng);
      const gofresh::PairSampler sampler(data, sampler_config);
      json epochs = json::array();
      gofresh::train_rnet(rnet, data, sampler, p.rnet, [&](const gofresh::RNetEpoch& m) {
        epochs.push_back({{"epoch", m.epoch},
                          {"train_loss", m.train_loss},
                          {"val_loss", m.val_loss},
                          {"val_accuracy", m.val_accuracy},
                          {"seconds", m.seconds}});
        std::fprintf(stderr,
                     "umaze: rnet epoch %lld/%lld  train loss %.4f  val loss %.4f  val acc %.4f\n",
                     static_cast<long long>(m.epoch + 1), static_cast<long long>(p.rnet.epochs),
                     m.train_loss, m.val_loss, m.val_accuracy);
      });
      gofresh::save_rnet(rnet_path, rnet);
      rnet_json = {{"key", rnet_key}, {"epochs", epochs}, {"seconds", seconds_since(start)}};
      gofresh::examples::write_json(rnet_meta, rnet_json);
      rnet_json["cached"] = false;
    }
    rnet_json.erase("key");
    rnet_json["model"] = rnet_path.string();
    results["rnet"] = rnet_json;
    if (stop_after == "rnet") return finish();

    // Stage 3: the graph memory.
    start = std::chrono::steady_clock::now();
    const gofresh::FoldedRNet<float> folded = rnet.fold();
    p.graph.directed = directed;
    const json graph_key = {{"rnet", rnet_key},
                            {"capacity", p.graph.capacity},
                            {"node_ratio", p.graph.node_ratio},
                            {"edge_ratio", p.graph.edge_ratio},
                            {"directed", directed}};
    const std::string graph_suffix = directed ? "" : "-undirected";
    const fs::path graph_path = fs::path(out) / ("graph" + graph_suffix + ".bin");
    const fs::path graph_meta = fs::path(out) / ("graph" + graph_suffix + ".json");
    gofresh::ReachabilityGraph graph;
    bool graph_cached = false;
    if (fs::exists(graph_path) && fs::exists(graph_meta) &&
        json::parse(gofresh::read_file(graph_meta))["key"] == graph_key) {
      graph = gofresh::load_graph(graph_path);
      graph_cached = true;
      std::fprintf(stderr, "umaze: reusing %s\n", graph_path.c_str());
    } else {
      p.graph.seed = seed;
      graph = gofresh::build_graph(folded, data, p.graph, [](const std::string& line) {
        std::fprintf(stderr, "umaze: graph: %s\n", line.c_str());
      });
      gofresh::save_graph(graph_path, graph);
      gofresh::examples::write_json(graph_meta, {{"key", graph_key}});
    }
    gofresh::export_graph_npz(fs::path(out) / ("graph" + graph_suffix + ".npz"), graph);
    const auto& st = graph.stats;
    results["graph"] = {{"num_nodes", graph.num_nodes()},
                        {"num_edges", graph.graph.num_edges()},
                        {"directed", directed},
                        {"states_scanned", st.states_scanned},
                        {"nodes_replaced", st.nodes_replaced},
                        {"transitions_used", st.transitions_used},
                        {"components_before_connection", st.components_before_connection},
                        {"connecting_edges", st.connecting_edges},
                        {"seconds", st.seconds_total()},
                        {"seconds_embed", st.seconds_embed},
                        {"seconds_nodes", st.seconds_nodes},
                        {"seconds_nearest", st.seconds_nearest},
                        {"seconds_edges", st.seconds_edges},
                        {"seconds_connect", st.seconds_connect},
                        {"seconds_paths", st.seconds_paths},
                        {"cached", graph_cached},
                        {"file", graph_path.string()}};

    // Pictures: the graph, and rewards toward a goal in room 4 (Figure 3 b, c), with unit
    // weight and scale: RNet only, sigmoid(R(s -> g)) - 1; graph, -d_g(s, g) + that.
    if (directed) {
      gofresh::examples::draw_graph_svg(fs::path(out) / "graph.svg", graph);
      const gofresh::envs::Point2 goal{20, -4};
      const Matrix<float> goal_obs =
          gofresh::envs::PointUMaze::observation_of<float>({goal.x, goal.y, 0});
      const Matrix<float> goal_emb = folded.embed(goal_obs);
      const gofresh::NodeQuery<gofresh::FoldedRNet<float>> query(folded, graph.node_embeddings());
      gofresh::RowVector<float> scratch;
      const gofresh::Vertex goal_node = static_cast<gofresh::Vertex>(
          query.best(goal_emb.col(0), gofresh::Direction::kIn, scratch).first);
      auto embed_at = [&](double x, double y) {
        return Matrix<float>(
            folded.embed(gofresh::envs::PointUMaze::observation_of<float>({x, y, 0})));
      };
      auto rnet_term = [&](const Matrix<float>& e) {
        const double logit = folded.logits(e, goal_emb)(0);
        return 1.0 / (1.0 + std::exp(-logit)) - 1.0;
      };
      gofresh::examples::draw_heatmap_svg(
          fs::path(out) / "reward_rnet.svg", "RNet-only reward toward the goal", goal,
          [&](double x, double y) { return rnet_term(embed_at(x, y)); });
      gofresh::examples::draw_heatmap_svg(
          fs::path(out) / "reward_graph.svg", "graph reward toward the goal", goal,
          [&](double x, double y) {
            const Matrix<float> e = embed_at(x, y);  // one embedding serves both terms
            const gofresh::Vertex from = static_cast<gofresh::Vertex>(
                query.best(e.col(0), gofresh::Direction::kOut, scratch).first);
            return -static_cast<double>(graph.paths.hops(from, goal_node)) + rnet_term(e);
          });
      results["graph"]["pictures"] = {"graph.svg", "reward_rnet.svg", "reward_graph.svg"};
    }
    std::fprintf(stderr, "umaze: graph of %d nodes, %lld edges (%.1f s)\n", graph.num_nodes(),
                 static_cast<long long>(graph.graph.num_edges()), seconds_since(start));
    if (stop_after == "graph") return finish();

    // Stage 4: offline SAC on GO-FRESH relabeled data, then evaluation.
    const Matrix<float> embeddings = gofresh::embed_states(folded, data);
    results.update(gofresh::examples::run_policy_stage("umaze", method_dir, method, data, env,
                                                       &graph, &folded, &embeddings, settings,
                                                       "rooms", policy_key, seed));
    finish();
    std::printf("%s",
                gofresh::examples::results_table(
                    gofresh::examples::summarize_results({results_path.string()}, "rooms"), "room")
                    .c_str());
    return 0;
  });
}

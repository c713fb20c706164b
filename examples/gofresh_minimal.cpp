// gofresh_minimal: the whole GO-FRESH pipeline on the U-maze in straight library calls.
//
//   gofresh_minimal [EPISODES [RNET_EPOCHS [POLICY_EPOCHS]]]   (defaults 1000 20 50)
//
// Reward-free random-action data -> reachability network (RNet) -> folded RNet -> graph
// memory -> GO-FRESH relabeler (graph + RNet rewards, sub-goals, edges) -> offline SAC ->
// evaluation on goals in all four rooms, per room. The `umaze` program runs the same pipeline
// with caching, checkpoints, baselines and pictures.
#include <gofresh/gofresh.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>

int main(int argc, char** argv) try {
  using namespace gofresh;
  const Index episodes = argc > 1 ? std::atol(argv[1]) : 1000;
  const Index rnet_epochs = argc > 2 ? std::atol(argv[2]) : 20;
  const Index policy_epochs = argc > 3 ? std::atol(argv[3]) : 50;
  const std::uint64_t seed = 0;

  // 1. Offline data: random actions from random starts, no rewards.
  const EpisodeDataset data =
      envs::generate_umaze_dataset({.episodes = episodes, .length = 1000, .seed = seed});
  std::printf("dataset: %lld transitions\n", static_cast<long long>(data.num_transitions()));

  // 2. The reachability network: is s' within 5 steps of s? Learned from the trajectories.
  Rng rng(seed);
  SiameseRNet<float> rnet(envs::umaze_rnet_config(), rng);
  const PairSampler pairs(data, {.tau_reach = 5});
  const auto history =
      train_rnet(rnet, data, pairs, {.epochs = rnet_epochs, .train_pairs = 250000, .seed = seed});
  std::printf("rnet: validation accuracy %.3f\n", history.back().val_accuracy);
  const FoldedRNet<float> model = rnet.fold();  // BatchNorm folded: the fast inference form

  // 3. The graph memory: novel states become nodes, transitions become edges.
  const ReachabilityGraph graph = build_graph(model, data, {.capacity = 1000, .seed = seed});
  const auto quality = envs::umaze_graph_quality(graph);
  std::printf("graph: %d nodes, %lld edges, %lld through walls, hops vs distance %.3f\n",
              graph.num_nodes(), static_cast<long long>(graph.num_edges()),
              static_cast<long long>(quality.non_adjacent_room_edges),
              quality.oracle.rank_correlation);

  // 4. GO-FRESH relabeling: rewards from graph distances and the RNet, with sub-goal and
  //    edge augmentation.
  const Matrix<float> embeddings = embed_states(model, data);
  GoFreshRelabeler relabeler(data, graph, model, embeddings,
                             {.reward_scale = 0.1, .rnet_weight = 1.0});

  // 5. Offline SAC with the paper's goal-conditioned networks.
  const GoalNetworkConfig nets{.obs_dim = data.obs_dim(), .act_dim = data.act_dim()};
  SAC agent(GaussianActor<float>(nets, rng), TwinCritic<float>(nets, rng),
            {.gamma = 0.9, .alpha = 0.05, .lr = 3e-4, .seed = seed});
  ReplayBuffer buffer(data, 1'000'000);
  OfflineTrainer trainer(agent, relabeler, buffer,
                         {.epochs = policy_epochs,
                          .updates_per_epoch = 1000,
                          .batch_size = 256,
                          .eval_interval = 0,
                          .seed = seed});

  // 6. Evaluation: 500 goals over the four rooms, start in room 1, 100 steps.
  Rng goal_rng(20221215);
  const envs::UMazeGoalEnv env(envs::UMaze::make_eval_goals(500, goal_rng));
  auto evaluate_agent = [&](auto& a) {
    return evaluate(
        env, [&](const Matrix<float>& obs, const Matrix<float>& goal) { return a.act(obs, goal); },
        {.episodes = 500, .seed = seed});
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
  std::fprintf(stderr, "gofresh_minimal: error: %s\n", e.what());
  return 1;
}

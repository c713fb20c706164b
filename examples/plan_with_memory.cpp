// plan_with_memory: ask a graph memory about states it has never seen, and plan with it.
//
//   plan_with_memory [EPISODES [RNET_EPOCHS]]   (defaults 200 5)
//
// MemoryQuery finds the nodes of new observations (by the rule the memory was built with) and
// the shortest path between them; GraphPlanner hands a policy the waypoint to head for at each
// step, the goal itself once it is near.
#include <gofresh/gofresh.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>

int main(int argc, char** argv) try {
  using namespace gofresh;
  const Index episodes = argc > 1 ? std::atol(argv[1]) : 200;
  const Index rnet_epochs = argc > 2 ? std::atol(argv[2]) : 5;

  const EpisodeDataset data =
      envs::generate_umaze_dataset({.episodes = episodes, .length = 500, .seed = 0});
  Rng rng(0);
  SiameseRNet<float> rnet(envs::umaze_rnet_config(), rng);
  (void)train_rnet(rnet, data, PairSampler(data, {.tau_reach = 5}),
                   {.epochs = rnet_epochs, .train_pairs = 100000, .val_pairs = 10000});
  const FoldedRNet<float> model = rnet.fold();
  const ReachabilityGraph memory = build_graph(model, data, {.capacity = 1000});

  // From the start in room 1 to a goal in room 4, across the maze.
  const Vector<float> start = envs::PointUMaze::observation_of<float>({0, 0, 0}).col(0);
  const Vector<float> goal = envs::PointUMaze::observation_of<float>({20, -4, 0}).col(0);
  const MemoryQuery query(memory, model);
  const StateNodes from = query.nodes_of(start), to = query.nodes_of(goal);
  const std::vector<Vertex> path = query.path(start, goal);
  std::printf("start -> node %d, goal <- node %d, %zu nodes on the path:\n", from.out, to.in,
              path.size());
  for (const Vertex v : path) {
    const auto& o = memory.node(v).observation;
    std::printf("  node %d at (%.1f, %.1f)\n", v, static_cast<double>(o(0)),
                static_cast<double>(o(1)));
  }

  // The planner's first waypoint toward the goal, and where it would hand the goal itself.
  const GraphPlanner planner(memory, model, {.patience = 10});
  const PlannerWaypoint first = planner.waypoint(start, goal);
  std::printf("first waypoint: node %d at (%.1f, %.1f)\n", first.node,
              static_cast<double>(first.target(0)), static_cast<double>(first.target(1)));
  const PlannerWaypoint near = planner.waypoint(goal, goal);
  std::printf("at the goal the planner hands the goal itself: %s\n", near.node < 0 ? "yes" : "no");
  return path.empty() ? 1 : 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "plan_with_memory: error: %s\n", e.what());
  return 1;
}

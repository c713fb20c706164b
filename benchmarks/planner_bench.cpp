// GraphPlanner and MemoryQuery cost: the goal to condition the policy on, for one state (a
// robot's control loop) and for a batch of 500 (lockstep evaluation), and the memory's queries
// for live states (nearest nodes, hops, path, a fresh episode's waypoint), on memories of 1,000
// and 10,000 nodes of the U-maze with the maze RNet. Each state is a new observation of a
// running episode (its NN_out, reach tests and path), so the numbers are the per-step cost.
#include <benchmark/benchmark.h>

#include <gofresh/graph/memory_query.hpp>
#include <gofresh/graph/planner.hpp>

#include <algorithm>
#include <map>
#include <utility>

#include "graph_fixtures.hpp"

namespace {

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Vertex;

// A memory of `n` nodes spread over the dataset's states, each linked both ways to its 6
// nearest nodes in (x, y): the planner's cost does not depend on how the edges were made.
const gofresh::ReachabilityGraph& memory(Index n) {
  static std::map<Index, gofresh::ReachabilityGraph> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const auto& data = gofresh::bench::umaze_dataset(300 * 1001);
  const Matrix<float>& emb = gofresh::bench::umaze_embeddings(300 * 1001);
  std::vector<gofresh::MemoryNode> nodes(static_cast<std::size_t>(n));
  const Index step = data.num_states() / n;
  for (Index k = 0; k < n; ++k) {
    auto& node = nodes[static_cast<std::size_t>(k)];
    node.state = k * step;
    node.observation = data.observation(node.state);
    node.embedding = emb.col(node.state);
  }
  std::vector<std::pair<Vertex, Vertex>> edges;
  std::vector<std::pair<float, Vertex>> near(static_cast<std::size_t>(n));
  for (Vertex u = 0; u < n; ++u) {
    for (Vertex v = 0; v < n; ++v)
      near[static_cast<std::size_t>(v)] = {(nodes[static_cast<std::size_t>(u)].observation.head(2) -
                                            nodes[static_cast<std::size_t>(v)].observation.head(2))
                                               .squaredNorm(),
                                           v};
    std::partial_sort(near.begin(), near.begin() + 7, near.end());
    for (std::size_t j = 1; j < 7; ++j) {
      edges.emplace_back(u, near[j].second);
      edges.emplace_back(near[j].second, u);
    }
  }
  gofresh::ReachabilityGraph g;
  g.graph = gofresh::Graph<gofresh::MemoryNode, gofresh::CSRGraph>(
      std::move(nodes), gofresh::CSRGraph(static_cast<Vertex>(n), std::move(edges)));
  g.paths = gofresh::ShortestPaths<gofresh::ReachabilityGraph::Hop>(g.graph.topology());
  return cache.emplace(n, std::move(g)).first->second;
}

// Observations and goals: consecutive states of dataset episodes as the states of running
// episodes, goals drawn from far-away states.
struct Queries {
  Matrix<float> obs, goals;
};
Queries queries(Index count) {
  const auto& data = gofresh::bench::umaze_dataset(300 * 1001);
  Queries q{Matrix<float>(data.obs_dim(), count), Matrix<float>(data.obs_dim(), count)};
  for (Index k = 0; k < count; ++k) {
    q.obs.col(k) = data.observation(k * 577 % data.num_states());
    q.goals.col(k) = data.observation((k * 577 + data.num_states() / 2) % data.num_states());
  }
  return q;
}

void BM_PlannerSingleState(benchmark::State& state) {
  gofresh::set_num_threads(1);
  const auto& g = memory(state.range(0));
  const gofresh::GraphPlanner planner(g, gofresh::bench::maze_rnet());
  const Queries q = queries(256);
  std::vector<gofresh::PlannerEpisode> episodes;
  for (Index k = 0; k < q.goals.cols(); ++k)
    episodes.push_back(planner.start(gofresh::Vector<float>(q.goals.col(k))));
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.goal_for(episodes[static_cast<std::size_t>(k)],
                                              gofresh::Vector<float>(q.obs.col(k))));
    k = (k + 1) % q.obs.cols();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlannerSingleState)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_PlannerBatch500(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(1)));
  const auto& g = memory(state.range(0));
  const gofresh::GraphPlanner planner(g, gofresh::bench::maze_rnet());
  const Queries q = queries(500);
  std::vector<gofresh::PlannerEpisode> episodes;
  for (Index k = 0; k < q.goals.cols(); ++k)
    episodes.push_back(planner.start(gofresh::Vector<float>(q.goals.col(k))));
  for (auto _ : state) benchmark::DoNotOptimize(planner.goals_for(episodes, q.obs));
  state.SetItemsProcessed(state.iterations() * q.obs.cols());
}
BENCHMARK(BM_PlannerBatch500)
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Unit(benchmark::kMillisecond);

// One MemoryQuery call on new observations, single-threaded: range(0) nodes, range(1) the
// query (0 nodes_of, 1 hops, 2 path, 3 the planner's waypoint of a fresh episode).
void BM_MemoryQuery(benchmark::State& state) {
  gofresh::set_num_threads(1);
  const auto& g = memory(state.range(0));
  const auto& model = gofresh::bench::maze_rnet();
  const gofresh::MemoryQuery query(g, model);
  const gofresh::GraphPlanner planner(g, model);
  const Queries q = queries(256);
  const int kind = static_cast<int>(state.range(1));
  Index k = 0;
  for (auto _ : state) {
    const gofresh::Vector<float> from = q.obs.col(k), to = q.goals.col(k);
    switch (kind) {
      case 0:
        benchmark::DoNotOptimize(query.nodes_of(from));
        break;
      case 1:
        benchmark::DoNotOptimize(query.hops(from, to));
        break;
      case 2:
        benchmark::DoNotOptimize(query.path(from, to));
        break;
      default:
        benchmark::DoNotOptimize(planner.waypoint(from, to));
        break;
    }
    k = (k + 1) % q.obs.cols();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(kind == 0 ? "nodes_of" : kind == 1 ? "hops" : kind == 2 ? "path" : "waypoint");
}
BENCHMARK(BM_MemoryQuery)
    ->ArgsProduct({{1000, 10000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

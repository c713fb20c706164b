// The classes that keep pointers to their constructor's arguments refuse temporaries, which
// would dangle: GOFRESH_COMPILE_FAIL 1 passes GoFreshRelabeler the embeddings as a temporary,
// 2 passes GraphPlanner a temporary graph, 3 passes ReplayBuffer a temporary dataset; the
// positive control passes every argument as a named object.
#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/graph/node_selection.hpp>
#include <gofresh/graph/planner.hpp>
#include <gofresh/graph/reachability_graph.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/relabel/graph_reward.hpp>

namespace {

[[maybe_unused]] void build(const gofresh::EpisodeDataset& data,
                            const gofresh::ReachabilityGraph& graph,
                            const gofresh::FoldedRNet<float>& model) {
  const gofresh::Matrix<float> embeddings = gofresh::embed_states(model, data);
#if GOFRESH_COMPILE_FAIL == 1
  gofresh::GoFreshRelabeler relabeler(data, graph, model, gofresh::embed_states(model, data), {});
#else
  gofresh::GoFreshRelabeler relabeler(data, graph, model, embeddings, {});
#endif
#if GOFRESH_COMPILE_FAIL == 2
  const gofresh::GraphPlanner planner(gofresh::ReachabilityGraph(graph), model);
#else
  const gofresh::GraphPlanner planner(graph, model);
#endif
#if GOFRESH_COMPILE_FAIL == 3
  gofresh::ReplayBuffer buffer(gofresh::EpisodeDataset(data), 100);
#else
  gofresh::ReplayBuffer buffer(data, 100);
#endif
  (void)relabeler;
  (void)planner;
  (void)buffer;
}

}  // namespace

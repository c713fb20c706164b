// Edge building with provenance from every transition, and SCC + connection of graphs made of
// many components.
#include <benchmark/benchmark.h>

#include "graph_fixtures.hpp"

namespace {

using gofresh::Index;
using gofresh::Vertex;

void BM_BuildEdges(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& data = gofresh::bench::umaze_dataset(state.range(0));
  const auto n = static_cast<Vertex>(state.range(1));
  // Nearest nodes from a coarse grid over (x, y), standing in for the RNet's.
  gofresh::NearestNodes nn;
  nn.out.resize(static_cast<std::size_t>(data.num_states()));
  const auto side = static_cast<Vertex>(std::sqrt(static_cast<double>(n)));
  for (Index s = 0; s < data.num_states(); ++s) {
    const auto o = data.observation(s);
    const auto i = static_cast<Vertex>(std::clamp((o(0) + 2.f) / 28.f, 0.f, 0.999f) *
                                       static_cast<float>(side));
    const auto j = static_cast<Vertex>(std::clamp((o(1) + 26.f) / 28.f, 0.f, 0.999f) *
                                       static_cast<float>(side));
    nn.out[static_cast<std::size_t>(s)] = i * side + j;
  }
  nn.in = nn.out;
  std::int64_t edges = 0;
  for (auto _ : state)
    edges = gofresh::build_edges(data, nn, n, {.capacity = n}).adjacency.num_edges();
  state.counters["edges"] = static_cast<double>(edges);
  state.counters["transitions/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * data.num_transitions()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildEdges)
    ->ArgsProduct({{10000, 100000, 1000000, 10000000}, {100, 1024}})
    ->ArgNames({"states", "nodes"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Random sparse graphs over RNet node embeddings: about nodes / 4 components to join.
void BM_ConnectComponents(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const Index n = state.range(0);
  const auto nodes = gofresh::bench::spread_nodes(gofresh::bench::umaze_embeddings(1000000), n);
  gofresh::Rng rng(3);
  gofresh::EdgeSet base;
  base.adjacency = gofresh::AdjacencyList(static_cast<Vertex>(n));
  base.reverse = gofresh::AdjacencyList(static_cast<Vertex>(n));
  for (Index k = 0; k < n; ++k) {
    const auto u = static_cast<Vertex>(gofresh::uniform_int(rng, 0, n - 1));
    const auto v = static_cast<Vertex>(gofresh::uniform_int(rng, 0, n - 1));
    base.adjacency.add_edge(u, v);
    base.reverse.add_edge(v, u);
  }
  gofresh::Connection c;
  for (auto _ : state) {
    state.PauseTiming();
    gofresh::EdgeSet edges = base;
    state.ResumeTiming();
    c = gofresh::connect_components(model, nodes, edges);
  }
  state.counters["components"] = static_cast<double>(c.components_before);
  state.counters["edges_added"] = static_cast<double>(c.edges_added);
}
BENCHMARK(BM_ConnectComponents)
    ->Arg(100)
    ->Arg(1000)
    ->ArgName("nodes")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

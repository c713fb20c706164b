// All-pairs shortest paths: one BFS per node (with next hops, parallel) against the
// reference's Floyd-Warshall, on random sparse digraphs of average out-degree 8.
#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/graph/csr.hpp>
#include <gofresh/graph/shortest_paths.hpp>

namespace {

gofresh::CSRGraph random_graph(gofresh::Vertex n) {
  gofresh::Rng rng(1);
  std::vector<std::pair<gofresh::Vertex, gofresh::Vertex>> edges;
  for (gofresh::Vertex u = 0; u < n; ++u)
    for (int k = 0; k < 8; ++k)
      edges.emplace_back(u, static_cast<gofresh::Vertex>(gofresh::uniform_int(rng, 0, n - 1)));
  return gofresh::CSRGraph(n, std::move(edges));
}

void BM_AllPairsBFS(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(1)));
  const auto g = random_graph(static_cast<gofresh::Vertex>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(gofresh::ShortestPaths<>(g).hop_table().data());
  state.counters["pairs/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * state.range(0) * state.range(0)),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AllPairsBFS)
    ->ArgsProduct({{100, 1000, 10000}, {1, 2}})
    ->ArgNames({"nodes", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_FloydWarshall(benchmark::State& state) {
  const auto g = random_graph(static_cast<gofresh::Vertex>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(gofresh::floyd_warshall_hops(g).data());
  state.counters["pairs/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * state.range(0) * state.range(0)),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FloydWarshall)->Arg(100)->Arg(1000)->ArgName("nodes")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

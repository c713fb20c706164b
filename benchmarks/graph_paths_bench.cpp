// Shortest paths on random sparse digraphs of average out-degree 8: the all-pairs table (one
// BFS per node, with next hops, parallel) against the reference's Floyd-Warshall; on-demand
// answers for memories too large for a table (a new target's column, a cached query, against
// a table lookup); single-source BFS and Dijkstra at 100,000 nodes, on CSR and on a std::set
// storage.
#include <benchmark/benchmark.h>

#include <set>
#include <vector>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/graph/csr.hpp>
#include <gofresh/graph/shortest_paths.hpp>
#include <gofresh/graph/single_source_paths.hpp>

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

// A table lookup: the cost an on-demand query is set against.
void BM_TableQuery(benchmark::State& state) {
  const auto g = random_graph(2000);
  const gofresh::ShortestPaths<> paths(g);
  gofresh::Rng rng(2);
  std::uint64_t sum = 0;
  for (auto _ : state) {
    const auto a = static_cast<gofresh::Vertex>(gofresh::uniform_index(rng, 2000));
    sum += paths.hops(a, 17);
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_TableQuery);

// An on-demand query whose target is cached: a lock and a hash lookup more than a table.
void BM_OnDemandCachedQuery(benchmark::State& state) {
  const auto n = static_cast<gofresh::Vertex>(state.range(0));
  const auto g = random_graph(n);
  const auto paths = gofresh::ShortestPaths<>::on_demand(g);
  gofresh::Rng rng(2);
  std::uint64_t sum = paths.hops(0, 17);
  for (auto _ : state) {
    const auto a =
        static_cast<gofresh::Vertex>(gofresh::uniform_index(rng, static_cast<std::uint64_t>(n)));
    sum += paths.hops(a, 17);
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_OnDemandCachedQuery)->Arg(2000)->Arg(100000)->ArgName("nodes");

// A query for a new target: one BFS over the reversed graph.
void BM_OnDemandNewTarget(benchmark::State& state) {
  const auto n = static_cast<gofresh::Vertex>(state.range(0));
  const auto g = random_graph(n);
  const auto paths = gofresh::ShortestPaths<>::on_demand(g, 1);
  gofresh::Vertex target = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(paths.hops(1, target));
    target = (target + 7919) % n;
  }
  state.counters["columns/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OnDemandNewTarget)
    ->Arg(2000)
    ->Arg(100000)
    ->ArgName("nodes")
    ->Unit(benchmark::kMicrosecond);

// Heads in std::set, for the cost of a storage that is not a contiguous span.
class SetStorage {
 public:
  explicit SetStorage(const gofresh::CSRGraph& g)
      : out_(static_cast<std::size_t>(g.num_vertices())) {
    for (gofresh::Vertex u = 0; u < g.num_vertices(); ++u)
      for (const gofresh::Vertex v : g.out_edges(u)) out_[static_cast<std::size_t>(u)].insert(v);
    edges_ = g.num_edges();
  }
  [[nodiscard]] gofresh::Vertex num_vertices() const {
    return static_cast<gofresh::Vertex>(out_.size());
  }
  [[nodiscard]] std::int64_t num_edges() const { return edges_; }
  [[nodiscard]] const std::set<gofresh::Vertex>& out_edges(gofresh::Vertex u) const {
    return out_[static_cast<std::size_t>(u)];
  }
  [[nodiscard]] bool has_edge(gofresh::Vertex u, gofresh::Vertex v) const {
    return out_edges(u).contains(v);
  }

 private:
  std::vector<std::set<gofresh::Vertex>> out_;
  std::int64_t edges_ = 0;
};

// Single-source BFS at 100,000 nodes: 0 = CSRGraph, 1 = the std::set storage.
void BM_PathsFrom(benchmark::State& state) {
  const auto g = random_graph(100000);
  const SetStorage set(g);
  gofresh::Vertex source = 0;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(gofresh::paths_from(g, source).distance.data());
    else
      benchmark::DoNotOptimize(gofresh::paths_from(set, source).distance.data());
    source = (source + 7919) % 100000;
  }
}
BENCHMARK(BM_PathsFrom)->Arg(0)->Arg(1)->ArgName("set_storage")->Unit(benchmark::kMillisecond);

// Dijkstra at 100,000 nodes with weights looked up by edge index.
void BM_WeightedPathsFrom(benchmark::State& state) {
  const auto g = random_graph(100000);
  gofresh::Rng rng(3);
  std::vector<double> w(static_cast<std::size_t>(g.num_edges()));
  for (auto& x : w) x = gofresh::uniform(rng, 0.5, 2.0);
  gofresh::Vertex source = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        gofresh::weighted_paths_from(g, source, [&](gofresh::Vertex u, gofresh::Vertex v) {
          return w[static_cast<std::size_t>(g.edge_index(u, v))];
        }).distance.data());
    source = (source + 7919) % 100000;
  }
}
BENCHMARK(BM_WeightedPathsFrom)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Node selection (the sequential-semantics novelty scan, run in parallel) on U-maze states with
// a trained maze RNet, by number of states and node capacity.
#include <benchmark/benchmark.h>

#include "graph_fixtures.hpp"

namespace {

void BM_SelectNodes(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(state.range(0));
  const gofresh::GraphBuilderConfig config{.capacity = state.range(1)};
  gofresh::Index nodes = 0;
  for (auto _ : state)
    nodes = static_cast<gofresh::Index>(gofresh::select_nodes(model, emb, config).states.size());
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["states/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * emb.cols()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SelectNodes)
    ->ArgsProduct({{10000, 100000, 1000000, 10000000}, {100, 1000, 10000}})
    ->ArgNames({"states", "capacity"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// At capacity: thresholds above 0 make most states novel, so the memory fills early and the
// rest of the scan replaces random nodes (NodeOverflow::kReplaceRandom). range(0) states,
// range(1) capacity, range(2) ten times the threshold.
void BM_SelectNodesAtCapacity(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(state.range(0));
  const gofresh::GraphBuilderConfig config{.capacity = state.range(1),
                                           .threshold = static_cast<double>(state.range(2)) / 10.0};
  gofresh::Index replaced = 0;
  for (auto _ : state) replaced = gofresh::select_nodes(model, emb, config).replaced;
  state.counters["replaced"] = static_cast<double>(replaced);
  state.counters["states/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * emb.cols()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SelectNodesAtCapacity)
    ->ArgsProduct({{10000, 100000}, {500}, {10, 15, 30}})
    ->ArgNames({"states", "capacity", "threshold_x10"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

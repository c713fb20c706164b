// NN_out / NN_in assignment of every state: the fast path (folded BatchNorm, split first
// comparator layer precomputed per node, fused add-ReLU-FMA kernel) against the plain path
// (the folded comparator run on the concatenated pair for every state-node pair), in the same
// binary. Counters are state-node pairs per second over both directions; their ratio is the
// speed-up. BM_NearestCandidates adds the restriction to the K nodes nearest in embedding space
// (GraphBuilderConfig::nearest_candidates), whose cost is one distance row and a k-smallest
// scan per state. BM_NearestDefaultThreads is the default rule (K = 2) on 1 and 2 threads.
#include <benchmark/benchmark.h>

#include "graph_fixtures.hpp"
#include "load_adaptation_counters.hpp"

namespace {

using gofresh::Index;
using gofresh::Matrix;

// State-node pairs scored per second, both directions.
void count_pairs(benchmark::State& state, const Matrix<float>& emb, const Matrix<float>& nodes) {
  state.counters["pairs/s"] =
      benchmark::Counter(2.0 * static_cast<double>(state.iterations() * emb.cols() * nodes.cols()),
                         benchmark::Counter::kIsRate);
}

void BM_NearestFast(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(state.range(0));
  const Matrix<float> nodes = gofresh::bench::spread_nodes(emb, state.range(1));
  for (auto _ : state)
    benchmark::DoNotOptimize(gofresh::nearest_nodes(model, emb, nodes).out.data());
  count_pairs(state, emb, nodes);
}
BENCHMARK(BM_NearestFast)
    ->ArgsProduct({{10000, 100000, 1000000, 10000000}, {100, 1000, 10000}})
    ->ArgNames({"states", "nodes"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_NearestCandidates(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(state.range(0));
  const Matrix<float> nodes = gofresh::bench::spread_nodes(emb, state.range(1));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        gofresh::nearest_nodes(model, emb, nodes, true, state.range(2)).out.data());
  count_pairs(state, emb, nodes);
}
BENCHMARK(BM_NearestCandidates)
    ->ArgsProduct({{100000, 1000000}, {1000}, {8, 32}})
    ->ArgNames({"states", "nodes", "k"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The default rule (K = 2) on 1 and 2 threads, for benchmarks/under_load.sh: the graph stage's
// heaviest loop beside other processes.
void BM_NearestDefaultThreads(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(0)));
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(100000);
  const Matrix<float> nodes = gofresh::bench::spread_nodes(emb, 1000);
  for (auto _ : state)
    benchmark::DoNotOptimize(gofresh::nearest_nodes(model, emb, nodes, true, 2).out.data());
  count_pairs(state, emb, nodes);
  gofresh::bench::count_load_adaptation(state);
}
BENCHMARK(BM_NearestDefaultThreads)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The naive concatenated-MLP path, parallel over states like the fast one.
void BM_NearestPlain(benchmark::State& state) {
  gofresh::set_num_threads(2);
  const auto& model = gofresh::bench::maze_rnet();
  const auto& emb = gofresh::bench::umaze_embeddings(state.range(0));
  const Matrix<float> nodes = gofresh::bench::spread_nodes(emb, state.range(1));
  std::vector<gofresh::Vertex> out(static_cast<std::size_t>(emb.cols())), in(out.size());
  for (auto _ : state) {
    gofresh::parallel_for_chunks(emb.cols(), 256, [&](Index, Index b, Index e) {
      for (Index s = b; s < e; ++s) {
        const Matrix<float> rep = emb.col(s).replicate(1, nodes.cols());
        Index k;
        model.logits_concatenated(rep, nodes).maxCoeff(&k);
        out[static_cast<std::size_t>(s)] = static_cast<gofresh::Vertex>(k);
        model.logits_concatenated(nodes, rep).maxCoeff(&k);
        in[static_cast<std::size_t>(s)] = static_cast<gofresh::Vertex>(k);
      }
    });
    benchmark::DoNotOptimize(out.data());
  }
  count_pairs(state, emb, nodes);
}
BENCHMARK(BM_NearestPlain)
    ->ArgsProduct({{10000, 100000}, {100, 1000}})
    ->ArgNames({"states", "nodes"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

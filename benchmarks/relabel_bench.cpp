// Relabeling throughput on the maze: GO-FRESH (graph + RNet rewards, sub-goal and edge
// augmentation), HER and HERu, each refilling a 1,000,000-slot buffer as one epoch does.
// Counters: relabeled slots per second; the time per iteration is the full refill.
#include <benchmark/benchmark.h>

#include <gofresh/relabel/graph_reward.hpp>
#include <gofresh/relabel/hindsight.hpp>

#include "graph_fixtures.hpp"

namespace {

using gofresh::Index;

constexpr Index kSlots = 1000000;

const gofresh::EpisodeDataset& data() { return gofresh::bench::umaze_dataset(1000 * 1001); }

const gofresh::ReachabilityGraph& graph() {
  static const gofresh::ReachabilityGraph g =
      gofresh::build_graph(gofresh::bench::maze_rnet(), data(), {.capacity = 1000});
  return g;
}

template <class R>
void refill(benchmark::State& state, R& relabeler) {
  gofresh::set_num_threads(static_cast<int>(state.range(0)));
  gofresh::ReplayBuffer buffer(data(), kSlots);
  gofresh::Rng rng(1);
  for (auto _ : state) gofresh::fill(relabeler, buffer, rng);
  state.counters["slots/s"] = benchmark::Counter(static_cast<double>(state.iterations() * kSlots),
                                                 benchmark::Counter::kIsRate);
}

void BM_RefillGoFresh(benchmark::State& state) {
  const auto& emb = gofresh::bench::umaze_embeddings(1000 * 1001);
  gofresh::GoFreshRelabeler relabeler(data(), graph(), gofresh::bench::maze_rnet(), emb, {});
  refill(state, relabeler);
}
BENCHMARK(BM_RefillGoFresh)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RefillHER(benchmark::State& state) {
  gofresh::HERRelabeler relabeler(data(), {});
  refill(state, relabeler);
}
BENCHMARK(BM_RefillHER)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RefillHERU(benchmark::State& state) {
  gofresh::HERURelabeler relabeler(data(), {});
  refill(state, relabeler);
}
BENCHMARK(BM_RefillHERU)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

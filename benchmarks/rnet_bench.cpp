// RNet throughput.
//
//   * RNetTrainStep: training pairs/s (two encoder passes, comparator, backward, Adam) at batch
//     512 for the maze and walker sizes; RNetTrainStepWorkersAlways the same with the thread
//     pool's load adaptation off (no probe on the caller alone), to read the second thread's
//     gain on an idle machine apart from the probes' cost in a short run;
//   * OneAgainstMany: one state scored against every node, pairs/s, through the fast path
//     (folded BatchNorm, comparator first layer split and precomputed per node) and through the
//     plain path (the folded comparator on the concatenated pair, replicated per node), in the
//     same binary. The ratio of the two counters is the speed-up.
#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/nn/adam.hpp>
#include <gofresh/reachability/node_query.hpp>
#include <gofresh/reachability/rnet.hpp>

#include "load_adaptation_counters.hpp"

namespace {

using gofresh::Matrix;
using gofresh::RNetConfig;
using gofresh::RowVector;

RNetConfig config_of(int64_t which) {
  // The maze preset, or the walker's sizes (mujoco::walker_rnet_config()).
  return which == 0 ? gofresh::envs::umaze_rnet_config() : RNetConfig{24, 15, 128, 128, 3, 4};
}
const char* name_of(int64_t which) { return which == 0 ? "maze" : "walker"; }

void train_step(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(1)));
  const RNetConfig config = config_of(state.range(0));
  gofresh::Rng rng(1);
  gofresh::SiameseRNet<float> net(config, rng);
  gofresh::nn::Adam<float> adam(net.parameters(), {.lr = 1e-3, .weight_decay = 1e-5});
  Matrix<float> a(config.obs_dim, 512), b(config.obs_dim, 512);
  gofresh::fill_uniform(rng, a, -1.f, 1.f);
  gofresh::fill_uniform(rng, b, -1.f, 1.f);
  RowVector<float> grad = RowVector<float>::Constant(512, 1.f / 512.f);
  for (auto _ : state) {
    adam.zero_grad();
    benchmark::DoNotOptimize(net.forward(a, b).data());
    net.backward(grad);
    adam.step();
  }
  state.SetLabel(name_of(state.range(0)));
  state.counters["pairs/s"] = benchmark::Counter(static_cast<double>(state.iterations() * 512),
                                                 benchmark::Counter::kIsRate);
  gofresh::bench::count_load_adaptation(state);
}
void BM_RNetTrainStep(benchmark::State& state) { train_step(state); }
void BM_RNetTrainStepWorkersAlways(benchmark::State& state) {
  gofresh::set_adapt_to_load(false);
  train_step(state);
  gofresh::set_adapt_to_load(true);
}
BENCHMARK(BM_RNetTrainStep)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"walker", "threads"})
    ->UseRealTime();
BENCHMARK(BM_RNetTrainStepWorkersAlways)
    ->ArgsProduct({{0, 1}, {2}})
    ->ArgNames({"walker", "threads"})
    ->UseRealTime();

template <bool Fast>
void one_against_many(benchmark::State& state) {
  gofresh::set_num_threads(1);
  const RNetConfig config = config_of(state.range(0));
  const gofresh::Index nodes = state.range(1);
  gofresh::Rng rng(2);
  gofresh::SiameseRNet<float> net(config, rng);
  net.set_training(false);
  const auto folded = net.fold();
  Matrix<float> obs(config.obs_dim, nodes + 64);
  gofresh::fill_uniform(rng, obs, -1.f, 1.f);
  const Matrix<float> emb = folded.embed(obs);
  const gofresh::NodeQuery<gofresh::FoldedRNet<float>> query(folded, emb.leftCols(nodes));
  RowVector<float> out;
  gofresh::Index k = 0;
  for (auto _ : state) {
    const auto e = emb.col(nodes + (k++ % 64));
    if constexpr (Fast) {
      query.logits(e, gofresh::Direction::kOut, out);
    } else {
      const Matrix<float> repeated = e.replicate(1, nodes);
      out = folded.logits_concatenated(repeated, query.nodes());
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(name_of(state.range(0)));
  state.counters["pairs/s"] = benchmark::Counter(static_cast<double>(state.iterations() * nodes),
                                                 benchmark::Counter::kIsRate);
}

void BM_OneAgainstManyFast(benchmark::State& state) { one_against_many<true>(state); }
void BM_OneAgainstManyPlain(benchmark::State& state) { one_against_many<false>(state); }
BENCHMARK(BM_OneAgainstManyFast)->ArgsProduct({{0, 1}, {1000}})->ArgNames({"walker", "nodes"});
BENCHMARK(BM_OneAgainstManyPlain)->ArgsProduct({{0, 1}, {1000}})->ArgNames({"walker", "nodes"});

}  // namespace

BENCHMARK_MAIN();

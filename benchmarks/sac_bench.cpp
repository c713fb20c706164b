// SAC update throughput with the paper's networks (maze: obs 7, goal 7, action 2; heads
// 7-64-64-16, actor trunk 32-256-256, twin critic trunks 34-256-256-1), float, one update =
// target computation, critic step, actor step on the updated critic, Polyak update.
//
// BM_SACUpdate/<batch>/<threads> reports updates/s (items_per_second). Also reported, in the
// same binary: BM_SACUpdatePlainCalls, the networks' plain calls (PlainActorCalls,
// PlainCriticCalls: parallel loops per layer, about a hundred per update, instead of the chunked
// form's seven), and BM_SACUpdateFullBackward, the plain calls without the critic's input-only
// backward in the actor step (the critic's full backward with parameter gradients, as autograd
// computes them), to show what each saves. BM_SACUpdateWorkersAlways runs with the thread
// pool's load adaptation off (every loop on both threads), to compare with the default under a
// competing load (benchmarks/under_load.sh); the counters workers / probes / switches show what
// the adaptation chose.
//
// benchmarks/torch_sac_bench.py times the same networks and update in PyTorch 1.13 on CPU
// (Debian's python3-torch with libopenblas0-openmp). Measured on the 2-core development
// machine, 2 threads, GOFRESH_NATIVE=ON, in an early version (benchmarks/README.md has today's
// numbers):
//   batch 256:  gofresh 217 updates/s, PyTorch 81 updates/s (2.7x);
//   batch 2048: gofresh 22-24 updates/s, PyTorch 15.2 updates/s (1.5x).
// At batch 2048 an update is about 4.9 GFLOP of matrix products (about 115 GFLOP/s here, with
// half the time in Eigen's GEMM kernel): the products bound it, as in nn_bench's 256-wide MLP.
#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/plain_calls.hpp>
#include <gofresh/rl/sac.hpp>

#include "load_adaptation_counters.hpp"

namespace {

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Rng;

gofresh::TransitionBatch<float> random_batch(Index n, Rng& rng) {
  gofresh::TransitionBatch<float> b;
  b.obs.resize(7, n);
  b.next_obs.resize(7, n);
  b.goal.resize(7, n);
  b.action.resize(2, n);
  b.reward.resize(n);
  b.not_done.setOnes(n);
  gofresh::fill_uniform(rng, b.obs, -1.f, 1.f);
  gofresh::fill_uniform(rng, b.next_obs, -1.f, 1.f);
  gofresh::fill_uniform(rng, b.goal, -1.f, 1.f);
  gofresh::fill_uniform(rng, b.action, -1.f, 1.f);
  gofresh::fill_uniform(rng, b.reward, -1.f, 0.f);
  return b;
}

// The critic with its actor-step input gradient taken by a full backward (parameter gradients
// included), as a plain autograd implementation does.
template <class S>
struct FullBackwardCritic : gofresh::PlainCriticCalls<gofresh::TwinCritic<S>> {
  using gofresh::PlainCriticCalls<gofresh::TwinCritic<S>>::PlainCriticCalls;
  const Matrix<S>& action_gradient(const Matrix<S>& dq) {
    this->backward(dq);
    return gofresh::PlainCriticCalls<gofresh::TwinCritic<S>>::action_gradient(dq);
  }
};

using Actor = gofresh::GaussianActor<float>;
using Critic = gofresh::TwinCritic<float>;
using PlainActor = gofresh::PlainActorCalls<Actor>;
using PlainCritic = gofresh::PlainCriticCalls<Critic>;

template <class A, class C>
void run(benchmark::State& state) {
  const Index batch = state.range(0);
  gofresh::set_num_threads(static_cast<int>(state.range(1)));
  Rng rng(1);
  const gofresh::GoalNetworkConfig net{.obs_dim = 7, .act_dim = 2};
  Actor actor(net, rng);
  Critic critic(net, rng);
  gofresh::SAC<A, C> sac(A(std::move(actor)), C(std::move(critic)), {});
  const auto b = random_batch(batch, rng);
  for (auto _ : state) benchmark::DoNotOptimize(sac.update(b));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(state.iterations() * batch),
                                                   benchmark::Counter::kIsRate);
  gofresh::bench::count_load_adaptation(state);
}

void BM_SACUpdate(benchmark::State& state) { run<Actor, Critic>(state); }
// Every loop on the workers, the pool's load adaptation off.
void BM_SACUpdateWorkersAlways(benchmark::State& state) {
  gofresh::set_adapt_to_load(false);
  run<Actor, Critic>(state);
  gofresh::set_adapt_to_load(true);
}
// The networks' plain calls: parallel loops per layer instead of per update phase.
void BM_SACUpdatePlainCalls(benchmark::State& state) { run<PlainActor, PlainCritic>(state); }
void BM_SACUpdateFullBackward(benchmark::State& state) {
  run<PlainActor, FullBackwardCritic<float>>(state);
}

}  // namespace

BENCHMARK(BM_SACUpdate)
    ->ArgsProduct({{256, 2048}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SACUpdateWorkersAlways)
    ->ArgsProduct({{256, 2048}, {2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SACUpdatePlainCalls)
    ->ArgsProduct({{256, 2048}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SACUpdateFullBackward)
    ->ArgsProduct({{256, 2048}, {2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

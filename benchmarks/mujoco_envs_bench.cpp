// Environment steps per second of the MuJoCo environments, single-threaded and with one
// simulation per thread on all cores (as data generation and evaluation run them).
//
// BM_PusherSteps/<threads>: pusher policy steps (50 physics steps each) with random actions.
// BM_WalkerSteps/<threads>: walker control steps (10 physics steps each, action repeat 1).
#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/mujoco/pusher.hpp>
#include <gofresh/envs/mujoco/walker.hpp>
#include <vector>

namespace {

template <class Env, class Reset>
void run(benchmark::State& state, gofresh::Index act_dim, Reset reset) {
  const int threads = static_cast<int>(state.range(0));
  gofresh::set_num_threads(threads);
  constexpr gofresh::Index kSteps = 200;  // per environment per iteration
  std::vector<Env> envs(static_cast<std::size_t>(threads));
  gofresh::Rng base(1);
  for (auto& e : envs) reset(e, base);
  for (auto _ : state) {
    gofresh::parallel_for(threads, [&](gofresh::Index k) {
      gofresh::Rng rng = base.split(static_cast<std::uint64_t>(k));
      gofresh::Vector<float> a(act_dim);
      auto& env = envs[static_cast<std::size_t>(k)];
      for (gofresh::Index t = 0; t < kSteps; ++t) {
        gofresh::fill_uniform(rng, a, -1.f, 1.f);
        env.step(a);
      }
      reset(env, rng);
    });
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * threads * kSteps);
}

void BM_PusherSteps(benchmark::State& state) {
  run<gofresh::mujoco::Pusher>(state, 2, [](auto& e, gofresh::Rng&) { e.reset(); });
}
void BM_WalkerSteps(benchmark::State& state) {
  run<gofresh::mujoco::Walker>(state, 6, [](auto& e, gofresh::Rng& rng) { e.reset(rng); });
}

}  // namespace

BENCHMARK(BM_PusherSteps)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkerSteps)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

// Training-step throughput (forward + backward + Adam) of the paper's network sizes.
//
// Networks:
//   * RNet encoder 3 -> 64 -> 64 -> 16 with BatchNorm and Tanh, batch 512 (the maze RNet);
//   * a 256 x 256 ReLU MLP at batch 2048 (SAC's trunk: input 38 = obs 16 + goal 16 + action 6,
//     output 1), float.
// Each reports samples/s. benchmarks/torch_nn_bench.py times the same networks and steps in
// PyTorch for comparison; results for this machine are in benchmarks/README.md.
#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/nn/adam.hpp>
#include <gofresh/nn/mlp.hpp>

namespace {

using gofresh::Matrix;
using namespace gofresh::nn;

template <class Net>
void train_steps(benchmark::State& state, Net& net, gofresh::Index in_dim, gofresh::Index batch) {
  gofresh::set_num_threads(static_cast<int>(state.range(0)));
  gofresh::Rng rng(1);
  Adam<float> adam(net.parameters(), {.lr = 1e-3, .weight_decay = 1e-5});
  Matrix<float> x(in_dim, batch);
  gofresh::fill_uniform(rng, x, -1.f, 1.f);
  Matrix<float> dy;
  for (auto _ : state) {
    adam.zero_grad();
    const Matrix<float>& y = net.forward(x);
    dy = y * (2.f / static_cast<float>(y.size()));  // d/dy of the mean squared output
    net.backward(dy);
    adam.step();
    benchmark::DoNotOptimize(net.parameters()[0].value->data());
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(state.iterations() * batch),
                                                   benchmark::Counter::kIsRate);
}

void BM_RNetEncoderTrainStep(benchmark::State& state) {
  gofresh::Rng rng(0);
  MLP<float, Tanh, BatchNorm1d> net({.input_dim = 3, .hidden = {64, 64}, .output_dim = 16}, rng);
  train_steps(state, net, 3, 512);
}
BENCHMARK(BM_RNetEncoderTrainStep)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime();

void BM_MLP256TrainStep(benchmark::State& state) {
  gofresh::Rng rng(0);
  MLP<float, ReLU> net(
      {.input_dim = 38, .hidden = {256, 256}, .output_dim = 1, .init = Init::kXavierUniform}, rng);
  train_steps(state, net, 38, 2048);
}
BENCHMARK(BM_MLP256TrainStep)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

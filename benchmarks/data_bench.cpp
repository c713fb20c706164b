// Environment stepping, dataset generation and .npz loading throughput.
//
//   * UMazeStep: point-mass steps/s, single-threaded (random actions, walls included);
//   * GenerateUMaze: random-action dataset generation, transitions/s, 1 and 2 threads;
//   * LoadNpz: a 100 MB OGBench-style .npz (stored or deflated) read into an EpisodeDataset;
//   * LoadEpisodeDirectory: 100 MB of per-episode .npz files, as generate_dataset writes them.
// The MB/s counters count the file's bytes.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/io/dataset_files.hpp>

namespace {

namespace fs = std::filesystem;
using gofresh::Index;

void BM_UMazeStep(benchmark::State& state) {
  gofresh::Rng rng(1);
  gofresh::envs::PointUMaze env;
  env.reset_to({0, 0, 0});
  for (auto _ : state) {
    env.step(gofresh::uniform(rng, -1.0, 1.0), gofresh::uniform(rng, -1.0, 1.0));
    benchmark::DoNotOptimize(env.pose());
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_UMazeStep);

void BM_GenerateUMaze(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto data = gofresh::envs::generate_umaze_dataset({.episodes = 1000, .length = 1000});
    benchmark::DoNotOptimize(data.observations().data());
  }
  state.counters["transitions/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateUMaze)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// 100 MB of float32 observations + actions: 3,000 episodes of 1,000 steps of the maze.
const fs::path& dataset_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "gofresh-data-bench";
    fs::create_directories(d);
    gofresh::set_num_threads(2);
    const auto data = gofresh::envs::generate_umaze_dataset({.episodes = 3000, .length = 1000});
    gofresh::io::save_ogbench(data, d / "stored.npz", {.compress = false});
    gofresh::io::save_ogbench(data, d / "deflated.npz", {.compress = true});
    gofresh::io::save_episode_directory(data, d / "episodes");
    return d;
  }();
  return dir;
}

void load_bench(benchmark::State& state, const fs::path& path, std::uintmax_t bytes) {
  gofresh::set_num_threads(2);
  for (auto _ : state) {
    auto data = gofresh::io::load_dataset(path);
    benchmark::DoNotOptimize(data.observations().data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_LoadNpz(benchmark::State& state) {
  const fs::path path = dataset_dir() / (state.range(0) ? "deflated.npz" : "stored.npz");
  load_bench(state, path, fs::file_size(path));
}
BENCHMARK(BM_LoadNpz)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("deflate")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_LoadEpisodeDirectory(benchmark::State& state) {
  const fs::path dir = dataset_dir() / "episodes";
  std::uintmax_t bytes = 0;
  for (const auto& f : fs::directory_iterator(dir)) bytes += f.file_size();
  load_bench(state, dir, bytes);
}
BENCHMARK(BM_LoadEpisodeDirectory)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

// generate_dataset: collects a random-action offline dataset and writes it as a directory of
// per-episode .npz files (the layout the reference implementation and ExoRL use), or with
// --format ogbench as one OGBench .npz file (observations, actions, bool terminals, and the
// walker's qpos / qvel).
//
//   generate_dataset --env umaze --episodes 10000 --length 1000 --seed 0 --out data/umaze
//   generate_dataset --env pusher --episodes 10000 --length 200 --out data/pusher  (MuJoCo)
//   generate_dataset --env walker --episodes 1000 --length 1000 --out data/walker  (MuJoCo)
//   generate_dataset --env umaze --episodes 1000 --format ogbench --out data/umaze.npz
//
// For the walker it also reports, for each RoboYoga goal, how many states of the data are
// within the success threshold of it.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <optional>
#include <vector>

#if defined(GOFRESH_HAS_MUJOCO)
#include <gofresh/envs/mujoco/pusher.hpp>
#include <gofresh/envs/mujoco/walker.hpp>
#endif

#include "harness/cli.hpp"

int main(int argc, char** argv) {
  return gofresh::examples::run_main("generate_dataset", [&] {
    CLI::App app{"Collect a random-action offline dataset"};
    std::string env = "umaze";
    gofresh::envs::UMazeDatasetConfig config;
    std::optional<gofresh::Index> length;
    std::string out;
    int threads = gofresh::num_threads();
    bool compress = false;
    std::string format = "episodes";
#if defined(GOFRESH_HAS_MUJOCO)
    app.add_option("--env", env, "environment")
        ->check(CLI::IsMember({"umaze", "pusher", "walker"}));
#else
    app.add_option("--env", env, "environment (pusher needs MuJoCo)")
        ->check(CLI::IsMember({"umaze"}));
#endif
    app.add_option("--episodes", config.episodes, "number of episodes")->check(CLI::PositiveNumber);
    app.add_option("--length", length, "transitions per episode (umaze 1000, pusher 200)")
        ->check(CLI::PositiveNumber);
    app.add_option("--seed", config.seed, "random seed");
    app.add_option("--out", out, "output directory (--format ogbench: output .npz file)")
        ->required();
    app.add_option("--format", format,
                   "episodes: a directory of per-episode .npz files; ogbench: one OGBench .npz")
        ->check(CLI::IsMember({"episodes", "ogbench"}));
    app.add_option("--threads", threads, "worker threads")->check(CLI::PositiveNumber);
    app.add_flag("--compress", compress, "deflate the .npz files (like np.savez_compressed)");
    bool sim_states = true;
    app.add_option("--sim-states", sim_states,
                   "write the walker's and pusher's simulator states (physics, or qpos / qvel "
                   "for ogbench; default true)");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    if (out.empty()) throw std::invalid_argument("--out: the output path is empty");
    gofresh::set_num_threads(threads);
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    auto progress = [&](gofresh::Index done, gofresh::Index total) {
      std::fprintf(stderr, "\rgenerate_dataset: %lld / %lld episodes (%.1f s)",
                   static_cast<long long>(done), static_cast<long long>(total), elapsed());
    };
    gofresh::EpisodeDataset data;
#if defined(GOFRESH_HAS_MUJOCO)
    if (env == "pusher")
      data = gofresh::mujoco::generate_pusher_dataset(
          {.episodes = config.episodes, .length = length.value_or(200), .seed = config.seed},
          progress);
    if (env == "walker")
      data = gofresh::mujoco::generate_walker_dataset(
          {.episodes = config.episodes, .length = length.value_or(1000), .seed = config.seed},
          progress);
#endif
    if (env == "umaze") {
      config.length = length.value_or(1000);
      data = gofresh::envs::generate_umaze_dataset(config, progress);
    }
    if (!sim_states && data.has_sim_states()) {
      std::vector<gofresh::Index> begins;
      for (gofresh::Index e = 0; e < data.num_episodes(); ++e)
        begins.push_back(data.episode_state_begin(e));
      begins.push_back(data.num_states());
      data = gofresh::EpisodeDataset::from_arrays(data.observations(), data.actions(), {},
                                                  std::move(begins));
    }
    std::fprintf(stderr, "\ngenerate_dataset: writing %s\n", out.c_str());
    if (format == "ogbench") {
      // The walker's simulator states are qpos (9) then qvel (9), as OGBench stores them.
      const gofresh::Index qpos_dim = env == "walker" && data.has_sim_states() ? 9 : 0;
      gofresh::io::save_ogbench(data, out, {.compress = compress, .qpos_dim = qpos_dim});
    } else {
      gofresh::io::save_episode_directory(data, out, compress);
    }
#if defined(GOFRESH_HAS_MUJOCO)
    if (env == "walker" && data.has_sim_states()) {
      const auto& goals = gofresh::mujoco::roboyoga_goals();
      const auto counts = gofresh::mujoco::walker_goal_coverage(data, goals);
      for (std::size_t g = 0; g < goals.size(); ++g)
        std::printf("coverage %-10s %s (%lld states within 0.7)\n", goals[g].name.c_str(),
                    counts[g] > 0 ? "yes" : "no ", static_cast<long long>(counts[g]));
    }
#endif
    std::fprintf(stderr, "generate_dataset: %lld episodes, %lld transitions in %.1f s\n",
                 static_cast<long long>(data.num_episodes()),
                 static_cast<long long>(data.num_transitions()), elapsed());
    return 0;
  });
}

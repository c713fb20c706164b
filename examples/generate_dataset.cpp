// generate_dataset: collects a random-action offline dataset and writes it as a directory of
// per-episode .npz files (the layout the reference implementation and ExoRL use), or with
// --format ogbench as one OGBench .npz file (observations, actions, bool terminals, and the
// walker's qpos / qvel).
//
//   generate_dataset --env umaze --episodes 10000 --length 1000 --seed 0 --out data/umaze
//   generate_dataset --env pusher --episodes 10000 --length 200 --out data/pusher  (MuJoCo)
//   generate_dataset --env walker --episodes 1000 --length 1000 --out data/walker  (MuJoCo)
//   generate_dataset --env umaze --episodes 1000 --format ogbench --out data/umaze.npz
//   generate_dataset --env pointmaze --maze large --dataset stitch --format ogbench
//     --out data/pointmaze-large-stitch-v0.npz                             (one line; MuJoCo)
//
// PointMaze data follow OGBench's generator (navigate, stitch, or random actions), with
// OGBench's sizes by default; --format ogbench also writes NAME-val.npz with a tenth as many
// episodes, as OGBench ships them.
//
// For the walker it also reports, for each RoboYoga goal, how many states of the data are
// within the success threshold of it.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <gofresh/core/parallel.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <optional>
#include <vector>

#if defined(GOFRESH_HAS_MUJOCO)
#include <gofresh/envs/mujoco/point_maze.hpp>
#include <gofresh/envs/mujoco/pusher.hpp>
#include <gofresh/envs/mujoco/walker.hpp>
#endif

#include "harness/cli.hpp"

namespace {

// Episodes [first, first + count) of `data`.
gofresh::EpisodeDataset episodes_of(const gofresh::EpisodeDataset& data, gofresh::Index first,
                                    gofresh::Index count) {
  const gofresh::Index s0 = data.episode_state_begin(first);
  const gofresh::Index s1 = first + count < data.num_episodes()
                                ? data.episode_state_begin(first + count)
                                : data.num_states();
  std::vector<gofresh::Index> begins;
  for (gofresh::Index e = first; e < first + count; ++e)
    begins.push_back(data.episode_state_begin(e) - s0);
  begins.push_back(s1 - s0);
  // Transition t of state s is s minus the episodes before it.
  const gofresh::Index t0 = s0 - first, t1 = s1 - (first + count);
  return gofresh::EpisodeDataset::from_arrays(
      data.observations().middleCols(s0, s1 - s0), data.actions().middleCols(t0, t1 - t0),
      data.has_sim_states() ? gofresh::Matrix<float>(data.sim_states().middleCols(s0, s1 - s0))
                            : gofresh::Matrix<float>(),
      std::move(begins));
}

}  // namespace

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
        ->check(CLI::IsMember({"umaze", "pusher", "walker", "pointmaze"}));
    std::string maze = "medium", kind = "navigate";
    app.add_option("--maze", maze, "pointmaze: medium, large, giant or teleport")
        ->check(CLI::IsMember({"medium", "large", "giant", "teleport"}));
    app.add_option("--dataset", kind, "pointmaze: navigate, stitch or random")
        ->check(CLI::IsMember({"navigate", "stitch", "random"}));
    double noise = 0.5;
    app.add_option("--noise", noise, "pointmaze: the expert's action noise (std)")
        ->check(CLI::NonNegativeNumber);
#else
    app.add_option("--env", env, "environment (pusher needs MuJoCo)")
        ->check(CLI::IsMember({"umaze"}));
#endif
    std::optional<gofresh::Index> episodes;
    app.add_option("--episodes", episodes,
                   "number of episodes (umaze, pusher, walker: 10000; pointmaze: OGBench's)")
        ->check(CLI::PositiveNumber);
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
    if (episodes) config.episodes = *episodes;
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
    // OGBench's sizes: navigate 1,000 episodes of 1,001 states (giant 500 of 2,001), stitch
    // 5,000 of 201; the validation episodes follow the training ones.
    gofresh::Index validation = 0;
    if (env == "pointmaze") {
      const auto type = gofresh::mujoco::parse_point_maze(maze);
      const auto data_kind = gofresh::mujoco::parse_point_maze_data(kind);
      const bool giant = type == gofresh::mujoco::PointMazeType::kGiant;
      const bool stitch = data_kind == gofresh::mujoco::PointMazeData::kStitch;
      const gofresh::Index train = episodes.value_or(stitch ? 5000 : giant ? 500 : 1000);
      validation = format == "ogbench" ? train / 10 : 0;
      data =
          gofresh::mujoco::generate_point_maze_dataset({.maze = type,
                                                        .kind = data_kind,
                                                        .episodes = train + validation,
                                                        .length = length.value_or(stitch  ? 200
                                                                                  : giant ? 2000
                                                                                          : 1000),
                                                        .noise = noise,
                                                        .seed = config.seed},
                                                       progress);
    }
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
      // Simulator states are qpos then qvel, as OGBench stores them: 9 + 9 for the walker,
      // 2 + 2 for the point mass.
      const gofresh::Index qpos_dim = !data.has_sim_states() ? 0
                                      : env == "walker"      ? 9
                                      : env == "pointmaze"   ? 2
                                                             : 0;
      std::optional<gofresh::EpisodeDataset> val_data;
      if (validation > 0) {
        const gofresh::Index train = data.num_episodes() - validation;
        val_data = episodes_of(data, train, validation);
        data = episodes_of(data, 0, train);
      }
      gofresh::io::save_ogbench(data, out, {.compress = compress, .qpos_dim = qpos_dim});
      if (val_data) {
        std::filesystem::path val = out;
        val.replace_filename(val.stem().string() + "-val" + val.extension().string());
        gofresh::io::save_ogbench(*val_data, val, {.compress = compress, .qpos_dim = qpos_dim});
        std::fprintf(stderr, "generate_dataset: wrote %lld validation episodes to %s\n",
                     static_cast<long long>(validation), val.c_str());
      }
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

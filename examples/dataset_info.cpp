// dataset_info: prints a dataset's size, dimensions and per-dimension statistics as JSON.
//
//   dataset_info PATH      (a directory of per-episode .npz files, or an OGBench-style .npz)
#include <CLI/CLI.hpp>

#include <cstdio>
#include <gofresh/io/dataset_files.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "harness/cli.hpp"

namespace {

nlohmann::json stats(const auto& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (gofresh::Index i = 0; i < m.rows(); ++i) {
    const auto row = m.row(i).template cast<double>();
    rows.push_back({{"min", row.minCoeff()}, {"max", row.maxCoeff()}, {"mean", row.mean()}});
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  return gofresh::examples::run_main("dataset_info", [&] {
    CLI::App app{"Describe an offline dataset"};
    std::string path;
    app.add_option("path", path, "dataset directory or .npz file")->required();
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    const auto data = gofresh::io::load_dataset(path);
    nlohmann::json j;
    j["path"] = path;
    j["episodes"] = data.num_episodes();
    j["transitions"] = data.num_transitions();
    j["states"] = data.num_states();
    // null when the episodes differ in length
    const auto length = data.common_episode_length();
    j["episode_length"] = length >= 0 ? nlohmann::json(length) : nlohmann::json();
    j["obs_dim"] = data.obs_dim();
    j["act_dim"] = data.act_dim();
    j["sim_dim"] = data.sim_dim();
    j["observation"] = stats(data.observations());
    j["action"] = stats(data.actions());
    if (data.has_sim_states()) j["sim_state"] = stats(data.sim_states());
    std::cout << j.dump(2) << "\n";
    return 0;
  });
}

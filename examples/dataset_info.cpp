// dataset_info: prints a dataset's size, dimensions and per-dimension statistics as JSON.
//
//   dataset_info PATH      (a directory of per-episode .npz files, or an OGBench-style .npz)
//
// It needs the installed library alone. Actions are not checked against the actor's range
// here: `actions_within_unit_range` says whether training could load them as they are.
#include <gofresh/io/dataset_files.hpp>

#include <cstdio>
#include <exception>
#include <string>

namespace {

// Per-row min, max and mean as a JSON array.
std::string stats(const auto& m) {
  std::string rows = "[";
  for (gofresh::Index i = 0; i < m.rows(); ++i) {
    const auto row = m.row(i).template cast<double>();
    char entry[160];
    std::snprintf(entry, sizeof entry, "%s\n    {\"min\": %.9g, \"max\": %.9g, \"mean\": %.9g}",
                  i > 0 ? "," : "", row.minCoeff(), row.maxCoeff(), row.mean());
    rows += entry;
  }
  return rows + "\n  ]";
}

// `s` as a JSON string.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dataset_info PATH (a directory of .npz episodes or an .npz)\n");
    return 2;
  }
  const std::string path = argv[1];
  const auto data = gofresh::io::load_dataset(path, {.action_bound = 0});
  const auto length = data.common_episode_length();  // -1 when the episodes differ in length
  std::printf("{\n  \"path\": %s,\n", quoted(path).c_str());
  std::printf("  \"episodes\": %lld,\n  \"transitions\": %lld,\n  \"states\": %lld,\n",
              static_cast<long long>(data.num_episodes()),
              static_cast<long long>(data.num_transitions()),
              static_cast<long long>(data.num_states()));
  if (length >= 0)
    std::printf("  \"episode_length\": %lld,\n", static_cast<long long>(length));
  else
    std::printf("  \"episode_length\": null,\n");
  std::printf("  \"obs_dim\": %lld,\n  \"act_dim\": %lld,\n  \"sim_dim\": %lld,\n",
              static_cast<long long>(data.obs_dim()), static_cast<long long>(data.act_dim()),
              static_cast<long long>(data.sim_dim()));
  std::printf("  \"actions_within_unit_range\": %s,\n",
              data.actions().cwiseAbs().maxCoeff() <= 1.0f ? "true" : "false");
  std::printf("  \"observation\": %s,\n", stats(data.observations()).c_str());
  std::printf("  \"action\": %s", stats(data.actions()).c_str());
  if (data.has_sim_states())
    std::printf(",\n  \"sim_state\": %s", stats(data.sim_states()).c_str());
  std::printf("\n}\n");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "dataset_info: error: %s\n", e.what());
  return 1;
}

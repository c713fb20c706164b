// custom_reachability_model: plugs a hand-written reachability model into the graph builder.
//
// The model says b is reachable from a when b lies within `radius` of a in the maze's (x, y)
// plane: logit = radius - |b - a|. It models gofresh::ReachabilityModel with two const member
// functions and nothing else, so the builder uses its generic path. Edges still come only from
// the dataset's transitions, so even this wall-blind, symmetric score yields a graph whose hop
// counts follow the U (room 2, then 3, then 4); the program prints them.
//
//   custom_reachability_model [--episodes N] [--length T] [--radius R] [--seed S]
//
// It needs the installed library alone.
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/graph/builder.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

namespace {

using gofresh::Matrix;
using gofresh::RowVector;

/// Reachable within a radius on raw (x, y); the embedding is the position itself.
struct RadiusModel {
  using scalar_type = float;
  float radius = 3.0f;

  Matrix<float> embed(const Matrix<float>& obs) const { return obs.topRows(2); }
  RowVector<float> logits(const Matrix<float>& from, const Matrix<float>& to) const {
    return RowVector<float>(radius - (to - from).colwise().norm().array());
  }
};
static_assert(gofresh::ReachabilityModel<RadiusModel>);

// The value after option argv[i], as a positive number (or zero, with `zero_ok`).
double positive(int argc, char** argv, int i, bool zero_ok = false) {
  if (i + 1 >= argc) throw std::invalid_argument(gofresh::cat(argv[i], ": needs a value"));
  char* end = nullptr;
  const double v = std::strtod(argv[i + 1], &end);
  if (end == argv[i + 1] || *end != '\0' || !(v > 0 || (zero_ok && v == 0)))
    throw std::invalid_argument(gofresh::cat(argv[i], ": '", argv[i + 1], "' is not a ",
                                             zero_ok ? "non-negative" : "positive", " number"));
  return v;
}

}  // namespace

int main(int argc, char** argv) try {
  gofresh::envs::UMazeDatasetConfig data_config{.episodes = 200, .length = 500};
  RadiusModel model;
  for (int i = 1; i < argc; i += 2) {
    const std::string option = argv[i];
    if (option == "--episodes") {
      data_config.episodes = static_cast<gofresh::Index>(positive(argc, argv, i));
    } else if (option == "--length") {
      data_config.length = static_cast<gofresh::Index>(positive(argc, argv, i));
    } else if (option == "--radius") {
      model.radius = static_cast<float>(positive(argc, argv, i));
    } else if (option == "--seed") {
      data_config.seed = static_cast<std::uint64_t>(positive(argc, argv, i, true));
    } else {
      throw std::invalid_argument(
          gofresh::cat("unknown option '", option, "' (--episodes, --length, --radius, --seed)"));
    }
  }
  const auto data = gofresh::envs::generate_umaze_dataset(data_config);
  const auto graph = gofresh::build_graph(model, data, {.capacity = 2000});
  std::printf("%d nodes, %lld edges, %lld strongly connected components before joining\n",
              graph.num_nodes(), static_cast<long long>(graph.num_edges()),
              static_cast<long long>(graph.stats.components_before_connection));
  // Hops from the node nearest the start to the node nearest a point in each room.
  auto nearest = [&](double x, double y) {
    gofresh::Vertex best = 0;
    double best_d = 1e300;
    for (gofresh::Vertex v = 0; v < graph.num_nodes(); ++v) {
      const auto& o = graph.node(v).observation;
      const double d = std::hypot(static_cast<double>(o(0)) - x, static_cast<double>(o(1)) - y);
      if (d < best_d) best = v, best_d = d;
    }
    return best;
  };
  const gofresh::Vertex start = nearest(0, 0);
  const std::pair<int, gofresh::envs::Point2> rooms[] = {
      {2, {5, -20}}, {3, {20, -20}}, {4, {20, -2}}};
  for (const auto& [room, p] : rooms)
    std::printf("hops from the start to room %d: %d\n", room,
                static_cast<int>(graph.paths.hops(start, nearest(p.x, p.y))));
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "custom_reachability_model: error: %s\n", e.what());
  return 1;
}

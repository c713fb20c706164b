// custom_reachability_model: plugs a hand-written reachability model into the graph builder.
//
// The model says b is reachable from a when b lies within `radius` of a in the maze's (x, y)
// plane: logit = radius - |b - a|. It models gofresh::ReachabilityModel with two const member
// functions and nothing else, so the builder uses its generic path. Edges still come only from
// the dataset's transitions, so even this wall-blind, symmetric score yields a graph whose hop
// counts follow the U (room 2, then 3, then 4); the program prints them.
//
//   custom_reachability_model [--episodes N] [--length T] [--radius R] [--seed S]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/graph/builder.hpp>

#include "harness/cli.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  return gofresh::examples::run_main("custom_reachability_model", [&] {
    CLI::App app{"A user-written reachability model in the graph builder"};
    gofresh::envs::UMazeDatasetConfig data_config{.episodes = 200, .length = 500};
    RadiusModel model;
    app.add_option("--episodes", data_config.episodes, "episodes")->check(CLI::PositiveNumber);
    app.add_option("--length", data_config.length, "steps per episode")->check(CLI::PositiveNumber);
    app.add_option("--radius", model.radius, "reachability radius")->check(CLI::PositiveNumber);
    app.add_option("--seed", data_config.seed, "random seed");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    const auto data = gofresh::envs::generate_umaze_dataset(data_config);
    const auto graph = gofresh::build_graph(model, data, {.capacity = 2000});
    std::printf("%d nodes, %lld edges, %lld strongly connected components before joining\n",
                graph.num_nodes(), static_cast<long long>(graph.graph.num_edges()),
                static_cast<long long>(graph.stats.components_before_connection));
    // Hops from the node nearest the start to the node nearest a point in each room.
    auto nearest = [&](double x, double y) {
      gofresh::Vertex best = 0;
      double best_d = 1e300;
      for (gofresh::Vertex v = 0; v < graph.num_nodes(); ++v) {
        const auto& o = graph.graph.node(v).observation;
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
  });
}

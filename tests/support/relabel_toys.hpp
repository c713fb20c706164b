// Relabeling-test helpers: walks on an 8 x 8 square and a GO-FRESH fixture over them.
#pragma once

#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/node_selection.hpp>

#include <cmath>

#include "support/toy_data.hpp"

namespace gofresh::test {

/// Drift 0: symmetric, NN_in equals NN_out.
using RadiusModel = DriftModel;

/// 2-D random walks from starts in [0, 8]^2 with steps in [-0.4, 0.4]^2.
inline EpisodeDataset relabel_walks(Index episodes, Index length, std::uint64_t seed) {
  return random_walks(episodes, length, seed,
                      {.start_x_lo = 0,
                       .start_x_hi = 8,
                       .start_y_lo = 0,
                       .start_y_hi = 8,
                       .step_x_lo = -0.4f,
                       .step_x_hi = 0.4f,
                       .step_y_lo = -0.4f,
                       .step_y_hi = 0.4f});
}

/// A model, data, its memory and embeddings for GO-FRESH's relabeler.
struct RelabelFixture {
  RadiusModel model;
  EpisodeDataset data = relabel_walks(60, 80, 1);
  ReachabilityGraph graph = build_graph(model, data, {.capacity = 1000});
  Matrix<float> emb = embed_states(model, data);
};

inline double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace gofresh::test

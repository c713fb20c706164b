#include <catch2/catch.hpp>

#include <gofresh/graph/nearest_nodes.hpp>

#include <algorithm>
#include <vector>

#include "support/graph_toys.hpp"

using Catch::Matchers::Contains;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;
using gofresh::Vertex;
using DriftModel = gofresh::test::RightDriftModel;

TEST_CASE("nearest_nodes: candidates restrict the argmax to the K nearest embeddings",
          "[graph][builder]") {
  // Integer embeddings: distances are exact, so ties at the K-th distance are common and all of
  // them are candidates. The drifting model's argmax is not the nearest node, so the
  // restriction matters.
  const DriftModel model;
  gofresh::Rng rng(12);
  auto grid = [&](Index cols) {
    Matrix<float> m(2, cols);
    for (Index i = 0; i < m.size(); ++i)
      m.data()[i] = static_cast<float>(gofresh::uniform_int(rng, -5, 5));
    return m;
  };
  const Matrix<float> states = grid(600);
  const Matrix<float> nodes = grid(40);
  const Index n = nodes.cols();
  auto first_max = [](const RowVector<float>& v, const std::vector<bool>& allowed) {
    Index best = -1;
    for (Index j = 0; j < v.size(); ++j)
      if (allowed[static_cast<std::size_t>(j)] && (best < 0 || v(j) > v(best))) best = j;
    return static_cast<Vertex>(best);
  };
  for (const Index k : {Index{1}, Index{3}, Index{8}, n, n + 10}) {
    gofresh::set_num_threads(1);
    const auto one = gofresh::nearest_nodes(model, states, nodes, true, k);
    gofresh::set_num_threads(2);
    const auto two = gofresh::nearest_nodes(model, states, nodes, true, k);
    CHECK(one.out == two.out);
    CHECK(one.in == two.in);
    for (Index s = 0; s < states.cols(); ++s) {
      const RowVector<float> dist = (nodes.colwise() - states.col(s)).colwise().squaredNorm();
      RowVector<float> sorted = dist;
      std::sort(sorted.data(), sorted.data() + n);
      const float radius = sorted(std::min(k, n) - 1);
      std::vector<bool> allowed(static_cast<std::size_t>(n));
      for (Index j = 0; j < n; ++j) allowed[static_cast<std::size_t>(j)] = dist(j) <= radius;
      const Matrix<float> x = states.col(s).replicate(1, n);
      INFO("k = " << k << ", state " << s);
      REQUIRE(two.out[static_cast<std::size_t>(s)] == first_max(model.logits(x, nodes), allowed));
      REQUIRE(two.in[static_cast<std::size_t>(s)] == first_max(model.logits(nodes, x), allowed));
    }
  }
  // K >= the node count is the unrestricted argmax.
  const auto all = gofresh::nearest_nodes(model, states, nodes);
  const auto wide = gofresh::nearest_nodes(model, states, nodes, true, n);
  CHECK(all.out == wide.out);
  CHECK(all.in == wide.in);
  CHECK_THROWS_WITH(gofresh::nearest_nodes(model, states, nodes, true, -1),
                    Catch::Matchers::Contains("candidates"));
  CHECK_THROWS_WITH((gofresh::GraphBuilderConfig{.nearest_candidates = -2}.validate()),
                    Catch::Matchers::Contains("nearest_candidates"));
}

#include <catch2/catch.hpp>

#include <gofresh/graph/nearest_nodes.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "support/graph_toys.hpp"

using Catch::Matchers::Contains;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;
using gofresh::Vertex;
using DriftModel = gofresh::test::RightDriftModel;

namespace {

// States and nodes: 2-D points of integer coordinates in [-5, 5], one per column.
struct IntegerPoints {
  gofresh::Rng rng;
  Matrix<float> states;
  Matrix<float> nodes;

  IntegerPoints(std::uint64_t seed, Index num_states, Index num_nodes)
      : rng(seed), states(points(num_states)), nodes(points(num_nodes)) {}

  Matrix<float> points(Index cols) {
    Matrix<float> m(2, cols);
    for (Index i = 0; i < m.size(); ++i)
      m.data()[i] = static_cast<float>(gofresh::uniform_int(rng, -5, 5));
    return m;
  }
};

}  // namespace

TEST_CASE("nearest_nodes: candidates restrict the argmax to the K nearest embeddings",
          "[graph][builder]") {
  // Integer embeddings: distances are exact, so ties at the K-th distance are common and all of
  // them are candidates. The drifting model's argmax is not the nearest node, so the
  // restriction matters.
  const DriftModel model;
  const IntegerPoints points(12, 600, 40);
  const Matrix<float>& states = points.states;
  const Matrix<float>& nodes = points.nodes;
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

TEST_CASE("NodeChooser::choose_among: the builder's rule over the allowed nodes only",
          "[graph][builder]") {
  const DriftModel model;
  IntegerPoints points(5, 200, 30);
  auto& rng = points.rng;
  const Matrix<float>& states = points.states;
  const Matrix<float>& nodes = points.nodes;
  const Index n = nodes.cols();
  for (const Index k : {Index{0}, Index{1}, Index{4}, n}) {
    const gofresh::NodeChooser<DriftModel> chooser(model, nodes, k);
    gofresh::NodeChooser<DriftModel>::Scratch scratch;
    for (Index s = 0; s < states.cols(); ++s) {
      std::vector<char> allowed(static_cast<std::size_t>(n));
      for (auto& a : allowed) a = static_cast<char>(gofresh::uniform_int(rng, 0, 2) > 0);
      allowed[static_cast<std::size_t>(s % n)] = 1;
      // Brute force: the K nearest allowed nodes (ties at the K-th included), then the first
      // maximum of the logits among them.
      const RowVector<float> dist = (nodes.colwise() - states.col(s)).colwise().squaredNorm();
      std::vector<float> kept;
      for (Index j = 0; j < n; ++j)
        if (allowed[static_cast<std::size_t>(j)]) kept.push_back(dist(j));
      std::sort(kept.begin(), kept.end());
      const float radius = k == 0 ? kept.back()
                                  : kept[static_cast<std::size_t>(
                                        std::min<Index>(k, static_cast<Index>(kept.size())) - 1)];
      const Matrix<float> x = states.col(s).replicate(1, n);
      for (const auto d : {gofresh::Direction::kOut, gofresh::Direction::kIn}) {
        const RowVector<float> logits =
            d == gofresh::Direction::kOut ? model.logits(x, nodes) : model.logits(nodes, x);
        Vertex best = -1;
        for (Index j = 0; j < n; ++j)
          if (allowed[static_cast<std::size_t>(j)] && dist(j) <= radius &&
              (best < 0 || logits(j) > logits(best)))
            best = static_cast<Vertex>(j);
        INFO("k = " << k << ", state " << s);
        REQUIRE(chooser.choose_among(states.col(s), d, allowed, scratch) == best);
      }
      // Every node allowed: the plain rule.
      const std::vector<char> every(static_cast<std::size_t>(n), 1);
      REQUIRE(chooser.choose_among(states.col(s), gofresh::Direction::kOut, every, scratch) ==
              chooser.choose(states.col(s), gofresh::Direction::kOut, scratch));
    }
    const std::vector<char> none(static_cast<std::size_t>(n), 0);
    CHECK(chooser.choose_among(states.col(0), gofresh::Direction::kOut, none, scratch) == -1);
    const std::vector<char> short_mask(static_cast<std::size_t>(n - 1), 1);
    CHECK_THROWS_WITH(
        chooser.choose_among(states.col(0), gofresh::Direction::kOut, short_mask, scratch),
        Contains("29 entries for 30 nodes"));
  }
}

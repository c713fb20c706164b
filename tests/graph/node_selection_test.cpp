#include <catch2/catch.hpp>

#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/node_selection.hpp>

#include <algorithm>
#include <vector>

#include "support/graph_toys.hpp"

using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::test::node_states;
using gofresh::test::random_walks;
using DriftModel = gofresh::test::RightDriftModel;

namespace {

// The sequential scan of the definition, for comparison.
std::vector<Index> sequential_nodes(const DriftModel& m, const EpisodeDataset& d,
                                    const gofresh::GraphBuilderConfig& c) {
  std::vector<Index> nodes;
  gofresh::Rng replace = gofresh::Rng(c.seed).split(1);
  for (Index s = 0; s < d.num_states(); ++s) {
    const Matrix<float> x = d.observation(s);
    bool novel = true;
    for (const Index n : nodes) {
      const Matrix<float> y = d.observation(n);
      if (m.logits(x, y)(0) > 0 || m.logits(y, x)(0) > 0) {
        novel = false;
        break;
      }
    }
    if (!novel) continue;
    if (static_cast<Index>(nodes.size()) < c.capacity)
      nodes.push_back(s);
    else if (c.overflow == gofresh::NodeOverflow::kReplaceRandom)
      nodes[static_cast<std::size_t>(gofresh::uniform_int(replace, 0, c.capacity - 1))] = s;
  }
  return nodes;
}

}  // namespace

TEST_CASE("build_graph: node selection equals the sequential definition", "[graph][builder]") {
  const DriftModel model;
  const auto data = random_walks(30, 40, 1);
  for (const auto overflow : {gofresh::NodeOverflow::kStop, gofresh::NodeOverflow::kReplaceRandom})
    for (const Index capacity : {Index{5}, Index{1000}}) {
      const gofresh::GraphBuilderConfig config{
          .capacity = capacity, .overflow = overflow, .seed = 4};
      const auto g = gofresh::build_graph(model, data, config);
      INFO("capacity " << capacity << " overflow " << static_cast<int>(overflow));
      CHECK(node_states(g) == sequential_nodes(model, data, config));
    }
}

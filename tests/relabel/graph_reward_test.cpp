#include <catch2/catch.hpp>

#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/relabel/concepts.hpp>
#include <gofresh/relabel/graph_reward.hpp>

#include <algorithm>
#include <map>
#include <type_traits>
#include <vector>

#include "support/matrix_storage.hpp"
#include "support/relabel_toys.hpp"
#include "support/temp_dir.hpp"

using gofresh::Index;
using gofresh::ReplayBuffer;
using gofresh::Slot;
using gofresh::SlotKind;
using gofresh::Vertex;
using gofresh::test::sigmoid;
using Fixture = gofresh::test::RelabelFixture;

TEST_CASE("GO-FRESH: main rewards follow the formula and are maximal at g = s'",
          "[relabel][gofresh]") {
  Fixture f;
  REQUIRE(f.graph.nn_in == f.graph.nn_out);  // symmetric model
  gofresh::GoFreshRelabeler relabeler(f.data, f.graph, f.model, f.emb,
                                      {.reward_scale = 0.1, .rnet_weight = 1.0});
  ReplayBuffer buffer(f.data, 20000);
  gofresh::Rng rng(2);
  gofresh::fill(relabeler, buffer, rng);
  Index mains = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    REQUIRE(!s.done);  // GO-FRESH has no terminal states
    if (s.kind != SlotKind::kMain) continue;
    ++mains;
    const double hops = f.graph.graph_distance(s.next_state, s.goal);
    const double rho =
        f.model.logits(f.data.observation(s.next_state), f.data.observation(s.goal))(0);
    REQUIRE(s.reward == Approx(0.1 * (-hops + sigmoid(rho) - 1.0)).margin(1e-6));
    // With g = s' the graph term is 0 and the RNet term is at its largest.
    const double best = 0.1 * (sigmoid(f.model.radius) - 1.0);
    REQUIRE(static_cast<double>(s.reward) <= best + 1e-6);
  }
  CHECK(mains > 500);
}

TEST_CASE("GO-FRESH: sub-goals follow the path, edge transitions are real", "[relabel][gofresh]") {
  Fixture f;
  gofresh::GoFreshRelabeler relabeler(f.data, f.graph, f.model, f.emb, {});
  ReplayBuffer buffer(f.data, 30000);
  gofresh::Rng rng(3);
  gofresh::fill(relabeler, buffer, rng);
  const auto& csr = f.graph.graph.topology();
  Index checked = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& main = buffer.slot(i);
    if (main.kind != SlotKind::kMain) continue;
    const Vertex from = f.graph.nn_out[static_cast<std::size_t>(main.next_state)];
    const Vertex to = f.graph.nn_in[static_cast<std::size_t>(main.goal)];
    const auto path = f.graph.paths.path(from, to);
    std::vector<std::int64_t> edge_slots;
    Index subgoals = 0;
    Index j = i + 1;
    for (; j < buffer.capacity() && buffer.slot(j).kind == gofresh::GoFreshSlot::kSubgoal; ++j) {
      const Slot& sub = buffer.slot(j);
      REQUIRE(sub.state == main.state);
      REQUIRE(sub.goal == f.graph.node(path[static_cast<std::size_t>(subgoals)]).state);
      ++subgoals;
    }
    for (; j < buffer.capacity() && buffer.slot(j).kind == gofresh::GoFreshSlot::kEdge; ++j)
      edge_slots.push_back(j);
    const bool complete = j < buffer.capacity() && buffer.slot(j).kind == SlotKind::kMain &&
                          (j % gofresh::kFillRange) != 0;
    if (!complete) continue;  // cut short at the end of a fill range
    ++checked;
    REQUIRE(subgoals == static_cast<Index>(path.size()));
    REQUIRE(subgoals == f.graph.paths.hops(from, to) + 1);
    // One edge slot per path edge with transitions behind it, in path order.
    std::size_t k = 0;
    for (std::size_t p = 0; p + 1 < path.size(); ++p) {
      const auto behind = f.graph.provenance.of(csr.edge_index(path[p], path[p + 1]));
      if (behind.empty()) continue;
      REQUIRE(k < edge_slots.size());
      const Slot& e = buffer.slot(edge_slots[k++]);
      REQUIRE(e.next_state == e.state + 1);
      REQUIRE(f.data.episode_of_state(e.state) == f.data.episode_of_state(e.next_state));
      const auto t = e.state - f.data.episode_of_state(e.state);
      REQUIRE(std::find(behind.begin(), behind.end(), t) != behind.end());
      REQUIRE(e.goal == main.goal);
      const auto a = buffer.action(edge_slots[k - 1]);
      REQUIRE(a[0] == f.data.action(t)(0));
    }
    REQUIRE(k == edge_slots.size());
  }
  CHECK(checked > 100);
}

TEST_CASE("GO-FRESH: rewards decrease with graph distance", "[relabel][gofresh]") {
  Fixture f;
  gofresh::GoFreshRelabeler relabeler(f.data, f.graph, f.model, f.emb,
                                      {.subgoals = false, .edges = false});
  ReplayBuffer buffer(f.data, 20000);
  gofresh::Rng rng(4);
  gofresh::fill(relabeler, buffer, rng);
  std::map<int, std::pair<double, int>> by_hops;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    auto& [sum, n] = by_hops[static_cast<int>(f.graph.graph_distance(s.next_state, s.goal))];
    sum += static_cast<double>(s.reward);
    ++n;
  }
  REQUIRE(by_hops.size() > 4);
  double previous = 1e9;
  for (const auto& [hops, acc] : by_hops) {
    const double mean = acc.first / acc.second;
    INFO("hops " << hops);
    CHECK(mean < previous);
    previous = mean;
  }
  // Ablations: graph only is exactly -c * hops; RNet only has no graph term.
  gofresh::GoFreshRelabeler graph_only(
      f.data, f.graph, f.model, f.emb,
      {.reward = gofresh::GoFreshReward::kGraphOnly, .reward_scale = 0.5});
  gofresh::fill(graph_only, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); i += 17) {
    const Slot& s = buffer.slot(i);
    if (s.kind != SlotKind::kMain) continue;
    REQUIRE(s.reward == Approx(-0.5 * f.graph.graph_distance(s.next_state, s.goal)));
  }
  gofresh::GoFreshRelabeler rnet_only(f.data, f.graph, f.model, f.emb,
                                      {.reward = gofresh::GoFreshReward::kRNetOnly});
  gofresh::fill(rnet_only, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    REQUIRE(buffer.slot(i).kind == SlotKind::kMain);  // no augmentation without a graph
    REQUIRE(buffer.slot(i).reward <= 0.f);
    REQUIRE(buffer.slot(i).reward > -0.1f);
  }
}

TEST_CASE("GO-FRESH: the memory on a user storage gives the same graph and rewards",
          "[relabel][gofresh][graph][concepts]") {
  using gofresh::test::MatrixStorage;
  Fixture f;
  const auto dense = gofresh::build_graph<MatrixStorage>(f.model, f.data, {.capacity = 1000});
  static_assert(std::is_same_v<decltype(dense.graph.topology()), const MatrixStorage&>);
  const auto& csr = f.graph;
  REQUIRE(dense.num_nodes() == csr.num_nodes());
  REQUIRE(dense.num_edges() == csr.num_edges());
  CHECK(csr.num_edges() > 2 * csr.num_nodes());
  for (Vertex v = 0; v < csr.num_nodes(); ++v) {
    CHECK(dense.node(v).state == csr.node(v).state);
    const auto a = dense.out_edges(v);
    const auto b = csr.out_edges(v);
    REQUIRE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
    for (const Vertex w : b) {
      CHECK(dense.edge_number(v, w) == csr.edge_number(v, w));
      const auto ta = dense.transitions_behind(v, w);
      const auto tb = csr.transitions_behind(v, w);
      CHECK(std::equal(ta.begin(), ta.end(), tb.begin(), tb.end()));
    }
  }
  CHECK(dense.edge_number(0, 0) == -1);
  CHECK(dense.nn_out == csr.nn_out);
  CHECK(dense.nn_in == csr.nn_in);
  CHECK(dense.paths.hop_table() == csr.paths.hop_table());

  // Rewards, sub-goals and edge slots: the same buffer, slot for slot.
  gofresh::GoFreshRelabeler on_dense(f.data, dense, f.model, f.emb, {});
  gofresh::GoFreshRelabeler on_csr(f.data, csr, f.model, f.emb, {});
  ReplayBuffer a(f.data, 20000), b(f.data, 20000);
  gofresh::Rng ra(5), rb(5);
  gofresh::fill(on_dense, a, ra);
  gofresh::fill(on_csr, b, rb);
  Index edge_slots = 0;
  for (Index i = 0; i < a.capacity(); ++i) {
    const Slot& x = a.slot(i);
    const Slot& y = b.slot(i);
    REQUIRE(x.state == y.state);
    REQUIRE(x.goal == y.goal);
    REQUIRE(x.kind == y.kind);
    REQUIRE(x.reward == y.reward);
    edge_slots += x.kind == gofresh::GoFreshSlot::kEdge;
  }
  CHECK(edge_slots > 100);

  // The file loads into either storage.
  gofresh::test::TempDir dir;
  gofresh::save_graph(dir / "dense.bin", dense);
  const auto back = gofresh::load_graph<MatrixStorage>(dir / "dense.bin");
  const auto back_csr = gofresh::load_graph(dir / "dense.bin");
  CHECK(back.num_edges() == csr.num_edges());
  CHECK(back.provenance.first_edge == back_csr.provenance.first_edge);
  CHECK(back.provenance.transitions == csr.provenance.transitions);
  for (Vertex v = 0; v < csr.num_nodes(); ++v)
    for (const Vertex w : csr.out_edges(v))
      REQUIRE(back.edge_number(v, w) == csr.edge_number(v, w));
}

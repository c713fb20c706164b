#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/relabel/actionable_models.hpp>
#include <gofresh/relabel/graph_reward.hpp>
#include <gofresh/relabel/hindsight.hpp>
#include <gofresh/relabel/oracle.hpp>

#include <algorithm>
#include <map>
#include <span>
#include <type_traits>

#include "support/temp_dir.hpp"

#include "support/matrix_storage.hpp"
#include "support/toy_data.hpp"

using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::ReplayBuffer;
using gofresh::RowVector;
using gofresh::Slot;
using gofresh::SlotKind;
using gofresh::Vertex;

namespace {

using RadiusModel = gofresh::test::DriftModel;  // drift 0: symmetric, NN_in equals NN_out

EpisodeDataset random_walks(Index episodes, Index length, std::uint64_t seed) {
  return gofresh::test::random_walks(episodes, length, seed,
                                     {.start_x_lo = 0,
                                      .start_x_hi = 8,
                                      .start_y_lo = 0,
                                      .start_y_hi = 8,
                                      .step_x_lo = -0.4f,
                                      .step_x_hi = 0.4f,
                                      .step_y_lo = -0.4f,
                                      .step_y_hi = 0.4f});
}

struct Fixture {
  RadiusModel model;
  EpisodeDataset data = random_walks(60, 80, 1);
  gofresh::ReachabilityGraph graph = gofresh::build_graph(model, data, {.capacity = 1000});
  Matrix<float> emb = gofresh::embed_states(model, data);
};

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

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
      REQUIRE(sub.goal == f.graph.graph.node(path[static_cast<std::size_t>(subgoals)]).state);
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

TEST_CASE("relabelers: a fill does not depend on the thread count", "[relabel]") {
  Fixture f;
  gofresh::GoFreshRelabeler relabeler(f.data, f.graph, f.model, f.emb, {});
  ReplayBuffer one(f.data, 150000), two(f.data, 150000);
  gofresh::set_num_threads(1);
  gofresh::Rng a(5);
  gofresh::fill(relabeler, one, a);
  gofresh::set_num_threads(2);
  gofresh::Rng b(5);
  gofresh::fill(relabeler, two, b);
  for (Index i = 0; i < one.capacity(); ++i) {
    REQUIRE(one.slot(i).state == two.slot(i).state);
    REQUIRE(one.slot(i).goal == two.slot(i).goal);
    REQUIRE(one.slot(i).reward == two.slot(i).reward);
  }
}

TEST_CASE("HER: one reward-1 transition per cut, prefixes toward the cut and the random goal",
          "[relabel][her]") {
  const auto data = random_walks(20, 30, 6);
  gofresh::HERRelabeler her(data, {.reward_scale = 1.0});
  ReplayBuffer buffer(data, 5000);
  gofresh::Rng rng(7);
  gofresh::fill(her, buffer, rng);
  Index cuts = 0;
  for (Index i = 0; i + 1 < buffer.capacity(); ++i) {
    const Slot& r = buffer.slot(i);
    if (r.kind != gofresh::HindsightSlot::kRandomGoal) continue;
    ++cuts;
    REQUIRE(r.reward == 0.f);
    REQUIRE(r.done);
    const Slot& h = buffer.slot(i + 1);
    REQUIRE(h.kind == gofresh::HindsightSlot::kHindsight);
    REQUIRE(h.state == r.state);
    REQUIRE(h.goal == h.next_state);
    REQUIRE(h.reward == 1.f);
    REQUIRE(h.done);
    const Index cut_step = r.state - data.episode_state_begin(data.episode_of_state(r.state));
    Index j = i + 2;
    Index prefix = 0;
    for (;
         j < buffer.capacity() && (buffer.slot(j).kind == gofresh::HindsightSlot::kPrefixToCut ||
                                   buffer.slot(j).kind == gofresh::HindsightSlot::kPrefixToRandom);
         ++j, ++prefix) {
      const Slot& p = buffer.slot(j);
      REQUIRE(p.reward == 0.f);
      REQUIRE(!p.done);
      REQUIRE(p.goal == (p.kind == gofresh::HindsightSlot::kPrefixToCut ? r.next_state : r.goal));
      REQUIRE(data.episode_of_state(p.state) == data.episode_of_state(r.state));
    }
    if (j < buffer.capacity() && j % gofresh::kFillRange != 0) REQUIRE(prefix == 2 * cut_step);
  }
  Index ones = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) ones += buffer.slot(i).reward == 1.f ? 1 : 0;
  CHECK(ones == cuts);  // exactly one reward-1 slot per cut
  CHECK(cuts > 50);
}

// A user's negative-action policy: the NegativeActions concept's two hooks, any action size.
struct MirroredNegatives {
  static constexpr bool kEnabled = true;
  void draw(gofresh::Rng&, std::span<float> action) const {
    for (std::size_t j = 0; j < action.size(); ++j) action[j] = j % 2 == 0 ? 1.f : -1.f;
  }
};
static_assert(gofresh::NegativeActions<MirroredNegatives>);

TEST_CASE("HindsightRelabeler: a user's negative actions plug in, of any action size",
          "[relabel][her][concepts]") {
  // 100-D actions: more than any fixed-size scratch would hold.
  gofresh::EpisodeDataset data(2, 100);
  for (int e = 0; e < 5; ++e)
    data.add_episode(Matrix<float>::Random(2, 11), Matrix<float>::Random(100, 10));
  gofresh::HindsightRelabeler<MirroredNegatives, gofresh::NoGoalChaining> r(data, {});
  ReplayBuffer buffer(data, 400);
  gofresh::Rng rng(3);
  gofresh::fill(r, buffer, rng);
  Index negatives = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    if (buffer.slot(i).kind != gofresh::HindsightSlot::kNegativeAction) continue;
    ++negatives;
    const auto a = buffer.action(i);
    REQUIRE(a.size() == 100);
    CHECK(a[0] == 1.f);
    CHECK(a[99] == -1.f);
  }
  CHECK(negatives == buffer.capacity() / 2);
}

TEST_CASE("HERu: a uniform negative after every slot", "[relabel][her]") {
  const auto data = random_walks(20, 30, 8);
  gofresh::HERURelabeler heru(data, {}, {.low = -1.f, .high = 1.f});
  ReplayBuffer buffer(data, 4000);
  gofresh::Rng rng(9);
  gofresh::fill(heru, buffer, rng);
  for (Index i = 0; i + 1 < buffer.capacity(); i += 2) {
    const Slot& s = buffer.slot(i);
    const Slot& n = buffer.slot(i + 1);
    REQUIRE(s.kind != gofresh::HindsightSlot::kNegativeAction);
    REQUIRE(n.kind == gofresh::HindsightSlot::kNegativeAction);
    REQUIRE(n.state == s.state);
    REQUIRE(n.goal == s.goal);
    REQUIRE(n.reward == 0.f);
    REQUIRE(n.done);
    for (const float a : buffer.action(i + 1)) {
      REQUIRE(a >= -1.f);
      REQUIRE(a < 1.f);
    }
  }
}

TEST_CASE("Actionable Models: chained critic values and policy negatives", "[relabel][am]") {
  const auto data = random_walks(20, 30, 10);
  auto critic = [](const Matrix<float>& obs, const Matrix<float>& act, const Matrix<float>& goal,
                   RowVector<float>& q) { q = obs.row(0) + 10.f * act.row(1) - goal.row(1); };
  auto policy = [](const Matrix<float>& obs, const Matrix<float>& goal, Matrix<float>& act) {
    act.resize(2, obs.cols());
    act.row(0) = obs.row(0) * 0.01f;
    act.row(1) = goal.row(1) * 0.01f;
  };
  auto am = gofresh::make_actionable_models(data, {}, critic, policy);
  ReplayBuffer buffer(data, 4000);
  gofresh::Rng rng(11);
  gofresh::fill(am, buffer, rng);
  Index chained = 0, negatives = 0;
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    const auto a = buffer.action(i);
    const auto obs = data.observation(s.state);
    const auto goal = data.observation(s.goal);
    if (s.kind == gofresh::HindsightSlot::kRandomGoal) {
      ++chained;
      REQUIRE(s.reward == Approx(obs(0) + 10.f * a[1] - goal(1)));
      REQUIRE(s.done);
    }
    if (s.kind == gofresh::HindsightSlot::kNegativeAction) {
      ++negatives;
      REQUIRE(a[0] == Approx(obs(0) * 0.01f));
      REQUIRE(a[1] == Approx(goal(1) * 0.01f));
      REQUIRE(s.reward == 0.f);
    }
  }
  CHECK(chained > 10);
  CHECK(negatives > buffer.capacity() / 2 - 2);
}

TEST_CASE("Oracle relabeler: dense and sparse rewards", "[relabel]") {
  const auto data = random_walks(10, 20, 12);
  auto distance = [](const auto& a, const auto& b) { return static_cast<double>((a - b).norm()); };
  gofresh::OracleRelabeler dense(data, distance, gofresh::OracleReward::kDense, 0.5);
  gofresh::OracleRelabeler sparse(data, distance, gofresh::OracleReward::kSparse, 0.5);
  ReplayBuffer buffer(data, 500);
  gofresh::Rng rng(13);
  gofresh::fill(dense, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    REQUIRE(s.reward ==
            Approx(-distance(data.observation(s.next_state), data.observation(s.goal))));
  }
  gofresh::fill(sparse, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    const double d = distance(data.observation(s.next_state), data.observation(s.goal));
    REQUIRE(s.reward == (d < 0.5 ? 0.f : -1.f));
  }
  // The same distance on state indices, scaled.
  auto by_index = [&](Index a, Index b) {
    return distance(data.observation(a), data.observation(b));
  };
  gofresh::OracleRelabeler indexed(data, by_index, gofresh::OracleReward::kDense, 0.5, 0.1);
  gofresh::fill(indexed, buffer, rng);
  for (Index i = 0; i < buffer.capacity(); ++i) {
    const Slot& s = buffer.slot(i);
    REQUIRE(s.reward == Approx(-0.1 * by_index(s.next_state, s.goal)));
  }
}

TEST_CASE("ReplayBuffer: minibatches gather the slots' observations", "[relabel][buffer]") {
  const auto data = random_walks(5, 10, 14);
  gofresh::HERRelabeler her(data, {});
  ReplayBuffer buffer(data, 300);
  gofresh::Rng rng(15);
  gofresh::fill(her, buffer, rng);
  gofresh::TransitionBatch<float> batch;
  buffer.sample(rng, 64, batch);
  CHECK(batch.obs.cols() == 64);
  CHECK(batch.action.rows() == 2);
  std::vector<Index> idx{0, 1};
  buffer.gather(std::span<const Index>(idx), batch);
  CHECK(batch.obs.col(0) == data.observation(buffer.slot(0).state));
  CHECK(batch.goal.col(1) == data.observation(buffer.slot(1).goal));
  CHECK(batch.not_done(0) == 0.f);  // the random-goal slot is terminal
  CHECK(batch.reward(1) == 1.f);
  CHECK_THROWS_AS(ReplayBuffer(data, 0), std::invalid_argument);
}

TEST_CASE("GO-FRESH: the memory on a user storage gives the same graph and rewards",
          "[relabel][gofresh][graph][concepts]") {
  using gofresh::test::MatrixStorage;
  Fixture f;
  const auto dense = gofresh::build_graph<MatrixStorage>(f.model, f.data, {.capacity = 1000});
  static_assert(std::is_same_v<decltype(dense.graph.topology()), const MatrixStorage&>);
  const auto& csr = f.graph;
  REQUIRE(dense.num_nodes() == csr.num_nodes());
  REQUIRE(dense.graph.num_edges() == csr.graph.num_edges());
  CHECK(csr.graph.num_edges() > 2 * csr.num_nodes());
  for (Vertex v = 0; v < csr.num_nodes(); ++v) {
    CHECK(dense.graph.node(v).state == csr.graph.node(v).state);
    const auto a = dense.graph.out_edges(v);
    const auto b = csr.graph.out_edges(v);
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
  CHECK(back.graph.num_edges() == csr.graph.num_edges());
  CHECK(back.provenance.first_edge == back_csr.provenance.first_edge);
  CHECK(back.provenance.transitions == csr.provenance.transitions);
  for (Vertex v = 0; v < csr.num_nodes(); ++v)
    for (const Vertex w : csr.graph.out_edges(v))
      REQUIRE(back.edge_number(v, w) == csr.edge_number(v, w));
}

#include <catch2/catch.hpp>

#include <gofresh/data/replay_buffer.hpp>
#include <gofresh/relabel/concepts.hpp>
#include <gofresh/relabel/hindsight.hpp>

#include <algorithm>
#include <span>
#include <vector>

#include "support/relabel_toys.hpp"

using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::ReplayBuffer;
using gofresh::Slot;
using gofresh::test::relabel_walks;

TEST_CASE("HER: one reward-1 transition per cut, prefixes toward the cut and the random goal",
          "[relabel][her]") {
  const auto data = relabel_walks(20, 30, 6);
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
  const auto data = relabel_walks(20, 30, 8);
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

#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/reachability/pair_sampler.hpp>

using gofresh::EpisodeDataset;
using gofresh::Index;
using gofresh::PairSampler;
using gofresh::Split;

namespace {

// A chain dataset: episode e has `length` transitions; the observation of step i is (e, i).
EpisodeDataset chain_dataset(Index episodes, Index length) {
  EpisodeDataset d(2, 1);
  for (Index e = 0; e < episodes; ++e) {
    gofresh::Matrix<float> obs(2, length + 1);
    for (Index i = 0; i <= length; ++i) obs.col(i) << static_cast<float>(e), static_cast<float>(i);
    d.add_episode(obs, gofresh::Matrix<float>::Zero(1, length));
  }
  return d;
}

struct Where {
  Index episode, step;
};
Where where(const EpisodeDataset& d, Index s) {
  return {static_cast<Index>(d.observation(s)(0)), static_cast<Index>(d.observation(s)(1))};
}

}  // namespace

TEST_CASE("PairSampler: every directed label matches the definition", "[reachability][sampler]") {
  const auto data = chain_dataset(40, 30);
  const PairSampler sampler(data, {.tau_reach = 5});
  CHECK(sampler.train_episodes() == 38);  // int(40 * 0.05) = 2 validation episodes
  gofresh::Rng rng(1);
  Index positives = 0, same_episode_negatives = 0, in_window_negatives = 0;
  const Index n = 40000;
  for (Index k = 0; k < n; ++k) {
    const auto p = sampler.sample(rng, Split::kTrain);
    const auto a = where(data, p.from);
    const auto b = where(data, p.to);
    REQUIRE(a.episode < 38);
    REQUIRE(b.episode < 38);
    const bool reachable = a.episode == b.episode && b.step >= a.step && b.step - a.step <= 5;
    if (p.positive) {
      ++positives;
      REQUIRE(reachable);  // includes the identity pair b.step == a.step
    } else {
      if (a.episode == b.episode) ++same_episode_negatives;
      // Only a cross-episode draw that lands on the same episode by chance may be reachable.
      if (reachable) ++in_window_negatives;
    }
  }
  CHECK(positives == Approx(n / 2).epsilon(0.03));
  // Half the negatives are in-episode, plus the cross draws that pick the same episode.
  CHECK(same_episode_negatives == Approx((n / 2) * (0.5 + 0.5 / 38)).epsilon(0.05));
  CHECK(in_window_negatives < n / 200);
  // Validation pairs come from the last two episodes only.
  for (int k = 0; k < 1000; ++k) {
    const auto p = sampler.sample(rng, Split::kValidation);
    REQUIRE(where(data, p.from).episode >= 38);
    REQUIRE(where(data, p.to).episode >= 38);
  }
}

TEST_CASE(
    "PairSampler: earlier states are negatives in the directed case, positives when "
    "symmetric",
    "[reachability][sampler]") {
  const auto data = chain_dataset(10, 20);
  const PairSampler directed(data, {.tau_reach = 3, .valid_ratio = 0});
  const PairSampler symmetric(data, {.tau_reach = 3, .directed = false, .valid_ratio = 0});
  gofresh::Rng rng(2);
  Index backward_positives = 0;
  for (int k = 0; k < 20000; ++k) {
    const auto p = directed.sample(rng, Split::kTrain);
    const auto a = where(data, p.from);
    const auto b = where(data, p.to);
    if (p.positive) REQUIRE(b.step >= a.step);
    const auto q = symmetric.sample(rng, Split::kTrain);
    const auto c = where(data, q.from);
    const auto d = where(data, q.to);
    if (q.positive) {
      REQUIRE(c.episode == d.episode);
      REQUIRE(std::abs(c.step - d.step) <= 3);
      if (d.step < c.step) ++backward_positives;
    }
  }
  CHECK(backward_positives > 1000);
}

TEST_CASE("PairSampler: sample_many is deterministic across thread counts",
          "[reachability][sampler]") {
  const auto data = chain_dataset(20, 50);
  const PairSampler sampler(data, {.tau_reach = 5});
  auto draw = [&](int threads) {
    gofresh::set_num_threads(threads);
    gofresh::Rng rng(9);
    const auto pairs = sampler.sample_many(rng, 20000, Split::kTrain);
    std::vector<Index> flat;
    for (const auto& p : pairs) flat.insert(flat.end(), {p.from, p.to, p.positive ? 1 : 0});
    return flat;
  };
  const auto one = draw(1);
  const auto two = draw(2);
  gofresh::set_num_threads(2);
  CHECK(one == two);
}

TEST_CASE("PairSampler: impossible configurations are rejected", "[reachability][sampler]") {
  const auto data = chain_dataset(4, 5);
  CHECK_THROWS_WITH(
      PairSampler(data, {.tau_reach = 5}),
      Catch::Matchers::Contains("episode 0") && Catch::Matchers::Contains("tau_reach"));
  CHECK_THROWS_WITH(PairSampler(data, {.tau_reach = 3, .directed = false}),
                    Catch::Matchers::Contains("negative might not exist"));
  CHECK_THROWS_WITH(PairSampler(data, {.tau_reach = 0}), Catch::Matchers::Contains("tau_reach"));
  CHECK_THROWS_WITH(PairSampler(data, {.tau_reach = 1, .neg_ratio = 1.5}),
                    Catch::Matchers::Contains("neg_ratio"));
  const EpisodeDataset empty(2, 1);
  CHECK_THROWS_WITH(PairSampler(empty, {.tau_reach = 1}), Catch::Matchers::Contains("no episodes"));
  const PairSampler no_val(data, {.tau_reach = 1, .valid_ratio = 0});
  gofresh::Rng rng(0);
  CHECK_THROWS_WITH(no_val.sample(rng, Split::kValidation),
                    Catch::Matchers::Contains("validation split has no episodes"));
}

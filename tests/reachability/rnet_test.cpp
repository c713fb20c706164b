#include <catch2/catch.hpp>

#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/reachability/node_query.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>

#include "support/gradient_check.hpp"
#include "support/temp_dir.hpp"

using gofresh::Index;
using gofresh::Matrix;
using gofresh::RNetConfig;
using gofresh::Rng;
using gofresh::RowVector;
using gofresh::SiameseRNet;

static_assert(gofresh::FastReachabilityModel<gofresh::FoldedRNet<float>>);
static_assert(gofresh::FastReachabilityModel<gofresh::FoldedRNet<double>>);
static_assert(!gofresh::ReachabilityModel<SiameseRNet<float>>);  // training form: not const

namespace {

// The maze's preset, and the walker's sizes (its preset lives with the MuJoCo environment).
RNetConfig maze_config() { return gofresh::envs::umaze_rnet_config(); }
RNetConfig walker_config() { return {24, 15, 128, 128, 3, 4}; }

// Archetype: the least a type must provide to be a ReachabilityModel.
struct ReachabilityArchetype {
  using scalar_type = float;
  Matrix<float> embed(const Matrix<float>& x) const { return x; }
  RowVector<float> logits(const Matrix<float>& a, const Matrix<float>& b) const {
    return -(a - b).colwise().norm();
  }
};
static_assert(gofresh::ReachabilityModel<ReachabilityArchetype>);
static_assert(gofresh::check_reachability_model<ReachabilityArchetype>());
static_assert(gofresh::check_reachability_model<gofresh::FoldedRNet<double>>());
static_assert(!gofresh::FastReachabilityModel<ReachabilityArchetype>);

// Trains a few steps so BatchNorm statistics and weights are away from their initial values.
template <class S>
void warm_up(SiameseRNet<S>& net, Rng& rng, int steps = 20) {
  Matrix<S> a(net.config().obs_dim, 64), b(net.config().obs_dim, 64);
  gofresh::nn::Adam<S> adam(net.parameters(), {.lr = 1e-2});
  for (int k = 0; k < steps; ++k) {
    gofresh::fill_uniform(rng, a, S(-2), S(2));
    gofresh::fill_uniform(rng, b, S(-2), S(2));
    adam.zero_grad();
    const RowVector<S> l = net.forward(a, b);
    net.backward(RowVector<S>(l.array() * S(0.01) + S(0.1)));
    adam.step();
  }
}

}  // namespace

TEST_CASE("SiameseRNet: architecture sizes follow the reference", "[reachability][rnet]") {
  Rng rng(1);
  SiameseRNet<float> maze(maze_config(), rng);
  CHECK(maze.encoder().linear(0).in_dim() == 3);
  CHECK(maze.encoder().linear(0).out_dim() == 64);
  CHECK(maze.encoder().linear(2).out_dim() == 16);
  CHECK(maze.comparator().linear(0).in_dim() == 32);
  CHECK(maze.comparator().linear(0).out_dim() == 16);
  CHECK(maze.comparator().linear(1).out_dim() == 1);
  SiameseRNet<float> walker(walker_config(), rng);
  CHECK(walker.encoder().linear(0).in_dim() == 15);
  CHECK(walker.comparator().num_hidden() == 3);
  CHECK(walker.comparator().linear(0).in_dim() == 256);
  CHECK(walker.comparator().linear(3).out_dim() == 1);
  CHECK_THROWS_WITH(SiameseRNet<float>(RNetConfig{.obs_dim = 3, .dims_to_keep = 4}, rng),
                    Catch::Matchers::Contains("dims_to_keep"));
}

TEST_CASE("SiameseRNet: gradients of the whole network match finite differences",
          "[reachability][rnet][gradient]") {
  Rng rng(2);
  const RNetConfig config{.obs_dim = 4,
                          .dims_to_keep = 3,
                          .feat_size = 3,
                          .hidden_size = 5,
                          .n_layers = 3,
                          .comp_n_layers = 3};
  SiameseRNet<double> net(config, rng);
  warm_up(net, rng, 5);
  for (const bool training : {true, false}) {
    net.set_training(training);
    Matrix<double> x = gofresh::test::random_matrix(rng, 8, 6) * 2.0;  // [from; to] stacked
    const auto result = gofresh::test::check_gradients(
        net.parameters(), x,
        [&](const Matrix<double>& in) {
          const Matrix<double> from = in.topRows(4);
          const Matrix<double> to = in.bottomRows(4);
          return Matrix<double>(net.forward(from, to));
        },
        [&](const Matrix<double>& dy) {
          net.backward(RowVector<double>(dy.row(0)));
          return Matrix<double>();
        },
        rng);
    INFO("training=" << training);
    CHECK(result.max_param_error < 1e-6);
  }
}

TEST_CASE("FoldedRNet: fast paths equal the plain eval-mode forward", "[reachability][rnet]") {
  Rng rng(3);
  for (const auto& config : {maze_config(), walker_config()}) {
    SiameseRNet<float> net(config, rng);
    warm_up(net, rng);
    net.set_training(false);
    Matrix<float> a(config.obs_dim, 300), b(config.obs_dim, 300);
    gofresh::fill_uniform(rng, a, -2.f, 2.f);
    gofresh::fill_uniform(rng, b, -2.f, 2.f);
    const RowVector<float> plain = net.forward(a, b);
    const auto folded = net.fold();
    const Matrix<float> ea = folded.embed(a);
    const Matrix<float> eb = folded.embed(b);
    const RowVector<float> split = folded.logits(ea, eb);
    const RowVector<float> concat = folded.logits_concatenated(ea, eb);
    CHECK((split - plain).cwiseAbs().maxCoeff() < 1e-5f * (1 + plain.cwiseAbs().maxCoeff()));
    CHECK((concat - plain).cwiseAbs().maxCoeff() < 1e-5f * (1 + plain.cwiseAbs().maxCoeff()));
    // One against many, both directions, fast vs generic path.
    const gofresh::NodeQuery<gofresh::FoldedRNet<float>> query(folded, eb);
    RowVector<float> fast, generic;
    for (const auto dir : {gofresh::Direction::kOut, gofresh::Direction::kIn}) {
      query.logits(ea.col(7), dir, fast);
      query.generic_logits(ea.col(7), dir, generic);
      CHECK((fast - generic).cwiseAbs().maxCoeff() < 1e-5f * (1 + generic.cwiseAbs().maxCoeff()));
    }
    query.logits(ea.col(7), gofresh::Direction::kOut, fast);
    CHECK(std::abs(fast(7) - plain(7)) < 1e-5f * (1 + std::abs(plain(7))));
    // Direction kIn scores node -> state: entry 7 is R(b_7 -> a_7).
    const RowVector<float> reverse = net.forward(b, a);
    query.logits(ea.col(7), gofresh::Direction::kIn, fast);
    CHECK(std::abs(fast(7) - reverse(7)) < 1e-5f * (1 + std::abs(reverse(7))));
  }
}

TEST_CASE("NodeQuery: the generic path serves a user model", "[reachability][concepts]") {
  const ReachabilityArchetype model;
  Matrix<float> nodes(2, 3);
  nodes << 0, 1, 5, 0, 0, 0;
  const gofresh::NodeQuery<ReachabilityArchetype> query(model, nodes);
  RowVector<float> scratch;
  const auto [best, logit] =
      query.best(Eigen::Vector2f(0.9f, 0.f), gofresh::Direction::kOut, scratch);
  CHECK(best == 1);
  CHECK(logit == Approx(-0.1f));
}

TEST_CASE("RNet: save/load round trip is exact", "[reachability][rnet]") {
  gofresh::test::TempDir dir;
  Rng rng(4);
  SiameseRNet<float> net(maze_config(), rng);
  warm_up(net, rng);
  net.set_training(false);
  gofresh::save_rnet(dir / "rnet.bin", net);
  auto back = gofresh::load_rnet<float>(dir / "rnet.bin");
  CHECK(back.config() == net.config());
  CHECK(!back.is_training());
  const auto p = net.parameters();
  const auto q = back.parameters();
  REQUIRE(p.size() == q.size());
  for (std::size_t i = 0; i < p.size(); ++i) CHECK(*p[i].value == *q[i].value);
  Matrix<float> a(7, 10), b(7, 10);
  gofresh::fill_uniform(rng, a, -1.f, 1.f);
  gofresh::fill_uniform(rng, b, -1.f, 1.f);
  CHECK(RowVector<float>(net.forward(a, b)) == RowVector<float>(back.forward(a, b)));
  std::string bytes = gofresh::read_file(dir / "rnet.bin");
  gofresh::write_file_atomic(dir / "bad.bin", bytes.substr(0, bytes.size() - 10));
  CHECK_THROWS_WITH(gofresh::load_rnet<float>(dir / "bad.bin"),
                    Catch::Matchers::Contains("bad.bin"));
}

TEST_CASE("RNet: learns a directed chain (R(s_i -> s_i+2) high, reverse low)",
          "[reachability][rnet][learning]") {
  // Episodes of 12 states walking right by 0.1 per step from a random start in [0, 1]. All
  // negatives are drawn in-episode (in_traj_ratio 1), so a position alone never makes a pair
  // ambiguous: what is left to learn is the window and its direction.
  gofresh::EpisodeDataset data(1, 1);
  Rng rng(5);
  for (int e = 0; e < 3000; ++e) {
    const float start = gofresh::uniform(rng, 0.f, 1.f);
    Matrix<float> obs(1, 12);
    for (int i = 0; i < 12; ++i) obs(0, i) = start + 0.1f * static_cast<float>(i);
    data.add_episode(obs, Matrix<float>::Zero(1, 11));
  }
  const gofresh::PairSampler sampler(data, {.tau_reach = 5, .in_traj_ratio = 1.0});
  const RNetConfig config{.obs_dim = 1,
                          .dims_to_keep = 1,
                          .feat_size = 16,
                          .hidden_size = 64,
                          .n_layers = 3,
                          .comp_n_layers = 2};
  SiameseRNet<float> net(config, rng);
  const auto history = gofresh::train_rnet(
      net, data, sampler, {.epochs = 20, .train_pairs = 100000, .val_pairs = 10000, .seed = 1});
  CHECK(history.back().val_accuracy > 0.85);
  CHECK(history.back().train_loss < history.front().train_loss);
  const auto folded = net.fold();
  Matrix<float> s(1, 3);
  s << 0.6f, 0.8f, 1.4f;  // s_i, s_i+2 and s_i+8 of an episode
  const Matrix<float> e = folded.embed(s);
  const RowVector<float> forward = folded.logits(e.col(0), e.col(1));
  const RowVector<float> backward = folded.logits(e.col(1), e.col(0));
  const RowVector<float> far = folded.logits(e.col(0), e.col(2));
  CHECK(forward(0) > 0.f);
  CHECK(backward(0) < 0.f);
  CHECK(far(0) < 0.f);
}

TEST_CASE("train_rnet: restores the caller's subnormal mode", "[reachability][rnet]") {
  gofresh::EpisodeDataset data(1, 1);
  Rng rng(2);
  for (int e = 0; e < 20; ++e) {
    Matrix<float> obs(1, 8);
    for (int i = 0; i < 8; ++i) obs(0, i) = 0.1f * static_cast<float>(e + i);
    data.add_episode(obs, Matrix<float>::Zero(1, 7));
  }
  const gofresh::PairSampler sampler(data, {.tau_reach = 2});
  for (const bool caller : {false, true}) {
    for (const bool flush : {false, true}) {
      SiameseRNet<float> net({.obs_dim = 1, .dims_to_keep = 1}, rng);
      gofresh::set_flush_denormals(caller);
      (void)gofresh::train_rnet(net, data, sampler,
                                {.batch_size = 32,
                                 .epochs = 1,
                                 .train_pairs = 64,
                                 .val_pairs = 0,
                                 .flush_denormals = flush});
      CHECK(gofresh::flushes_denormals() == (caller && gofresh::kCanFlushDenormals));
    }
  }
  gofresh::set_flush_denormals(false);
}

TEST_CASE("SiameseRNet: a training step updates the running statistics with a's batch, then b's",
          "[reachability][rnet]") {
  // The two sides run at the same time; the statistics must still be the reference's
  // sequential ones: the encoder's pass on a, then on b, each from what the last one left.
  gofresh::set_num_threads(2);
  Rng rng(11);
  SiameseRNet<float> net(maze_config(), rng);
  warm_up(net, rng, 3);
  net.set_training(true);
  Matrix<float> a(7, 96), b(7, 96);
  gofresh::fill_uniform(rng, a, -2.f, 2.f);
  gofresh::fill_uniform(rng, b, -1.f, 3.f);
  auto expected = net.encoder();
  (void)expected.forward(a.topRows(3));
  (void)expected.forward(b.topRows(3));
  (void)net.forward(a, b);
  for (std::size_t i = 0; i < expected.num_hidden(); ++i) {
    CHECK(net.encoder().norm(i).running_mean() == expected.norm(i).running_mean());
    CHECK(net.encoder().norm(i).running_var() == expected.norm(i).running_var());
  }
  // Evaluation mode after training uses those statistics on both sides.
  net.set_training(false);
  const RowVector<float> l = net.forward(a, b);
  const RowVector<float> swapped = net.forward(b, a);
  const auto folded = net.fold();
  const RowVector<float> fl = folded.logits(folded.embed(a), folded.embed(b));
  const RowVector<float> fs = folded.logits(folded.embed(b), folded.embed(a));
  CHECK((l - fl).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK((swapped - fs).cwiseAbs().maxCoeff() < 1e-4f);
}

TEST_CASE("train_rnet: the same network on 1 and 2 threads, bit for bit", "[reachability][rnet]") {
  gofresh::EpisodeDataset data(7, 2);
  Rng data_rng(4);
  for (int e = 0; e < 40; ++e) {
    Matrix<float> obs(7, 30);
    gofresh::fill_uniform(data_rng, obs, -1.f, 1.f);
    data.add_episode(obs, Matrix<float>::Zero(2, 29));
  }
  const gofresh::PairSampler sampler(data, {.tau_reach = 4});
  auto train = [&](int threads) {
    gofresh::set_num_threads(threads);
    Rng rng(8);
    SiameseRNet<float> net(maze_config(), rng);
    (void)gofresh::train_rnet(net, data, sampler,
                              {.epochs = 2, .train_pairs = 4096, .val_pairs = 512, .seed = 3});
    std::vector<Matrix<float>> out;
    for (const auto& p : net.parameters()) out.push_back(*p.value);
    for (const auto& p : net.buffers()) out.push_back(*p.value);
    return out;
  };
  const auto one = train(1);
  const auto two = train(2);
  gofresh::set_num_threads(2);
  REQUIRE(one.size() == two.size());
  for (std::size_t i = 0; i < one.size(); ++i) CHECK(one[i] == two[i]);
}

#include <catch2/catch.hpp>

#include <gofresh/nn/batch_norm.hpp>
#include <gofresh/nn/linear.hpp>

#include "support/gradient_check.hpp"

using gofresh::Matrix;
using gofresh::Rng;
using gofresh::nn::BatchNorm1d;

namespace {

// Perturb gamma/beta away from their (1, 0) defaults so the checks exercise them.
void randomise(BatchNorm1d<double>& bn, Rng& rng) {
  gofresh::fill_uniform(rng, bn.gamma(), 0.5, 1.5);
  gofresh::fill_uniform(rng, bn.beta(), -0.5, 0.5);
}

}  // namespace

TEST_CASE("BatchNorm1d: training mode normalises with batch statistics", "[nn][batchnorm]") {
  Rng rng(1);
  BatchNorm1d<double> bn(3);
  Matrix<double> x = gofresh::test::random_matrix(rng, 3, 50) * 4.0;
  x.array() += 2.0;
  const Matrix<double> y = bn.forward(x);
  for (gofresh::Index f = 0; f < 3; ++f) {
    CHECK(y.row(f).mean() == Approx(0.0).margin(1e-12));
    // Biased variance 1 up to eps.
    CHECK(y.row(f).array().square().mean() == Approx(1.0).epsilon(1e-4));
  }
}

TEST_CASE("BatchNorm1d: running statistics follow PyTorch's update", "[nn][batchnorm]") {
  Rng rng(2);
  BatchNorm1d<double> bn(2, {.momentum = 0.1, .eps = 1e-5});
  Eigen::Vector2d rm = Eigen::Vector2d::Zero();
  Eigen::Vector2d rv = Eigen::Vector2d::Ones();
  for (int step = 0; step < 7; ++step) {
    const Matrix<double> x = gofresh::test::random_matrix(rng, 2, 10) * (step + 1.0);
    (void)bn.forward(x);
    for (int f = 0; f < 2; ++f) {
      const double mean = x.row(f).mean();
      double ss = 0;
      for (int j = 0; j < 10; ++j) ss += (x(f, j) - mean) * (x(f, j) - mean);
      rm(f) = 0.9 * rm(f) + 0.1 * mean;
      rv(f) = 0.9 * rv(f) + 0.1 * ss / 9.0;  // unbiased
    }
  }
  CHECK(bn.running_mean().col(0).isApprox(rm, 1e-12));
  CHECK(bn.running_var().col(0).isApprox(rv, 1e-12));
}

TEST_CASE("BatchNorm1d: rebase_running_statistics redoes the update from another layer's",
          "[nn][batchnorm]") {
  // Two layers start from the same statistics and see batches a and b at the same time; the
  // rebased second layer ends where one layer that saw a, then b, ends.
  Rng rng(3);
  BatchNorm1d<double> first(3), second(3), sequential(3);
  const Matrix<double> a = gofresh::test::random_matrix(rng, 3, 12) * 2.0;
  const Matrix<double> b = gofresh::test::random_matrix(rng, 3, 12) + Matrix<double>::Ones(3, 12);
  (void)first.forward(a);
  (void)second.forward(b);
  second.rebase_running_statistics(first);
  (void)sequential.forward(a);
  (void)sequential.forward(b);
  CHECK(second.running_mean() == sequential.running_mean());
  CHECK(second.running_var() == sequential.running_var());
  // A layer of another size is refused by name of both sizes.
  BatchNorm1d<double> wider(4);
  (void)second.forward(b);
  CHECK_THROWS_WITH(second.rebase_running_statistics(wider),
                    Catch::Matchers::Contains("4 features") && Catch::Matchers::Contains("3 here"));
  // After an evaluation-mode forward there is no training update to redo.
  second.set_training(false);
  (void)second.forward(a);
  CHECK_THROWS_AS(second.rebase_running_statistics(first), std::invalid_argument);
}

TEST_CASE("BatchNorm1d: eval mode uses running statistics and equals its folded affine map",
          "[nn][batchnorm]") {
  Rng rng(3);
  BatchNorm1d<double> bn(4);
  randomise(bn, rng);
  for (int i = 0; i < 5; ++i) {
    const Matrix<double> batch = gofresh::test::random_matrix(rng, 4, 32);
    (void)bn.forward(batch);
  }
  bn.set_training(false);
  const Matrix<double> x = gofresh::test::random_matrix(rng, 4, 9);
  const Matrix<double> y = bn.forward(x);
  Matrix<double> expected(4, 9);
  for (int f = 0; f < 4; ++f)
    for (int j = 0; j < 9; ++j)
      expected(f, j) = bn.gamma()(f, 0) * (x(f, j) - bn.running_mean()(f, 0)) /
                           std::sqrt(bn.running_var()(f, 0) + 1e-5) +
                       bn.beta()(f, 0);
  CHECK(y.isApprox(expected, 1e-12));
  const auto affine = bn.fold();
  CHECK(y.isApprox((affine.scale.asDiagonal() * x).colwise() + affine.shift, 1e-12));
  // Eval mode does not touch the running statistics; a single sample is fine.
  const Matrix<double> rm = bn.running_mean();
  const Matrix<double> one = gofresh::test::random_matrix(rng, 4, 1);
  (void)bn.forward(one);
  CHECK(bn.running_mean() == rm);
  // Training mode on a single sample is refused, as in PyTorch.
  bn.set_training(true);
  CHECK_THROWS_AS(bn.forward(one), std::invalid_argument);
}

TEST_CASE("BatchNorm1d: gradients match finite differences in both modes",
          "[nn][batchnorm][gradient]") {
  Rng rng(4);
  for (const bool training : {true, false}) {
    BatchNorm1d<double> bn(3);
    randomise(bn, rng);
    for (int i = 0; i < 3; ++i) {
      const Matrix<double> batch = gofresh::test::random_matrix(rng, 3, 16);
      (void)bn.forward(batch);
    }
    bn.set_training(training);
    const auto x = gofresh::test::random_matrix(rng, 3, 7);
    const auto result = gofresh::test::check_module_gradients(bn, x, rng);
    INFO("training=" << training);
    CHECK(result.max_param_error < 1e-6);
    CHECK(result.max_input_error < 1e-6);
  }
}

TEST_CASE("BatchNorm1d: bad configuration is rejected", "[nn][batchnorm]") {
  CHECK_THROWS_WITH(BatchNorm1d<float>(0), Catch::Matchers::Contains("features"));
  CHECK_THROWS_WITH(BatchNorm1d<float>(3, {.momentum = 1.5}),
                    Catch::Matchers::Contains("momentum") && Catch::Matchers::Contains("1.5"));
  CHECK_THROWS_WITH(BatchNorm1d<float>(3, {.eps = 0}), Catch::Matchers::Contains("eps"));
}

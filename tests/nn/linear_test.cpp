#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/nn/linear.hpp>

#include "support/gradient_check.hpp"

using gofresh::Matrix;
using gofresh::Rng;
using gofresh::nn::Init;
using gofresh::nn::Linear;

TEST_CASE("Linear: forward is W x + b", "[nn][linear]") {
  Rng rng(1);
  Linear<double> layer(3, 2, rng);
  Matrix<double> x = gofresh::test::random_matrix(rng, 3, 4);
  const Matrix<double> y = layer.forward(x);
  const Matrix<double> expected = (layer.weight() * x).colwise() + layer.bias().col(0);
  CHECK(y.isApprox(expected, 1e-14));
}

TEST_CASE("Linear: gradients match finite differences", "[nn][linear][gradient]") {
  Rng rng(2);
  for (const auto batch : {1, 5, 300, 600}) {  // 300 and 600 span several batch chunks
    Linear<double> layer(4, 3, rng);
    const auto x = gofresh::test::random_matrix(rng, 4, batch);
    const auto result = gofresh::test::check_module_gradients(layer, x, rng);
    CHECK(result.max_param_error < 1e-6);
    CHECK(result.max_input_error < 1e-6);
  }
}

TEST_CASE("Linear: initialisation ranges", "[nn][linear]") {
  Rng rng(3);
  Linear<double> torch_default(100, 50, rng);
  const double bound = 1.0 / std::sqrt(100.0);
  CHECK(torch_default.weight().cwiseAbs().maxCoeff() <= bound);
  CHECK(torch_default.weight().cwiseAbs().maxCoeff() > 0.9 * bound);
  CHECK(torch_default.bias().cwiseAbs().maxCoeff() <= bound);
  Linear<double> xavier(100, 50, rng, Init::kXavierUniform);
  const double a = std::sqrt(6.0 / 150.0);
  CHECK(xavier.weight().cwiseAbs().maxCoeff() <= a);
  CHECK(xavier.weight().cwiseAbs().maxCoeff() > 0.9 * a);
  CHECK(xavier.bias().isZero());
  // Var of U(-a, a) is a^2 / 3.
  CHECK(xavier.weight().array().square().mean() == Approx(a * a / 3).epsilon(0.05));
  CHECK_THROWS_AS(Linear<double>(0, 3, rng), std::invalid_argument);
}

TEST_CASE("Linear: results do not depend on the thread count", "[nn][linear][determinism]") {
  auto run = [](int threads) {
    gofresh::set_num_threads(threads);
    Rng rng(4);
    Linear<float> layer(64, 64, rng);
    Matrix<float> x(64, 2000);
    gofresh::fill_uniform(rng, x, -1.f, 1.f);
    Matrix<float> y = layer.forward(x);
    (void)layer.backward(y);
    return std::make_pair(y, Matrix<float>(layer.weight_grad()));
  };
  const auto [y1, g1] = run(1);
  const auto [y2, g2] = run(2);
  gofresh::set_num_threads(2);
  CHECK(y1 == y2);
  CHECK(g1 == g2);
}

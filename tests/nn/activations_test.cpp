#include <catch2/catch.hpp>

#include <gofresh/nn/activations.hpp>

#include "support/gradient_check.hpp"

using gofresh::Matrix;
using gofresh::Rng;

TEMPLATE_TEST_CASE("activations: gradients match finite differences", "[nn][activation][gradient]",
                   gofresh::nn::Tanh<double>, gofresh::nn::ReLU<double>) {
  Rng rng(1);
  TestType layer;
  Matrix<double> x = gofresh::test::random_matrix(rng, 5, 300) * 2.0;
  // Keep ReLU inputs away from the kink, where the derivative is undefined.
  x = x.unaryExpr([](double v) { return std::abs(v) < 1e-3 ? 0.5 : v; });
  const auto result = gofresh::test::check_module_gradients(layer, x, rng);
  CHECK(result.max_input_error < 1e-6);
}

TEST_CASE("activations: values", "[nn][activation]") {
  Matrix<float> x(1, 4);
  x << -2.f, -0.f, 0.5f, 3.f;
  gofresh::nn::ReLU<float> relu;
  gofresh::nn::Tanh<float> tanh_layer;
  const Matrix<float> r = relu.forward(x);
  CHECK(r(0, 0) == 0.f);
  CHECK(r(0, 2) == 0.5f);
  CHECK(r(0, 3) == 3.f);
  const Matrix<float> t = tanh_layer.forward(x);
  CHECK(t(0, 3) == Approx(std::tanh(3.0)).epsilon(1e-6));
}

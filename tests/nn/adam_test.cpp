#include <catch2/catch.hpp>

#include <gofresh/nn/adam.hpp>

#include <cmath>

using gofresh::Matrix;
using gofresh::nn::Adam;
using gofresh::nn::Parameter;

TEST_CASE("Adam: steps on a quadratic match hand-computed values", "[nn][adam]") {
  // f(theta) = 0.5 * theta^2 per entry, so the gradient is theta.
  Matrix<double> theta(2, 1);
  theta << 1.0, -2.0;
  Matrix<double> grad = Matrix<double>::Zero(2, 1);
  const double lr = 0.1, b1 = 0.9, b2 = 0.999, eps = 1e-8, wd = 0.01;
  Adam<double> adam({Parameter<double>{&theta, &grad, "theta"}},
                    {.lr = lr, .beta1 = b1, .beta2 = b2, .eps = eps, .weight_decay = wd});
  double th[2] = {1.0, -2.0}, m[2] = {0, 0}, v[2] = {0, 0};
  for (int t = 1; t <= 5; ++t) {
    grad = theta;  // dL/dtheta of the quadratic
    adam.step();
    for (int i = 0; i < 2; ++i) {
      const double g = th[i] + wd * th[i];
      m[i] = b1 * m[i] + (1 - b1) * g;
      v[i] = b2 * v[i] + (1 - b2) * g * g;
      const double mhat = m[i] / (1 - std::pow(b1, t));
      const double vhat = v[i] / (1 - std::pow(b2, t));
      th[i] -= lr * mhat / (std::sqrt(vhat) + eps);
    }
    CHECK(theta(0) == Approx(th[0]).epsilon(1e-12));
    CHECK(theta(1) == Approx(th[1]).epsilon(1e-12));
  }
  // The first Adam step moves each entry by about lr, whatever the gradient's scale.
  Matrix<double> p(1, 1);
  p << 3.0;
  Matrix<double> g(1, 1);
  g << 1e-3;
  Adam<double> fresh({Parameter<double>{&p, &g, "p"}}, {.lr = 0.01});
  fresh.step();
  CHECK(p(0) == Approx(2.99).epsilon(1e-6));
  CHECK(fresh.steps() == 1);
}

TEST_CASE("Adam: state save/load resumes identically", "[nn][adam]") {
  Matrix<float> a = Matrix<float>::Constant(3, 2, 0.5f);
  Matrix<float> ga = Matrix<float>::Constant(3, 2, 0.1f);
  Matrix<float> b = a;
  Matrix<float> gb = ga;
  Adam<float> x({Parameter<float>{&a, &ga, "a"}}, {});
  Adam<float> y({Parameter<float>{&b, &gb, "b"}}, {});
  for (int i = 0; i < 3; ++i) x.step();
  gofresh::ByteWriter out;
  x.save(out);
  gofresh::ByteReader in("mem", out.bytes());
  y.load(in);
  b = a;
  x.step();
  y.step();
  CHECK(a == b);
  CHECK(y.steps() == 4);
}

TEST_CASE("Adam: bad configuration is rejected", "[nn][adam]") {
  CHECK_THROWS_WITH(Adam<float>({}, {.lr = -1}), Catch::Matchers::Contains("lr"));
  CHECK_THROWS_WITH(Adam<float>({}, {.beta1 = 1.0}), Catch::Matchers::Contains("beta1"));
  CHECK_THROWS_WITH(Adam<float>({}, {.weight_decay = -0.5}),
                    Catch::Matchers::Contains("weight_decay"));
}

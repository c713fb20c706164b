#include <catch2/catch.hpp>

#include <gofresh/nn/adam.hpp>
#include <gofresh/nn/mlp.hpp>

#include "support/gradient_check.hpp"
#include "support/same_bits.hpp"

using gofresh::Matrix;
using gofresh::Rng;
using gofresh::test::same_bits;
using namespace gofresh::nn;

TEST_CASE("MLP: composed gradients match finite differences", "[nn][mlp][gradient]") {
  Rng rng(1);
  SECTION("Tanh + BatchNorm in training mode (the RNet encoder shape)") {
    MLP<double, Tanh, BatchNorm1d> mlp({.input_dim = 3, .hidden = {6, 5}, .output_dim = 4}, rng);
    const auto x = gofresh::test::random_matrix(rng, 3, 8);
    const auto r = gofresh::test::check_module_gradients(mlp, x, rng);
    CHECK(r.max_param_error < 1e-6);
    CHECK(r.max_input_error < 1e-6);
  }
  SECTION("ReLU without normalisation, Xavier init (the SAC trunk shape)") {
    MLP<double, ReLU> mlp(
        {.input_dim = 5, .hidden = {16, 16}, .output_dim = 2, .init = Init::kXavierUniform}, rng);
    const auto x = gofresh::test::random_matrix(rng, 5, 6);
    const auto r = gofresh::test::check_module_gradients(mlp, x, rng);
    CHECK(r.max_param_error < 1e-6);
    CHECK(r.max_input_error < 1e-6);
  }
  SECTION("no hidden layer") {
    MLP<double, Tanh> mlp({.input_dim = 2, .hidden = {}, .output_dim = 3}, rng);
    const auto x = gofresh::test::random_matrix(rng, 2, 4);
    const auto r = gofresh::test::check_module_gradients(mlp, x, rng);
    CHECK(r.max_param_error < 1e-6);
    CHECK(r.max_input_error < 1e-6);
  }
}

namespace {

// ReLU without the chunked form, so that an MLP of it runs each layer in a loop of its own.
template <gofresh::Scalar S>
class UnfusedReLU {
 public:
  using scalar_type = S;
  const Matrix<S>& forward(const Matrix<S>& x) { return relu_.forward(x); }
  const Matrix<S>& backward(const Matrix<S>& dy) { return relu_.backward(dy); }
  void set_training(bool) noexcept {}
  [[nodiscard]] bool is_training() const noexcept { return true; }
  [[nodiscard]] std::vector<Parameter<S>> parameters() { return {}; }
  [[nodiscard]] std::vector<Buffer<S>> buffers() { return {}; }

 private:
  ReLU<S> relu_;
};

}  // namespace

TEST_CASE("MLP: activations fused into the Linear loops give the same bits as separate layers",
          "[nn][mlp]") {
  for (const auto batch : {7, 256, 600}) {  // one chunk, two half chunks, several chunks
    CAPTURE(batch);
    const MLPConfig config{
        .input_dim = 9, .hidden = {48, 40}, .output_dim = 3, .init = Init::kXavierUniform};
    Rng rng_a(5), rng_b(5), rng_x(6);
    MLP<float, ReLU> fused(config, rng_a);
    MLP<float, UnfusedReLU> plain(config, rng_b);
    const Matrix<float> x = gofresh::test::random_matrix(rng_x, 9, batch).cast<float>();
    const Matrix<float> dy = gofresh::test::random_matrix(rng_x, 3, batch).cast<float>();
    CHECK(same_bits(fused.forward(x), plain.forward(x)));
    CHECK(same_bits(fused.backward(dy, true), plain.backward(dy, true)));
    auto pf = fused.parameters();
    auto pp = plain.parameters();
    REQUIRE(pf.size() == pp.size());
    for (std::size_t i = 0; i < pf.size(); ++i) CHECK(same_bits(*pf[i].grad, *pp[i].grad));
    CHECK(same_bits(fused.input_gradient(dy), plain.input_gradient(dy)));
    // The last layer's chunks with an epilogue: each chunk visited once, with the output.
    Matrix<float> seen = Matrix<float>::Zero(3, batch);
    fused.forward(x, [&](const Matrix<float>& y, gofresh::Index c0, gofresh::Index n) {
      seen.middleCols(c0, n) += y.middleCols(c0, n);
    });
    CHECK(same_bits(seen, plain.forward(x)));
  }
}

TEST_CASE("MLP: parameter names and shapes follow nn.Sequential", "[nn][mlp]") {
  Rng rng(2);
  MLP<float, Tanh, BatchNorm1d> enc({.input_dim = 3, .hidden = {64, 64}, .output_dim = 16}, rng);
  const auto params = enc.parameters();
  REQUIRE(params.size() == 10);
  CHECK(params[0].name == "0.weight");
  CHECK(params[2].name == "1.weight");  // BatchNorm gamma
  CHECK(params[8].name == "6.weight");
  CHECK(params[8].value->rows() == 16);
  CHECK(params[8].value->cols() == 64);
  CHECK(enc.buffers().size() == 4);
  MLP<float, ReLU> trunk({.input_dim = 32, .hidden = {256, 256}, .output_dim = 1}, rng);
  CHECK(trunk.parameters().back().name == "4.bias");
  CHECK_THROWS_WITH((MLP<float, ReLU>({.input_dim = 3, .hidden = {4, 0}, .output_dim = 1}, rng)),
                    Catch::Matchers::Contains("hidden[1]"));
  Matrix<float> wrong(4, 2);
  CHECK_THROWS_WITH(trunk.forward(wrong), Catch::Matchers::Contains("4 rows, expected 32"));
}

TEST_CASE("MLP + Adam: learns XOR", "[nn][mlp][learning]") {
  Rng rng(3);
  MLP<double, Tanh> mlp({.input_dim = 2, .hidden = {8}, .output_dim = 1}, rng);
  Adam<double> adam(mlp.parameters(), {.lr = 0.05});
  Matrix<double> x(2, 4);
  x << 0, 0, 1, 1, 0, 1, 0, 1;
  Matrix<double> t(1, 4);
  t << 0, 1, 1, 0;
  double loss = 0;
  for (int step = 0; step < 500; ++step) {
    adam.zero_grad();
    const Matrix<double> diff = mlp.forward(x) - t;
    loss = diff.squaredNorm() / 4;
    mlp.backward(diff / 2.0);
    adam.step();
  }
  CHECK(loss < 1e-3);
}

TEST_CASE("MLP + Adam: fits a smooth regression in float with BatchNorm", "[nn][mlp][learning]") {
  Rng rng(4);
  MLP<float, Tanh, BatchNorm1d> mlp({.input_dim = 2, .hidden = {32, 32}, .output_dim = 1}, rng);
  Adam<float> adam(mlp.parameters(), {.lr = 3e-3});
  auto target = [](const Matrix<float>& in) {
    return Matrix<float>((in.row(0).array() * 2.f).sin() * in.row(1).array().cos());
  };
  Matrix<float> x(2, 256);
  for (int step = 0; step < 1500; ++step) {
    gofresh::fill_uniform(rng, x, -1.5f, 1.5f);
    adam.zero_grad();
    const Matrix<float> diff = mlp.forward(x) - target(x);
    mlp.backward(Matrix<float>(diff * (2.f / 256.f)));
    adam.step();
  }
  mlp.set_training(false);
  Matrix<float> test(2, 1000);
  gofresh::fill_uniform(rng, test, -1.5f, 1.5f);
  const float mse = (mlp.forward(test) - target(test)).squaredNorm() / 1000.f;
  const float var = (target(test).array() - target(test).mean()).square().mean();
  CHECK(mse < 0.02f * var);
}

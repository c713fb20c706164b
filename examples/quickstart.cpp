// Quick start: trains the RNet-encoder-shaped MLP (Linear -> BatchNorm -> Tanh) on a small
// regression with Adam and prints the loss, to show the nn building blocks.
#include <gofresh/gofresh.hpp>

#include <cstdio>
#include <exception>

int main() try {
  using gofresh::Matrix;
  namespace nn = gofresh::nn;
  gofresh::Rng rng(7);
  nn::MLP<float, nn::Tanh, nn::BatchNorm1d> net(
      {.input_dim = 2, .hidden = {64, 64}, .output_dim = 1}, rng);
  nn::Adam<float> adam(net.parameters(), {.lr = 1e-3, .weight_decay = 1e-5});
  Matrix<float> x(2, 512);
  for (int step = 0; step <= 2000; ++step) {
    gofresh::fill_uniform(rng, x, -2.f, 2.f);
    const Matrix<float> target = x.colwise().norm();  // distance to the origin
    adam.zero_grad();
    const Matrix<float> diff = net.forward(x) - target;
    net.backward(Matrix<float>(diff * (2.f / 512.f)));
    adam.step();
    if (step % 500 == 0)
      std::printf("step %4d  mse %.5f\n", step, static_cast<double>(diff.squaredNorm() / 512.f));
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "quickstart: %s\n", e.what());
  return 1;
}

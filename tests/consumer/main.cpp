// Uses a few pieces of the library from a downstream project.
#include <gofresh/gofresh.hpp>

#include <cstdio>

int main() {
  gofresh::Rng rng(1);
  gofresh::nn::MLP<float, gofresh::nn::Tanh, gofresh::nn::BatchNorm1d> mlp(
      {.input_dim = 3, .hidden = {8}, .output_dim = 2}, rng);
  gofresh::Matrix<float> x = gofresh::Matrix<float>::Random(3, 4);
  const auto& y = mlp.forward(x);
  std::printf("gofresh %s: output %ld x %ld\n", gofresh::kVersionString,
              static_cast<long>(y.rows()), static_cast<long>(y.cols()));
  return y.rows() == 2 && y.cols() == 4 ? 0 : 1;
}

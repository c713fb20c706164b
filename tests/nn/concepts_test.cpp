#include <catch2/catch.hpp>

#include <gofresh/nn/activations.hpp>
#include <gofresh/nn/batch_norm.hpp>
#include <gofresh/nn/concepts.hpp>
#include <gofresh/nn/linear.hpp>
#include <gofresh/nn/mlp.hpp>

namespace nn = gofresh::nn;

// The built-in layers model Layer; MLPs model Module.
static_assert(nn::Layer<nn::Linear<float>>);
static_assert(nn::Layer<nn::Linear<double>>);
static_assert(nn::Layer<nn::BatchNorm1d<float>>);
static_assert(nn::Layer<nn::NoNorm<float>>);
static_assert(nn::Layer<nn::Tanh<double>>);
static_assert(nn::Layer<nn::ReLU<float>>);
static_assert(nn::Module<nn::MLP<float, nn::Tanh, nn::BatchNorm1d>>);
static_assert(!nn::Layer<int>);

namespace {

// Archetype: the least a type must provide to be a Layer.
struct LayerArchetype {
  using scalar_type = float;
  const gofresh::Matrix<float>& forward(const gofresh::Matrix<float>& x) { return x; }
  const gofresh::Matrix<float>& backward(const gofresh::Matrix<float>& dy) { return dy; }
  void set_training(bool) {}
  bool is_training() const { return true; }
  std::vector<nn::Parameter<float>> parameters() { return {}; }
  std::vector<nn::Buffer<float>> buffers() { return {}; }
};
static_assert(nn::Layer<LayerArchetype>);

}  // namespace

TEST_CASE("nn concepts are satisfied by the built-in layers", "[nn][concepts]") { SUCCEED(); }

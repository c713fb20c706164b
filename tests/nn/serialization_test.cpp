#include <catch2/catch.hpp>

#include <gofresh/nn/mlp.hpp>
#include <gofresh/nn/serialization.hpp>

#include "support/temp_dir.hpp"

using gofresh::Matrix;
using gofresh::Rng;
using namespace gofresh::nn;
using Catch::Matchers::Contains;

using Encoder = MLP<float, Tanh, BatchNorm1d>;

TEST_CASE("parameters: save/load round trip is bit-exact", "[nn][serialization]") {
  gofresh::test::TempDir dir;
  Rng rng(1);
  Encoder a({.input_dim = 3, .hidden = {8, 8}, .output_dim = 4}, rng);
  Matrix<float> x(3, 16);
  gofresh::fill_uniform(rng, x, -1.f, 1.f);
  (void)a.forward(x);  // moves the running statistics away from their defaults
  save_parameters(dir / "enc.bin", a);
  Encoder b({.input_dim = 3, .hidden = {8, 8}, .output_dim = 4}, rng);
  load_parameters(dir / "enc.bin", b);
  const auto pa = a.parameters();
  const auto pb = b.parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) CHECK(*pa[i].value == *pb[i].value);
  const auto ba = a.buffers();
  const auto bb = b.buffers();
  for (std::size_t i = 0; i < ba.size(); ++i) CHECK(*ba[i].value == *bb[i].value);
  a.set_training(false);
  b.set_training(false);
  CHECK(Matrix<float>(a.forward(x)) == Matrix<float>(b.forward(x)));
}

TEST_CASE("parameters: bad files are rejected and leave the module unchanged",
          "[nn][serialization]") {
  gofresh::test::TempDir dir;
  Rng rng(2);
  Encoder a({.input_dim = 3, .hidden = {8}, .output_dim = 4}, rng);
  const auto path = dir / "enc.bin";
  save_parameters(path, a);
  Encoder b({.input_dim = 3, .hidden = {8}, .output_dim = 4}, rng);
  const Matrix<float> before = *b.parameters()[0].value;

  SECTION("different architecture") {
    Encoder wide({.input_dim = 3, .hidden = {9}, .output_dim = 4}, rng);
    CHECK_THROWS_WITH(load_parameters(path, wide), Contains("0.weight") && Contains("shape"));
  }
  SECTION("truncated") {
    const std::string bytes = gofresh::read_file(path);
    gofresh::write_file_atomic(path, bytes.substr(0, bytes.size() / 2));
    CHECK_THROWS_WITH(load_parameters(path, b), Contains(path.string()));
  }
  SECTION("corrupted") {
    std::string bytes = gofresh::read_file(path);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
    gofresh::write_file_atomic(path, bytes);
    CHECK_THROWS_WITH(load_parameters(path, b), Contains("checksum"));
  }
  CHECK(*b.parameters()[0].value == before);
}

TEST_CASE("copy_parameters and polyak_update", "[nn][serialization]") {
  Rng rng(3);
  MLP<double, ReLU> src({.input_dim = 2, .hidden = {4}, .output_dim = 1}, rng);
  MLP<double, ReLU> dst({.input_dim = 2, .hidden = {4}, .output_dim = 1}, rng);
  const Matrix<double> old = *dst.parameters()[0].value;
  polyak_update(dst, src, 0.25);
  CHECK(dst.parameters()[0].value->isApprox(0.75 * old + 0.25 * *src.parameters()[0].value));
  polyak_update(dst, src, 1.0);  // tau = 1 copies
  CHECK(*dst.parameters()[2].value == *src.parameters()[2].value);
  MLP<double, ReLU> other({.input_dim = 2, .hidden = {5}, .output_dim = 1}, rng);
  CHECK_THROWS_AS(copy_parameters(other, src), std::invalid_argument);
  CHECK_THROWS_WITH(polyak_update(dst, src, 1.5), Contains("tau"));
  copy_parameters(dst, src);
  CHECK(*dst.parameters()[1].value == *src.parameters()[1].value);
}

#include <catch2/catch.hpp>

#include <cstdint>

#include <gofresh/core/random.hpp>
#include <gofresh/nn/gemm.hpp>

#include "support/gradient_check.hpp"
#include "support/same_bits.hpp"

using gofresh::Index;
using gofresh::Matrix;
using gofresh::Rng;
using gofresh::test::same_bits;

namespace {

template <class S>
Matrix<S> random_of(Rng& rng, Index rows, Index cols) {
  return gofresh::test::random_matrix(rng, rows, cols).cast<S>();
}

}  // namespace

TEMPLATE_TEST_CASE("gemm: the same bits as Eigen's product, for every shape and transpose",
                   "[nn][gemm]", float, double) {
  using S = TestType;
  Rng rng(11);
  // (m, k, n): layer shapes, odd sizes, a row or a column (GEMV in Eigen), tiny products
  // (Eigen's coefficient-based path) and an empty depth.
  const Index shapes[][3] = {{256, 256, 256}, {256, 35, 128}, {64, 7, 300},
                             {2, 256, 256},   {1, 256, 256},  {256, 256, 1},
                             {3, 4, 5},       {5, 0, 6},      {300, 257, 129}};
  for (const auto& sh : shapes) {
    const Index m = sh[0], k = sh[1], n = sh[2];
    CAPTURE(m, k, n);
    const Matrix<S> a = random_of<S>(rng, m, k);
    const Matrix<S> at = a.transpose();
    const Matrix<S> b = random_of<S>(rng, k, n + 3);  // the product takes a block of it
    const Matrix<S> bt = b.transpose();
    const Matrix<S> c0 = random_of<S>(rng, m, n + 2);

    // y += A B on a block of columns of a larger destination.
    Matrix<S> want = c0, got = c0;
    want.middleCols(1, n).noalias() += a * b.middleCols(2, n);
    gofresh::nn::gemm_add(got.middleCols(1, n), a, b.middleCols(2, n));
    CHECK(same_bits(want, got));

    // dx = A^T^T B: a transposed left operand.
    want = c0;
    got = c0;
    want.middleCols(1, n).noalias() = at.transpose() * b.middleCols(2, n);
    gofresh::nn::gemm_assign(got.middleCols(1, n), at.transpose(), b.middleCols(2, n));
    CHECK(same_bits(want, got));

    // dW = A (B^T)^T: a transposed right operand into a whole matrix.
    Matrix<S> w_want(m, n), w_got(m, n);
    w_want.noalias() = a * bt.middleRows(2, n).transpose();
    gofresh::nn::gemm_assign(w_got, a, bt.middleRows(2, n).transpose());
    CHECK(same_bits(w_want, w_got));
  }
}

TEST_CASE("gemm: the thread's buffers only grow", "[nn][gemm]") {
  auto& ws = gofresh::nn::detail::gemm_workspace<float>();
  float* big = ws.buffer(0, 1 << 16);
  CHECK(ws.buffer(0, 1 << 10) == big);  // a smaller product reuses it
  CHECK(ws.buffer(0, 1 << 16) == big);
  float* bigger = ws.buffer(0, 1 << 17);
  CHECK(ws.buffer(0, 1 << 16) == bigger);
  CHECK(reinterpret_cast<std::uintptr_t>(bigger) % 64 == 0);
  CHECK(ws.buffer(1, 1) != bigger);
}

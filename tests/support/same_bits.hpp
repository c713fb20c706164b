// Bit-for-bit equality of two matrices: stricter than ==, which takes 0 and -0 as equal.
#pragma once

#include <gofresh/core/types.hpp>

#include <cstddef>
#include <cstring>

namespace gofresh::test {

template <class S>
bool same_bits(const Matrix<S>& a, const Matrix<S>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(S)) == 0;
}

}  // namespace gofresh::test

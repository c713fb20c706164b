/// @file
/// Basic numeric types. Batches are stored one sample per column (`dim x batch`).
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <cstdint>

namespace gofresh {

/// Signed index and size type, the same as Eigen's.
using Index = Eigen::Index;

/// Dense column-major matrix; in batched code each column is one sample.
template <class S>
using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

/// Dense column vector.
template <class S>
using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

/// Dense row vector.
template <class S>
using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;

/// Read-only view of a column-major block with unit inner stride (e.g. `m.topRows(3)`).
template <class S>
using ConstMatrixRef = Eigen::Ref<const Matrix<S>>;

/// Mutable view of a column-major block with unit inner stride.
template <class S>
using MatrixRef = Eigen::Ref<Matrix<S>>;

/// Floating-point scalar types the library is instantiated for.
template <class S>
concept Scalar = std::same_as<S, float> || std::same_as<S, double>;

}  // namespace gofresh

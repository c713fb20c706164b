/// @file
/// Concepts for the neural-network building blocks.
#pragma once

#include <concepts>
#include <vector>

#include "gofresh/core/types.hpp"
#include "gofresh/nn/parameter.hpp"

namespace gofresh::nn {

/// Something with trainable parameters and state: a layer, an MLP, a whole network.
///
/// Semantic requirements: `parameters()` and `buffers()` list the same tensors in the same order
/// on every call, and for two modules constructed with the same configuration the lists match in
/// length and shapes (serialization, copying and Polyak updates rely on this).
template <class M>
concept Module = requires(M& m) {
  typename M::scalar_type;
  { m.parameters() } -> std::same_as<std::vector<Parameter<typename M::scalar_type>>>;
  { m.buffers() } -> std::same_as<std::vector<Buffer<typename M::scalar_type>>>;
};

/// A differentiable map on batches (`dim x batch`, one sample per column).
///
/// Semantic requirements: `forward(x)` returns the output, which stays valid until the next
/// forward; it may keep a reference to `x` (an lvalue, never a temporary), so `x` must stay
/// alive and unchanged until `backward`. `backward(dy)` takes dL/dy for the last forward,
/// adds dL/dtheta to the parameter gradients (they accumulate until zeroed) and returns dL/dx.
/// `set_training(false)` selects inference behaviour (e.g. BatchNorm's running statistics).
template <class L>
concept Layer = Module<L> && requires(L& layer, const Matrix<typename L::scalar_type>& x) {
  { layer.forward(x) } -> std::same_as<const Matrix<typename L::scalar_type>&>;
  { layer.backward(x) } -> std::same_as<const Matrix<typename L::scalar_type>&>;
  layer.set_training(true);
  { layer.is_training() } -> std::convertible_to<bool>;
};

}  // namespace gofresh::nn

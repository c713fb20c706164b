/// @file
/// Views of a module's trainable parameters and non-trained state.
#pragma once

#include <string>
#include <vector>

#include "gofresh/core/types.hpp"

namespace gofresh::nn {

/// A trainable tensor and its gradient, both owned by a layer.
template <Scalar S>
struct Parameter {
  Matrix<S>* value;
  Matrix<S>* grad;
  std::string name;  ///< e.g. "weight", or "2.bias" inside an MLP
};

/// A non-trained tensor that is part of a module's state (e.g. BatchNorm running statistics).
template <Scalar S>
struct Buffer {
  Matrix<S>* value;
  std::string name;
};

/// Prefixes the names of `from` with `prefix` + "." and appends them to `to`.
template <class T>
void append_prefixed(std::vector<T>& to, std::vector<T> from, const std::string& prefix) {
  for (auto& item : from) {
    item.name = prefix + "." + item.name;
    to.push_back(std::move(item));
  }
}

/// Sets every gradient of `params` to zero.
template <Scalar S>
void zero_grad(const std::vector<Parameter<S>>& params) {
  for (const auto& p : params) p.grad->setZero();
}

}  // namespace gofresh::nn

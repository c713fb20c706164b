/// @file
/// Views of a module's trainable parameters and non-trained state.
#pragma once

#include <algorithm>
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

/// A run of consecutive entries (in storage order) of the parameter at `index` of a list.
struct ParameterSlice {
  std::size_t index;
  Index begin, size;
};

/// Cuts every parameter of `params` into runs of at most `max_entries` entries, in order: the
/// work items of element-wise parallel loops over parameters (optimiser steps, target
/// updates), whose results do not depend on how the entries are cut.
template <Scalar S>
[[nodiscard]] std::vector<ParameterSlice> parameter_slices(const std::vector<Parameter<S>>& params,
                                                           Index max_entries = 1 << 14) {
  std::vector<ParameterSlice> slices;
  for (std::size_t i = 0; i < params.size(); ++i)
    for (Index b = 0, n = params[i].value->size(); b < n; b += max_entries)
      slices.push_back({i, b, std::min(max_entries, n - b)});
  return slices;
}

/// The entries of a slice of `m` as an array.
template <Scalar S>
[[nodiscard]] Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>> slice_of(Matrix<S>& m,
                                                                      const ParameterSlice& s) {
  return {m.data() + s.begin, s.size};
}

/// Sets every gradient of `params` to zero.
template <Scalar S>
void zero_grad(const std::vector<Parameter<S>>& params) {
  for (const auto& p : params) p.grad->setZero();
}

}  // namespace gofresh::nn

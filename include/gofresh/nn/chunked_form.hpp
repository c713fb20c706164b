/// @file
/// The chunked form of layers and networks: one parallel loop for a whole network.
///
/// A layer's plain calls (forward, backward) each run a parallel loop over the batch chunks
/// (batch_parallel.hpp). Their chunked form splits each call in three: a `begin_` call on one
/// thread, which sizes the outputs and keeps references to the inputs; the `_chunk` call for
/// every batch chunk, on any thread, each writing its own columns; and, for a backward, the
/// reduction items `reduce_item(k)`, k < reduce_items(), on any thread in any order, which sum
/// the chunks' weight-gradient partials in chunk order. A caller can then run several layers,
/// or several networks, on each chunk inside one parallel loop (a SAC update runs seven loops
/// instead of about a hundred). The operations and the values are those of the plain calls,
/// so the results are the same to the bit, on any thread count.
#pragma once

#include <concepts>

#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::nn {

/// Something whose backward ends with reduction items (see the file comment).
template <class T>
concept GradientReducer = requires(T& t, const T& ct, Index k) {
  { ct.reduce_items() } -> std::convertible_to<Index>;
  t.reduce_item(k);
};

/// Runs item `k` of the items of `r...` taken in order, as one list.
/// @pre k < the sum of their reduce_items()
template <GradientReducer... R>
void reduce_item_of(Index k, R&... r) {
  bool done = false;
  const auto visit = [&](auto& x) {
    if (done) return;
    const Index items = x.reduce_items();
    if (k < items) {
      x.reduce_item(k);
      done = true;
    } else {
      k -= items;
    }
  };
  (visit(r), ...);
}

/// Runs every reduction item of `r...` in one parallel loop.
template <GradientReducer... R>
void reduce_all(R&... r) {
  parallel_for((Index{0} + ... + r.reduce_items()), [&](Index k) { reduce_item_of(k, r...); });
}

}  // namespace gofresh::nn

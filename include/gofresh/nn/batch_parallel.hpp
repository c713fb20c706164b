/// @file
/// Deterministic batch-parallel helpers for the layers.
///
/// A batch is cut into column chunks of fixed width; each chunk is evaluated by one thread
/// with Eigen's own threading off (Eigen runs sequentially inside an OpenMP team), and
/// reductions over the batch sum per-chunk partials in chunk order. Results are therefore
/// bit-identical for any thread count.
#pragma once

#include <algorithm>

#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::nn {

/// Batch columns per chunk of a large batch.
inline constexpr Index kBatchChunk = 256;

/// Columns per chunk for a batch of `cols` columns: kBatchChunk, or half of it for batches of
/// at most kBatchChunk columns, so that small batches (SAC at 256) still use two threads. It
/// depends on the batch size only, never on the thread count.
[[nodiscard]] constexpr Index batch_chunk(Index cols) noexcept {
  return cols <= kBatchChunk ? kBatchChunk / 2 : kBatchChunk;
}

/// Number of chunks a batch of `cols` columns is cut into.
[[nodiscard]] constexpr Index num_batch_chunks(Index cols) noexcept {
  const Index w = batch_chunk(cols);
  return std::max<Index>(1, (cols + w - 1) / w);
}

/// Calls `body(chunk, first_col, num_cols)` for each chunk of a batch of `cols` columns, under
/// the calling thread's subnormal mode.
template <class Body>
void for_each_batch_chunk(Index cols, Body&& body) {
  const Index w = batch_chunk(cols);
  // Even a single chunk goes through parallel_for: Eigen then evaluates its products
  // sequentially, whose blocking does not depend on the thread count.
  parallel_for(num_batch_chunks(cols), [&](Index c) {
    const Index begin = c * w;
    body(c, begin, std::min(cols, begin + w) - begin);
  });
}

}  // namespace gofresh::nn

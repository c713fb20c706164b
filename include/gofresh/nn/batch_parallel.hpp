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

/// Batch columns per chunk. Small batches form a single chunk.
inline constexpr Index kBatchChunk = 256;

/// Number of chunks a batch of `cols` columns is cut into.
[[nodiscard]] constexpr Index num_batch_chunks(Index cols) noexcept {
  return std::max<Index>(1, (cols + kBatchChunk - 1) / kBatchChunk);
}

/// Calls `body(chunk, first_col, num_cols)` for each chunk of a batch of `cols` columns.
template <class Body>
void for_each_batch_chunk(Index cols, Body&& body) {
  const Index chunks = num_batch_chunks(cols);
  // Always open a team (no `if` clause): inside one Eigen evaluates products sequentially,
  // whose blocking then does not depend on the thread count.
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
#endif
  for (Index c = 0; c < chunks; ++c) {
    const Index begin = c * kBatchChunk;
    body(c, begin, std::min(cols, begin + kBatchChunk) - begin);
  }
}

}  // namespace gofresh::nn

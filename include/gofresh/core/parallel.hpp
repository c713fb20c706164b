/// @file
/// Thread-count control and deterministic parallel loops (OpenMP when available).
///
/// Work is split into chunks whose boundaries depend only on the problem size, never on the
/// number of threads, so per-chunk results (and per-chunk random streams) are identical on any
/// thread count.
#pragma once

#include <algorithm>
#include <exception>
#include <mutex>

#include "gofresh/core/config.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/types.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace gofresh {

/// Number of threads parallel loops use.
[[nodiscard]] inline int num_threads() noexcept {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the number of threads parallel loops use (and Eigen's products, which use OpenMP).
/// @throws std::invalid_argument if n < 1.
inline void set_num_threads(int n) {
  GOFRESH_EXPECTS(n >= 1, cat("set_num_threads: thread count must be >= 1, got ", n));
#if defined(_OPENMP)
  omp_set_num_threads(n);
#endif
}

/// Calls `body(i)` for every i in [0, n), possibly in parallel. The first exception thrown by
/// any call is rethrown on the calling thread after the loop. Every call runs under the calling
/// thread's subnormal mode (see floating_point.hpp).
template <class Body>
void parallel_for(Index n, Body&& body) {
  std::exception_ptr error;
  std::mutex error_mutex;
  const bool flush = flushes_denormals();
#if defined(_OPENMP)
#pragma omp parallel for schedule(dynamic, 1) if (n > 1)
#endif
  for (Index i = 0; i < n; ++i) {
    const ScopedFlushDenormals fp(flush);
    try {
      body(i);
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

/// Calls `body(chunk, begin, end)` over [0, n) cut into chunks of `chunk_size` items (the last
/// may be shorter). Chunk boundaries depend only on n and chunk_size.
/// @pre chunk_size > 0
template <class Body>
void parallel_for_chunks(Index n, Index chunk_size, Body&& body) {
  GOFRESH_EXPECTS(chunk_size > 0,
                  cat("parallel_for_chunks: chunk_size must be > 0, got ", chunk_size));
  const Index chunks = (n + chunk_size - 1) / chunk_size;
  parallel_for(chunks, [&](Index c) {
    const Index begin = c * chunk_size;
    body(c, begin, std::min(n, begin + chunk_size));
  });
}

}  // namespace gofresh

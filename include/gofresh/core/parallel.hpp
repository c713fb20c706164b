/// @file
/// Thread-count control and deterministic parallel loops.
///
/// Work is split into chunks whose boundaries depend only on the problem size, never on the
/// number of threads, so per-chunk results (and per-chunk random streams) are identical on any
/// thread count.
#pragma once

#include <algorithm>

#include "gofresh/core/config.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/memory.hpp"
#include "gofresh/core/thread_pool.hpp"
#include "gofresh/core/types.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace gofresh {

/// The most threads set_num_threads accepts.
inline constexpr int kMaxThreads = 1024;

/// Number of threads parallel loops use (the calling thread included).
[[nodiscard]] inline int num_threads() noexcept { return detail::ThreadPool::instance().threads(); }

/// Sets the number of threads parallel loops use, and OpenMP's (which Eigen's products use
/// outside the library's loops).
/// @throws std::invalid_argument if n < 1 or n > kMaxThreads, or if the threads' stacks (the
/// pool's and OpenMP's) would not fit in the memory the process may use; std::runtime_error
/// when the system refuses the threads (the previous count stays).
inline void set_num_threads(int n) {
  GOFRESH_EXPECTS(n >= 1 && n <= kMaxThreads,
                  cat("set_num_threads: thread count must be in [1, ", kMaxThreads, "], got ", n));
  if (n != num_threads()) {
    double stack = 8 << 20;  // the usual default where the limit cannot be read
#if defined(__unix__) || defined(__APPLE__)
    rlimit limit{};
    if (::getrlimit(RLIMIT_STACK, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
      stack = static_cast<double>(limit.rlim_cur);
#endif
    check_memory(2 * n * stack, cat("set_num_threads: ", n, " threads (their stacks)"));
  }
  detail::ThreadPool::instance().resize(n);
#if defined(_OPENMP)
  omp_set_num_threads(n);
#endif
}

/// Lets parallel loops run on the calling thread alone while that measures faster than the
/// workers, as some competing loads make it (see load_adaptation.hpp); on by default. Off,
/// every loop of more than one item uses all threads. Results are the same either way.
inline void set_adapt_to_load(bool on) { detail::ThreadPool::instance().set_adapt_to_load(on); }

/// Whether parallel loops adapt to the machine's load (set_adapt_to_load).
[[nodiscard]] inline bool adapts_to_load() {
  return detail::ThreadPool::instance().adapts_to_load();
}

/// Calls `body(i)` for every i in [0, n), possibly in parallel (see thread_pool.hpp). The first
/// exception thrown by any call is rethrown on the calling thread after the loop. Every call
/// runs under the calling thread's subnormal mode (see floating_point.hpp), with Eigen's own
/// threading off.
template <class Body>
void parallel_for(Index n, Body&& body) {
  auto call = [&](Index i) { body(i); };
  detail::ThreadPool::instance().run(n, detail::ItemFunction(call), flushes_denormals());
}

/// Calls `body()` on the calling thread, with every parallel loop inside it run there too (as
/// inside a work item). For work too small to pay for handing loops to other threads; results
/// are the same either way.
template <class Body>
void run_on_caller(Body&& body) {
  parallel_for(1, [&](Index) { body(); });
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

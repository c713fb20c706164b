/// @file
/// The worker threads behind the library's parallel loops (see parallel.hpp).
///
/// A loop is a fixed set of work items, cut into one contiguous block per thread (the same
/// block for the same thread from loop to loop, so a thread's part of a batch stays in its
/// core's caches across a network's layers). Each thread claims the items of its own block one
/// at a time, then those left in the other blocks, so the caller never waits for a worker that
/// has not started: a worker that another process keeps off its core claims nothing, and the
/// others do its block. The caller waits only for items already claimed. Workers spin briefly
/// between loops (a SAC update runs seven of them back to back), then sleep.
///
/// Where its workers measure slower than the caller alone (some competing loads make them so),
/// the pool runs loops on the caller: see load_adaptation.hpp.
///
/// OpenMP's fork-join teams instead wait at every loop's end for every thread of the team, so
/// one thread that has lost its core stalls each loop for a scheduler time slice: with one
/// competing busy process on two cores, two OpenMP threads ran SAC updates 3x slower than one.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <type_traits>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/load_adaptation.hpp"
#include "gofresh/core/types.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#define GOFRESH_CPU_PAUSE() _mm_pause()
#else
#define GOFRESH_CPU_PAUSE() ((void)0)
#endif

namespace gofresh::detail {

/// A non-owning reference to a callable void(Index).
class ItemFunction {
 public:
  template <class F>
  requires(!std::is_same_v<std::remove_cvref_t<F>, ItemFunction>) explicit ItemFunction(
      F& f) noexcept
      : object_(&f), call_([](void* o, Index i) { (*static_cast<F*>(o))(i); }) {}
  void operator()(Index i) const { call_(object_, i); }
  /// Identifies the loop body's type and an item count, for timing the same loop twice.
  [[nodiscard]] std::uint64_t key(Index n) const noexcept {
    return static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(call_)) ^
           (static_cast<std::uint64_t>(n) * 0x9e3779b97f4a7c15ULL);
  }

 private:
  void* object_;
  void (*call_)(void*, Index);
};

/// Eigen parallelises large products with OpenMP on its own. Inside a work item the product
/// must run on one thread (its blocking, hence its rounding, would otherwise depend on the
/// thread count), so items run with the thread's OpenMP thread count at 1.
class ScopedSequentialEigen {
 public:
  ScopedSequentialEigen() noexcept {
#if defined(_OPENMP)
    previous_ = omp_get_max_threads();
    if (previous_ != 1) omp_set_num_threads(1);
#endif
  }
  ~ScopedSequentialEigen() {
#if defined(_OPENMP)
    if (previous_ != 1) omp_set_num_threads(previous_);
#endif
  }
  ScopedSequentialEigen(const ScopedSequentialEigen&) = delete;
  ScopedSequentialEigen& operator=(const ScopedSequentialEigen&) = delete;

 private:
  int previous_ = 1;
};

/// The process-wide pool: threads() - 1 workers plus the calling thread.
class ThreadPool {
 public:
  /// The pool, created on first use with OpenMP's default thread count (OMP_NUM_THREADS, else
  /// one thread per hardware thread).
  static ThreadPool& instance() {
#if defined(_OPENMP)
    static ThreadPool pool(std::max(1, omp_get_max_threads()));
#else
    static ThreadPool pool(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
#endif
    return pool;
  }

  ~ThreadPool() { stop_workers(); }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int threads() const noexcept { return threads_.load(); }

  /// Changes the number of threads (workers + the caller). Not to be called while a loop runs.
  /// @throws std::runtime_error when the system refuses that many threads; the pool keeps its
  /// previous size.
  void resize(int threads) {
    const std::lock_guard lock(run_mutex_);
    const int before = threads_.load();
    if (threads == before) return;
    stop_workers();
    threads_.store(threads);
    adaptation_ = LoadAdaptation{};
    try {
      start_workers();
    } catch (const std::system_error& e) {
      stop_workers();
      threads_.store(before);
      start_workers();
      throw std::runtime_error(
          cat("cannot start ", threads, " threads (", e.what(), "); ask for fewer threads"));
    }
  }

  /// Whether loops may run on the caller alone where that measures faster (load_adaptation.hpp).
  void set_adapt_to_load(bool on) {
    const std::lock_guard lock(run_mutex_);
    adapt_ = on;
    adaptation_ = LoadAdaptation{};
  }
  [[nodiscard]] bool adapts_to_load() {
    const std::lock_guard lock(run_mutex_);
    return adapt_;
  }
  /// A copy of the adaptation's state (its choice, probes and switches so far).
  [[nodiscard]] LoadAdaptation adaptation() {
    const std::lock_guard lock(run_mutex_);
    return adaptation_;
  }

  /// Calls body(i) for every i in [0, n) on the calling thread and the workers, each call under
  /// the subnormal mode `flush`. Rethrows the first exception a call threw. A loop started from
  /// inside a work item (or while another thread's loop runs) runs on its calling thread.
  void run(Index n, ItemFunction body, bool flush) {
    if (n <= 0) return;
    const ScopedSequentialEigen sequential;
    std::unique_lock lock(run_mutex_, std::defer_lock);
    if (n == 1 || in_item_ || workers_.empty() || !lock.try_lock()) {
      run_inline(n, body, flush);
      return;
    }
    const double start = adapt_ ? seconds_now() : 0;
    if (adapt_ && !adaptation_.use_workers(start)) {
      run_inline(n, body, flush);
      adaptation_.record(body.key(n), start, seconds_now());
      return;
    }
    Job job{body, n, flush, std::min(threads_.load(), kMaxBlocks)};
    job_.store(&job);
    epoch_.fetch_add(1);
    if (sleepers_.load() > 0) epoch_.notify_all();
    work(job, 0);
    // Wait for the items other threads claimed.
    for (unsigned spins = 0; job.done.load(std::memory_order_acquire) < n; ++spins) {
      if (spins < 4096)
        GOFRESH_CPU_PAUSE();
      else
        std::this_thread::yield();
    }
    // No worker may still hold the job once this returns.
    job_.store(nullptr);
    while (inside_.load() > 0) std::this_thread::yield();
    if (job.error) std::rethrow_exception(job.error);
    if (adapt_) adaptation_.record(body.key(n), start, seconds_now());
  }

 private:
  static constexpr int kMaxBlocks = 64;
  // A yielding worker still takes its process's share of the CPU from the caller when other
  // sessions compete (autogroup scheduling): beside two busy processes in sessions of their
  // own, 200 us instead of 2 ms gave SAC on two threads 8-27% more, idle the same.
  static constexpr std::chrono::microseconds kYieldFor{200};

  // The items of one thread's block not yet claimed: [next, end).
  struct alignas(64) Block {
    std::atomic<Index> next{0};
    Index end = 0;
  };

  struct Job {
    Job(ItemFunction function, Index count, bool f, int num_blocks)
        : body(function), n(count), flush(f), blocks(num_blocks) {
      for (int k = 0; k < blocks; ++k) {
        Block& b = block[static_cast<std::size_t>(k)];
        b.next.store(n * k / blocks, std::memory_order_relaxed);
        b.end = n * (k + 1) / blocks;
      }
    }
    ItemFunction body;
    Index n;
    bool flush;
    int blocks;
    std::array<Block, kMaxBlocks> block;
    alignas(64) std::atomic<Index> done{0};
    std::mutex error_mutex;
    std::exception_ptr error;
  };

  explicit ThreadPool(int threads) : threads_(threads) { start_workers(); }

  static double seconds_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  static void run_item(Job& job, Index i) noexcept {
    try {
      job.body(i);
    } catch (...) {
      const std::lock_guard lock(job.error_mutex);
      if (!job.error) job.error = std::current_exception();
    }
  }

  // Claims and runs items: the thread's own block first, then what is left of the others.
  static void work(Job& job, int id) {
    const ScopedFlushDenormals fp(job.flush);
    in_item_ = true;
    for (int k = 0; k < job.blocks; ++k) {
      Block& b = job.block[static_cast<std::size_t>((id + k) % job.blocks)];
      for (Index i; (i = b.next.fetch_add(1, std::memory_order_relaxed)) < b.end;) {
        run_item(job, i);
        job.done.fetch_add(1, std::memory_order_release);
      }
    }
    in_item_ = false;
  }

  static void run_inline(Index n, ItemFunction body, bool flush) {
    const ScopedFlushDenormals fp(flush);
    const bool nested = in_item_;
    in_item_ = true;
    std::exception_ptr error;
    for (Index i = 0; i < n; ++i) {
      try {
        body(i);
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
    in_item_ = nested;
    if (error) std::rethrow_exception(error);
  }

  void worker_loop(int id) {
#if defined(_OPENMP)
    omp_set_num_threads(1);  // Eigen products inside items stay sequential
#endif
    std::uint32_t seen = epoch_.load();
    using Clock = std::chrono::steady_clock;
    while (true) {
      // Loops come back to back (a SAC update runs seven of them): spin for a moment, then
      // keep yielding the core (to whatever else wants it, the caller included) for up to
      // kYieldFor, then sleep until the next loop.
      const auto idle_since = Clock::now();
      for (unsigned spins = 0; epoch_.load() == seen && !stop_.load(); ++spins) {
        if (spins < 256) {
          GOFRESH_CPU_PAUSE();
        } else if (Clock::now() - idle_since < kYieldFor) {
          std::this_thread::yield();
        } else {
          sleepers_.fetch_add(1);
          if (epoch_.load() == seen && !stop_.load()) epoch_.wait(seen);
          sleepers_.fetch_sub(1);
        }
      }
      if (stop_.load()) return;
      seen = epoch_.load();
      inside_.fetch_add(1);
      if (Job* job = job_.load()) work(*job, id % job->blocks);
      inside_.fetch_sub(1);
    }
  }

  void start_workers() {
    stop_.store(false);
    for (int k = 1; k < threads_.load(); ++k) workers_.emplace_back([this, k] { worker_loop(k); });
  }

  void stop_workers() {
    stop_.store(true);
    epoch_.fetch_add(1);
    epoch_.notify_all();
    for (auto& w : workers_) w.join();
    workers_.clear();
  }

  std::atomic<int> threads_;
  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  // one loop at a time uses the workers
  bool adapt_ = true;     // guarded by run_mutex_, as is adaptation_
  LoadAdaptation adaptation_;
  std::atomic<Job*> job_{nullptr};
  std::atomic<std::uint32_t> epoch_{0};
  std::atomic<int> sleepers_{0};
  std::atomic<int> inside_{0};
  std::atomic<bool> stop_{false};
  static inline thread_local bool in_item_ = false;
};

}  // namespace gofresh::detail

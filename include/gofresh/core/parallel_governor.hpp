/// @file
/// Decides whether the thread pool's loops are worth running on several threads right now.
#pragma once

#include <algorithm>
#include <chrono>

namespace gofresh::detail {

/// Watches what the pool's parallel loops cost and sends them to the calling thread alone
/// while parallelism does not pay.
///
/// On a machine where other processes want the cores, a worker that has claimed a work item
/// can be descheduled in the middle of it, and the caller then waits for a scheduler time
/// slice: two threads beside one or two busy processes ran small loops slower than one
/// thread. The pool times each parallel loop (from publishing it to the last item done) and
/// estimates what the calling thread alone would have taken (its own items' time, scaled to
/// all items). Over a window of loops, if the parallel time is not below that
/// estimate, loops run on the caller for a back-off period that doubles with each failed
/// window (up to kMaxBackoff), so an idle machine is re-detected within a fraction of a second
/// and a loaded one pays at most a few percent for the probes. Only where work runs changes:
/// the pool's chunking, hence every result, is the same either way.
class ParallelGovernor {
 public:
  using Clock = std::chrono::steady_clock;

  /// Parallel time must be below this share of the caller-alone estimate to keep the workers.
  static constexpr double kGain = 1.0;
  /// A window closes after this much parallel loop time and at least kWindowLoops loops.
  static constexpr std::chrono::microseconds kWindow{4000};
  static constexpr int kWindowLoops = 8;
  static constexpr std::chrono::milliseconds kMinBackoff{10};
  static constexpr std::chrono::milliseconds kMaxBackoff{640};

  /// Whether the next loop should use the workers.
  [[nodiscard]] bool parallel(Clock::time_point now) const noexcept { return now >= inline_until_; }

  /// Records one parallel loop: `parallel` its wall time, `alone` the estimate of the caller
  /// doing every item itself. `now` is when it ended.
  void record(Clock::duration parallel, Clock::duration alone, Clock::time_point now) noexcept {
    parallel_ += parallel;
    alone_ += alone;
    if (++loops_ < kWindowLoops || parallel_ < kWindow) return;
    if (std::chrono::duration<double>(parallel_).count() <
        kGain * std::chrono::duration<double>(alone_).count()) {
      backoff_ = kMinBackoff;
    } else {
      inline_until_ = now + backoff_;
      backoff_ = std::min<Clock::duration>(2 * backoff_, kMaxBackoff);
    }
    parallel_ = alone_ = Clock::duration::zero();
    loops_ = 0;
  }

  /// The current back-off (the inline period a failed window starts).
  [[nodiscard]] Clock::duration backoff() const noexcept { return backoff_; }

 private:
  Clock::duration parallel_{};
  Clock::duration alone_{};
  int loops_ = 0;
  Clock::time_point inline_until_{};
  Clock::duration backoff_ = kMinBackoff;
};

}  // namespace gofresh::detail

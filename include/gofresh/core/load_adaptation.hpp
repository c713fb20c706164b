/// @file
/// Whether the thread pool's workers pay for themselves on a machine that is doing something
/// else, decided by measuring both ways inside the running process.
///
/// On an idle machine a second thread nearly doubles a loop's speed. Under some competing loads
/// it makes the process slower than one thread: beside two processes in sessions of their own
/// (Linux's autogroup scheduling, or cgroups, give each session an equal share of the CPU), the
/// process's threads share that one share, and the caller loses to its own worker the CPU time
/// it needs for the serial parts and for the items a descheduled worker holds. Which loads do
/// this depends on the kernel's grouping, the other processes' nice levels and where the
/// scheduler places threads, none of which a process can read cheaply. So the pool measures: it
/// runs with its workers, and now and then runs the caller alone for a short probe, timing the
/// same loops both ways, and keeps whichever ran them faster.
///
/// Which threads run an item never changes its result (see parallel.hpp), so this changes only
/// the speed, never the numbers.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace gofresh::detail {

/// The pool's choice between running loops on its workers and the caller alone.
///
/// A cycle: an exploitation period in the chosen mode, whose last kMeasure seconds are timed;
/// then the other mode for kSettle seconds untimed (the kernel's per-thread load averages,
/// which steer its placement, take a few hundred milliseconds to follow a change) and kMeasure
/// seconds timed. The loops timed both ways (same body, same item count) decide, each loop timed
/// from its start to the next loop's start (at most kGapCap after its end), so that the serial
/// work between loops, which the workers' spinning slows on a loaded machine, counts too. The
/// caller alone is taken if it ran them more than kMarginToCaller faster, the workers if they ran
/// them more than kMargin faster: at about the same speed one thread is the better choice, as it
/// leaves the other core to whatever else runs. The exploitation period starts at
/// kFirstPeriod and doubles each time the choice stands (quadruples when the other mode lost by
/// more than kClearMargin), up to kLongestPeriod, so on an idle machine the probes cost about 1%
/// (a 1.5 s probe at two thirds of the speed a minute).
///
/// Not thread-safe: the pool calls it only from the thread holding its run lock.
class LoadAdaptation {
 public:
  static constexpr double kFirstProbeAt = 2.0;  // seconds after the first timed loop
  static constexpr double kFirstPeriod = 10.0;
  static constexpr double kLongestPeriod = 60.0;
  static constexpr double kSettle = 0.5;
  static constexpr double kMeasure = 1.0;
  static constexpr double kMargin = 0.1;           // to switch to the workers
  static constexpr double kMarginToCaller = 0.03;  // to switch to the caller alone
  // The most of the time between a loop's end and the next loop's start that counts as its own:
  // the workers' spinning after a loop lasts a fraction of it (thread_pool.hpp's kYieldFor).
  static constexpr double kGapCap = 1e-3;
  static constexpr double kClearMargin = 0.3;
  // Less time than this of loops timed both ways decides nothing.
  static constexpr double kMinEvidence = 0.05;

  /// Whether the loop that starts at `now` (seconds, any fixed origin, non-decreasing) runs on
  /// the workers. record() then times it (a loop that is not recorded, one that threw, say, is
  /// simply not timed).
  [[nodiscard]] bool use_workers(double now) {
    // running_ and timing_ still describe the pending loop.
    if (pending_) {
      pending_ = false;
      if (timing_)
        window(running_).add(
            pending_key_, std::clamp(now, pending_end_, pending_end_ + kGapCap) - pending_start_);
    }
    if (!started_) {
      started_ = true;
      phase_end_ = now + kFirstProbeAt;
    }
    advance(now);
    running_ = phase_ == Phase::kExploit ? workers_ : !workers_;
    timing_ =
        phase_ == Phase::kProbe || (phase_ == Phase::kExploit && now >= phase_end_ - kMeasure);
    return running_;
  }

  /// Records the loop use_workers() was last asked about: `key` identifies its body and item
  /// count, `start` and `end` when it started and ended (on use_workers' clock). Its time until
  /// the next loop starts is added at the next use_workers().
  void record(std::uint64_t key, double start, double end) {
    pending_ = true;
    pending_key_ = key;
    pending_start_ = start;
    pending_end_ = end;
  }

  /// The mode chosen (the one outside probes).
  [[nodiscard]] bool workers_chosen() const noexcept { return workers_; }
  /// Probes run so far, and how many of them changed the choice.
  [[nodiscard]] int probes() const noexcept { return probes_; }
  [[nodiscard]] int switches() const noexcept { return switches_; }

 private:
  enum class Phase { kExploit, kSettle, kProbe };

  // Total time and count per loop, for the loops of one mode's timed window.
  class Window {
   public:
    static constexpr std::size_t kSlots = 128;
    struct Entry {
      std::uint64_t key = 0;
      int count = 0;
      double seconds = 0;
    };

    void clear() { slots_.fill(Entry{}); }

    void add(std::uint64_t key, double seconds) {
      const std::size_t k = slot(key);
      if (k == kSlots) return;  // full: the common loops arrive first
      Entry& e = slots_[k];
      e.key = key;
      ++e.count;
      e.seconds += seconds;
    }

    [[nodiscard]] const Entry* lookup(std::uint64_t key) const {
      const std::size_t k = slot(key);
      return k < kSlots && slots_[k].count > 0 ? &slots_[k] : nullptr;
    }
    [[nodiscard]] const std::array<Entry, kSlots>& slots() const { return slots_; }

   private:
    // Open addressing: the key's slot, or the empty one where it would go, or kSlots if full.
    [[nodiscard]] std::size_t slot(std::uint64_t key) const {
      const std::uint64_t h = (key ^ (key >> 29)) * 0x9e3779b97f4a7c15ULL;
      for (std::size_t k = 0; k < kSlots; ++k) {
        const std::size_t i = (h + k) % kSlots;
        if (slots_[i].count == 0 || slots_[i].key == key) return i;
      }
      return kSlots;
    }

    std::array<Entry, kSlots> slots_{};
  };

  Window& window(bool workers) { return windows_[workers ? 1 : 0]; }

  // Each phase ends at the first loop after its end time, however long ago that was.
  void advance(double now) {
    if (now >= phase_end_) {
      switch (phase_) {
        case Phase::kExploit:
          phase_ = Phase::kSettle;
          phase_end_ = now + kSettle;
          break;
        case Phase::kSettle:
          phase_ = Phase::kProbe;
          window(!workers_).clear();
          phase_end_ = now + kMeasure;
          break;
        case Phase::kProbe:
          decide();
          phase_ = Phase::kExploit;
          window(workers_).clear();
          phase_end_ = now + period_;
          break;
      }
    }
  }

  // The same loops' time in each mode, each loop weighted by the smaller of its two counts.
  void decide() {
    ++probes_;
    const Window& chosen = window(workers_);
    const Window& other = window(!workers_);
    double chosen_time = 0, other_time = 0;
    for (const auto& e : chosen.slots()) {
      if (e.count == 0) continue;
      const auto* o = other.lookup(e.key);
      if (!o) continue;
      const double weight = std::min(e.count, o->count);
      chosen_time += weight * e.seconds / e.count;
      other_time += weight * o->seconds / o->count;
    }
    if (chosen_time < kMinEvidence || other_time < kMinEvidence) return;
    if (chosen_time > (1 + (workers_ ? kMarginToCaller : kMargin)) * other_time) {
      workers_ = !workers_;
      ++switches_;
      period_ = kFirstPeriod;
    } else {
      // A clear loss for the other mode (an idle machine's caller alone) is probed less often.
      const double growth = other_time > (1 + kClearMargin) * chosen_time ? 4 : 2;
      period_ = std::min(growth * period_, kLongestPeriod);
    }
  }

  bool started_ = false;
  bool workers_ = true;
  Phase phase_ = Phase::kExploit;
  double phase_end_ = 0;
  double period_ = kFirstPeriod;
  bool running_ = true;
  bool timing_ = false;
  int probes_ = 0;
  int switches_ = 0;
  std::array<Window, 2> windows_{};
  // The last loop, recorded once the next one starts.
  bool pending_ = false;
  std::uint64_t pending_key_ = 0;
  double pending_start_ = 0;
  double pending_end_ = 0;
};

}  // namespace gofresh::detail

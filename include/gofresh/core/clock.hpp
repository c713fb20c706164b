/// @file
/// Elapsed wall time for progress messages and timings.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace gofresh {

/// The monotonic clock of every timing.
using SteadyClock = std::chrono::steady_clock;

/// Seconds from `start` to now.
[[nodiscard]] inline double seconds_since(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

/// A duration to 3 significant digits, for messages ("8.73 s").
[[nodiscard]] inline std::string seconds_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", seconds);
  return text;
}

}  // namespace gofresh

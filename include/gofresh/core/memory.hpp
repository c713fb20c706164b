/// @file
/// Memory estimates before large allocations: a request the machine cannot hold is refused with
/// its size, before any of it is allocated.
#pragma once

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gofresh/core/config.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace gofresh {

/// The most memory this process may use: the smaller of the physical memory and the address
/// space limit (ulimit -v); the largest double where neither can be asked for.
[[nodiscard]] inline double memory_limit_bytes() noexcept {
  double limit = std::numeric_limits<double>::max();
#if defined(__unix__) || defined(__APPLE__)
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) limit = static_cast<double>(pages) * static_cast<double>(page);
  rlimit as{};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
    limit = std::min(limit, static_cast<double>(as.rlim_cur));
#endif
  return limit;
}

/// Gigabytes with two significant decimals, for messages.
[[nodiscard]] inline std::string gigabytes(double bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.3g GB", bytes / 1e9);
  return s;
}

/// Refuses an allocation of about `bytes` that is more than the process may use.
/// @throws std::invalid_argument naming `what` and both sizes.
inline void check_memory(double bytes, std::string_view what) {
  const double limit = memory_limit_bytes();
  if (!(bytes <= limit))
    throw std::invalid_argument(cat(what, " needs about ", gigabytes(bytes),
                                    " of memory; this process may use at most ", gigabytes(limit),
                                    ": ask for less"));
}

}  // namespace gofresh

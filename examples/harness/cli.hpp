// Command-line plumbing of the example programs: error reporting and checks of option values.
#pragma once

#include <charconv>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include <gofresh/core/config.hpp>
#include <gofresh/core/memory.hpp>
#include <gofresh/core/utf8.hpp>

namespace gofresh::examples {

/// The exit code of a run that stopped on request (SIGUSR1, as SLURM sends before a job's time
/// limit) after writing its checkpoint: EX_TEMPFAIL, "try again".
inline constexpr int kPreemptedExitCode = 75;

/// Thrown where a run stops on request, after its checkpoint is written.
class Preempted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline volatile std::sig_atomic_t stop_requested = 0;
extern "C" inline void request_stop(int) { stop_requested = 1; }
}  // namespace detail

/// Whether SIGUSR1 asked the run to stop (after install_stop_request()).
inline bool stop_requested() { return detail::stop_requested != 0; }

/// From now on SIGUSR1 asks the run to stop at the next checkpoint.
inline void install_stop_request() { std::signal(SIGUSR1, detail::request_stop); }

/// Runs `body` and turns any exception into a message on stderr and exit code 1 (Preempted:
/// kPreemptedExitCode).
template <class Body>
int run_main(const char* program, Body&& body) {
  try {
    return body();
  } catch (const Preempted& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return kPreemptedExitCode;
  } catch (const std::bad_alloc&) {
    // A size the estimates before the large allocations did not foresee.
    std::fprintf(stderr,
                 "%s: error: out of memory (this process may use at most %s): ask for less "
                 "(fewer or shorter episodes, goals, a smaller batch) or raise the limit\n",
                 program, gigabytes(memory_limit_bytes()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

/// Checks that a path given on the command line is valid UTF-8 (results.json records it).
/// @throws std::invalid_argument naming the option.
inline void check_utf8(const std::string& option, const std::string& value) {
  if (const std::size_t at = invalid_utf8_at(value); at != std::string::npos)
    throw std::invalid_argument(
        cat(option, ": the path is not valid UTF-8 (byte ", at, "); rename it or choose another"));
}

/// A CLI11 check for a seed: decimal digits only, at most 2^64 - 1 (CLI11 alone turns "-1" and
/// larger numbers into 2^64 - 1).
inline std::string check_seed(const std::string& v) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), value);
  if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || ec != std::errc() ||
      end != v.data() + v.size())
    return cat("the seed must be an integer in [0, 18446744073709551615], got '", v, "'");
  return {};
}

}  // namespace gofresh::examples

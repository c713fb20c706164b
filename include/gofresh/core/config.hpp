/// @file
/// Error reporting: precondition checks that throw, and debug-only assertions.
#pragma once

#include <cassert>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace gofresh {

/// Thrown when a file cannot be read or written, or its content is malformed.
/// The message names the file and, where known, the field or entry at fault.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Concatenates the streamable arguments into one string; used to build error messages.
template <class... Args>
[[nodiscard]] std::string cat(Args&&... args) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << std::forward<Args>(args));
  return out.str();
}

namespace detail {

[[noreturn]] inline void throw_invalid_argument(const std::string& message) {
  throw std::invalid_argument("gofresh: " + message);
}

}  // namespace detail
/// Whether any of the deduced argument types `Args` (of forwarding references) is a temporary.
/// Classes that keep pointers to their constructor's arguments declare a deleted constructor
/// template constrained by it, so that passing a temporary, which would dangle, does not
/// compile.
template <class... Args>
concept AnyTemporary = (!std::is_lvalue_reference_v<Args> || ...);

}  // namespace gofresh

/// Checks a precondition on user input in every build type.
/// @throws std::invalid_argument with `message` (a std::string or string literal) when `cond` is
/// false. Build the message with gofresh::cat so it names the offending value.
#define GOFRESH_EXPECTS(cond, message)                               \
  do {                                                               \
    if (!(cond)) ::gofresh::detail::throw_invalid_argument(message); \
  } while (false)

/// Internal invariant check, compiled out unless GOFRESH_DEBUG is defined or NDEBUG is not.
#if defined(GOFRESH_DEBUG) || !defined(NDEBUG)
#define GOFRESH_ASSERT(cond) assert(cond)
#else
#define GOFRESH_ASSERT(cond) ((void)0)
#endif

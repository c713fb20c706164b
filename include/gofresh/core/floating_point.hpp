/// @file
/// Subnormal ("denormal") float handling of the current thread.
///
/// Arithmetic on subnormal numbers takes a slow microcode path on x86. Training drives some
/// values there: Adam's second moment of a parameter whose gradient is ~1e-20 underflows to
/// ~1e-40, and every update then touches it. Flush-to-zero (FTZ: subnormal results become 0)
/// plus denormals-are-zero (DAZ: subnormal inputs read as 0) removes that cost. The mode is a
/// per-thread register, so the library's parallel loops run their bodies under the mode of
/// the thread that called them: results stay independent of the thread count.
#pragma once

#if defined(__SSE2__) || defined(_M_X64)
#include <xmmintrin.h>
#define GOFRESH_HAS_MXCSR 1
#endif

namespace gofresh {

/// Whether this platform can flush subnormals (x86 with SSE); elsewhere the functions below do
/// nothing and report false.
inline constexpr bool kCanFlushDenormals =
#if defined(GOFRESH_HAS_MXCSR)
    true;
#else
    false;
#endif

namespace detail {
#if defined(GOFRESH_HAS_MXCSR)
inline constexpr unsigned kFlushBits = 0x8040u;  // MXCSR FTZ (bit 15) | DAZ (bit 6)
#endif
}  // namespace detail

/// True if the calling thread flushes subnormal inputs and results to zero.
[[nodiscard]] inline bool flushes_denormals() noexcept {
#if defined(GOFRESH_HAS_MXCSR)
  return (_mm_getcsr() & detail::kFlushBits) == detail::kFlushBits;
#else
  return false;
#endif
}

/// Turns flush-to-zero and denormals-are-zero on or off for the calling thread.
inline void set_flush_denormals(bool on) noexcept {
#if defined(GOFRESH_HAS_MXCSR)
  const unsigned csr = _mm_getcsr();
  _mm_setcsr(on ? (csr | detail::kFlushBits) : (csr & ~detail::kFlushBits));
#else
  (void)on;
#endif
}

/// Sets the calling thread's subnormal mode for a scope and restores the previous one exactly.
class ScopedFlushDenormals {
 public:
  explicit ScopedFlushDenormals(bool on = true) noexcept {
#if defined(GOFRESH_HAS_MXCSR)
    previous_ = _mm_getcsr() & detail::kFlushBits;
#endif
    set_flush_denormals(on);
  }
  ~ScopedFlushDenormals() {
#if defined(GOFRESH_HAS_MXCSR)
    _mm_setcsr((_mm_getcsr() & ~detail::kFlushBits) | previous_);
#endif
  }
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
  unsigned previous_ = 0;
};

}  // namespace gofresh

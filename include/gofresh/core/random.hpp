/// @file
/// The library's random-number engine and its distributions.
///
/// Every stochastic function in gofresh takes an `Rng&`; there is no global generator. The
/// distributions below are the library's own (not `<random>`'s), so a seed gives the same
/// numbers with every standard library. Parallel work derives one stream per work item with
/// `Rng::split`, so results do not depend on the thread count.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh {

namespace detail {

/// SplitMix64 step: a bijective 64-bit mixer used for seeding and stream derivation.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

__extension__ using uint128 = unsigned __int128;

[[nodiscard]] constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}

}  // namespace detail

/// xoshiro256++ engine (Blackman & Vigna): 256-bit state, period 2^256 - 1, fast and
/// statistically strong. Satisfies `std::uniform_random_bit_generator`.
class Rng {
 public:
  using result_type = std::uint64_t;
  using state_type = std::array<std::uint64_t, 4>;

  /// Seeds the engine; equal seeds give equal streams.
  explicit constexpr Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  /// Restarts the stream from `seed`.
  constexpr void reseed(std::uint64_t seed) noexcept {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = detail::splitmix64(sm);
  }

  [[nodiscard]] static constexpr result_type min() noexcept { return 0; }
  [[nodiscard]] static constexpr result_type max() noexcept {
    return std::numeric_limits<result_type>::max();
  }

  /// Next 64 random bits.
  constexpr result_type operator()() noexcept {
    const std::uint64_t result = detail::rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = detail::rotl(s_[3], 45);
    return result;
  }

  /// An independent engine for work item `stream`, derived from the current state without
  /// advancing it. `split(a)` and `split(b)` differ for a != b, and differ from `*this`.
  [[nodiscard]] constexpr Rng split(std::uint64_t stream) const noexcept {
    std::uint64_t h = stream ^ 0x6a09e667f3bcc909ULL;
    for (const auto word : s_) {
      std::uint64_t w = word ^ detail::splitmix64(h);
      h = detail::splitmix64(w);
    }
    return Rng(h);
  }

  /// The full engine state, for checkpoints.
  [[nodiscard]] constexpr const state_type& state() const noexcept { return s_; }

  /// Restores a state returned by state().
  /// @throws std::invalid_argument for the all-zero state, which xoshiro cannot leave.
  void set_state(const state_type& s) {
    GOFRESH_EXPECTS(s[0] != 0 || s[1] != 0 || s[2] != 0 || s[3] != 0,
                    "Rng::set_state: the all-zero state is invalid");
    s_ = s;
  }

  friend constexpr bool operator==(const Rng&, const Rng&) = default;

 private:
  state_type s_{};
};

/// Uniform double in [0, 1) with 53 random bits.
[[nodiscard]] inline double uniform01(Rng& rng) noexcept {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Uniform real in [lo, hi).
template <Scalar S = double>
[[nodiscard]] S uniform(Rng& rng, S lo, S hi) noexcept {
  return static_cast<S>(static_cast<double>(lo) +
                        (static_cast<double>(hi) - static_cast<double>(lo)) * uniform01(rng));
}

/// Uniform integer in [0, n), unbiased (Lemire's multiply-and-reject method).
/// @pre n > 0
[[nodiscard]] inline std::uint64_t uniform_index(Rng& rng, std::uint64_t n) noexcept {
  GOFRESH_ASSERT(n > 0);
  detail::uint128 m = static_cast<detail::uint128>(rng()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<detail::uint128>(rng()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

/// Uniform integer in [lo, hi] (both ends included).
/// @pre lo <= hi
[[nodiscard]] inline Index uniform_int(Rng& rng, Index lo, Index hi) noexcept {
  GOFRESH_ASSERT(lo <= hi);
  const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
  // span == 0 only when [lo, hi] covers every 64-bit value.
  if (span == 0) return static_cast<Index>(rng());
  return lo + static_cast<Index>(uniform_index(rng, span));
}

/// True with probability p.
[[nodiscard]] inline bool bernoulli(Rng& rng, double p) noexcept { return uniform01(rng) < p; }

/// Standard normal sample by the Box-Muller transform (one value per call, no hidden cache, so
/// the engine state alone determines the stream).
template <Scalar S = double>
[[nodiscard]] S normal(Rng& rng) noexcept {
  // 1 - u lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - uniform01(rng);
  const double u2 = uniform01(rng);
  return static_cast<S>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
}

/// Normal sample with the given mean and standard deviation.
template <Scalar S = double>
[[nodiscard]] S normal(Rng& rng, S mean, S stddev) noexcept {
  return mean + stddev * normal<S>(rng);
}

/// Fills `m` with independent uniform values in [lo, hi).
template <class Derived>
void fill_uniform(Rng& rng, Eigen::MatrixBase<Derived>& m, typename Derived::Scalar lo,
                  typename Derived::Scalar hi) {
  using S = typename Derived::Scalar;
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i) m(i, j) = uniform<S>(rng, lo, hi);
}

/// Fills `m` with independent standard normal values.
template <class Derived>
void fill_normal(Rng& rng, Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i) m(i, j) = normal<S>(rng);
}

}  // namespace gofresh

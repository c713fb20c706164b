#include <catch2/catch.hpp>

#include <gofresh/core/floating_point.hpp>
#include <gofresh/core/parallel.hpp>
#include <gofresh/nn/batch_parallel.hpp>

#include <limits>
#include <vector>

namespace {

// A subnormal result computed at run time (volatile keeps the compiler from folding it).
float halve_smallest_normal() {
  volatile float x = std::numeric_limits<float>::min();
  volatile float half = 0.5f;
  return x * half;
}

}  // namespace

TEST_CASE("ScopedFlushDenormals: flushes subnormal results and restores the mode",
          "[core][floating_point]") {
  if (!gofresh::kCanFlushDenormals) {
    WARN("no flush-to-zero on this platform");
    return;
  }
  gofresh::set_flush_denormals(false);
  CHECK(halve_smallest_normal() > 0.f);
  {
    const gofresh::ScopedFlushDenormals fp;
    CHECK(gofresh::flushes_denormals());
    CHECK(halve_smallest_normal() == 0.f);
    {
      const gofresh::ScopedFlushDenormals off(false);
      CHECK(halve_smallest_normal() > 0.f);
    }
    CHECK(halve_smallest_normal() == 0.f);
  }
  CHECK_FALSE(gofresh::flushes_denormals());
  CHECK(halve_smallest_normal() > 0.f);
}

TEST_CASE("parallel loops run their bodies under the caller's subnormal mode",
          "[core][floating_point][parallel]") {
  if (!gofresh::kCanFlushDenormals) {
    WARN("no flush-to-zero on this platform");
    return;
  }
  gofresh::set_num_threads(2);
  for (const bool on : {true, false}) {
    const gofresh::ScopedFlushDenormals fp(on);
    std::vector<int> flushed(64, -1);
    gofresh::parallel_for(64, [&](gofresh::Index i) {
      flushed[static_cast<std::size_t>(i)] = gofresh::flushes_denormals() ? 1 : 0;
    });
    for (const int f : flushed) REQUIRE(f == (on ? 1 : 0));
    constexpr gofresh::Index kCols = 2048;
    std::vector<float> tiny(static_cast<std::size_t>(gofresh::nn::num_batch_chunks(kCols)), -1.f);
    gofresh::nn::for_each_batch_chunk(kCols, [&](gofresh::Index c, gofresh::Index, gofresh::Index) {
      tiny[static_cast<std::size_t>(c)] = halve_smallest_normal();
    });
    REQUIRE(tiny.size() > 1);
    for (const float t : tiny) REQUIRE((t == 0.f) == on);
  }
}

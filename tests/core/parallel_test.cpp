#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>

#include <stdexcept>
#include <vector>

TEST_CASE("parallel_for: per-item streams give thread-count independent results",
          "[core][parallel]") {
  const gofresh::Rng base(99);
  auto run = [&](int threads) {
    gofresh::set_num_threads(threads);
    std::vector<double> out(1000);
    gofresh::parallel_for(1000, [&](gofresh::Index i) {
      gofresh::Rng rng = base.split(static_cast<std::uint64_t>(i));
      out[static_cast<std::size_t>(i)] = gofresh::normal(rng);
    });
    return out;
  };
  const auto one = run(1);
  const auto two = run(2);
  gofresh::set_num_threads(2);
  CHECK(one == two);
}

TEST_CASE("parallel_for: an exception in a work item reaches the caller", "[core][parallel]") {
  CHECK_THROWS_WITH(gofresh::parallel_for(100,
                                          [](gofresh::Index i) {
                                            if (i == 37) throw std::runtime_error("item 37");
                                          }),
                    "item 37");
  CHECK_THROWS_AS(gofresh::set_num_threads(0), std::invalid_argument);
}

TEST_CASE("parallel_for_chunks: covers the range exactly once", "[core][parallel]") {
  std::vector<int> seen(1001, 0);
  gofresh::parallel_for_chunks(1001, 64, [&](gofresh::Index, gofresh::Index b, gofresh::Index e) {
    for (auto i = b; i < e; ++i) ++seen[static_cast<std::size_t>(i)];
  });
  for (const int s : seen) REQUIRE(s == 1);
}

#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>

#include <stdexcept>
#include <thread>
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

TEST_CASE("parallel_for: nested loops and loops from several threads at once", "[core][parallel]") {
  gofresh::set_num_threads(2);
  // A loop inside a work item runs on that item's thread.
  std::vector<int> sums(50, 0);
  gofresh::parallel_for(50, [&](gofresh::Index i) {
    std::vector<int> inner(100, 0);
    gofresh::parallel_for(100, [&](gofresh::Index j) {
      inner[static_cast<std::size_t>(j)] = static_cast<int>(i + j);
    });
    for (const int v : inner) sums[static_cast<std::size_t>(i)] += v;
  });
  for (std::size_t i = 0; i < sums.size(); ++i)
    REQUIRE(sums[i] == static_cast<int>(100 * i + 4950));
  // Loops started from several threads at once each cover their range exactly once (one uses
  // the workers, the others run on their own thread).
  std::vector<std::vector<int>> counts(4, std::vector<int>(10000, 0));
  std::vector<std::thread> callers;
  for (std::size_t c = 0; c < counts.size(); ++c)
    callers.emplace_back([&, c] {
      for (int rep = 0; rep < 20; ++rep)
        gofresh::parallel_for(10000,
                              [&](gofresh::Index i) { ++counts[c][static_cast<std::size_t>(i)]; });
    });
  for (auto& t : callers) t.join();
  for (const auto& v : counts)
    for (const int n : v) REQUIRE(n == 20);
}

TEST_CASE("run_on_caller: the loops inside it run on the calling thread", "[core][parallel]") {
  gofresh::set_num_threads(2);
  const auto caller = std::this_thread::get_id();
  std::vector<std::thread::id> ran(1000);
  int calls = 0;
  gofresh::run_on_caller([&] {
    ++calls;
    gofresh::parallel_for(1000, [&](gofresh::Index i) {
      ran[static_cast<std::size_t>(i)] = std::this_thread::get_id();
    });
  });
  CHECK(calls == 1);
  for (const auto& id : ran) REQUIRE(id == caller);
  CHECK_THROWS_WITH(gofresh::run_on_caller([] { throw std::runtime_error("inside"); }), "inside");
  // The pool is left as it was: a loop after it covers its range once.
  std::vector<int> seen(1000, 0);
  gofresh::parallel_for(1000, [&](gofresh::Index i) { ++seen[static_cast<std::size_t>(i)]; });
  for (const int n : seen) REQUIRE(n == 1);
}

TEST_CASE("set_num_threads: bounds and the count parallel loops report", "[core][parallel]") {
  gofresh::set_num_threads(3);
  CHECK(gofresh::num_threads() == 3);
  std::vector<int> seen(777, 0);
  gofresh::parallel_for(777, [&](gofresh::Index i) { ++seen[static_cast<std::size_t>(i)]; });
  for (const int s : seen) REQUIRE(s == 1);
  CHECK_THROWS_WITH(gofresh::set_num_threads(100000), Catch::Matchers::Contains("100000"));
  CHECK_THROWS_WITH(gofresh::set_num_threads(-1), Catch::Matchers::Contains("-1"));
  CHECK(gofresh::num_threads() == 3);
  gofresh::set_num_threads(2);
}

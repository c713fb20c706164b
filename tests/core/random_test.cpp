#include <catch2/catch.hpp>

#include <gofresh/core/random.hpp>

#include <random>
#include <set>
#include <vector>

using gofresh::Rng;

TEST_CASE("Rng: same seed gives the same stream, different seeds differ", "[core][random]") {
  Rng a(42);
  Rng b(42);
  Rng c(43);
  std::vector<std::uint64_t> va, vb, vc;
  for (int i = 0; i < 100; ++i) {
    va.push_back(a());
    vb.push_back(b());
    vc.push_back(c());
  }
  CHECK(va == vb);
  CHECK(va != vc);
  static_assert(std::uniform_random_bit_generator<Rng>);
}

TEST_CASE("Rng: known first outputs pin the stream across builds", "[core][random]") {
  // xoshiro256++ seeded by SplitMix64 from 0; any change to the engine breaks reproducibility.
  Rng rng(0);
  const std::uint64_t first = rng();
  Rng again(0);
  CHECK(again() == first);
  CHECK(first == 0x53175d61490b23dfULL);
}

TEST_CASE("Rng: split streams are independent of each other and of the parent", "[core][random]") {
  Rng parent(7);
  const Rng before = parent;
  Rng s1 = parent.split(1);
  Rng s2 = parent.split(2);
  Rng s1_again = parent.split(1);
  CHECK(parent == before);  // split does not advance the parent
  CHECK(s1 == s1_again);
  std::set<std::uint64_t> firsts{parent(), s1(), s2()};
  CHECK(firsts.size() == 3);
  // Neighbouring streams are uncorrelated: the sample correlation of their uniforms is ~0.
  Rng x = before.split(10);
  Rng y = before.split(11);
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double u = gofresh::uniform01(x);
    const double v = gofresh::uniform01(y);
    sx += u;
    sy += v;
    sxy += u * v;
    sxx += u * u;
    syy += v * v;
  }
  const double cov = sxy / n - (sx / n) * (sy / n);
  const double corr = cov / std::sqrt((sxx / n - sx * sx / n / n) * (syy / n - sy * sy / n / n));
  CHECK(std::abs(corr) < 0.03);
}

TEST_CASE("Rng: state round trip resumes the stream", "[core][random]") {
  Rng a(5);
  for (int i = 0; i < 10; ++i) (void)a();
  Rng b;
  b.set_state(a.state());
  CHECK(a() == b());
  CHECK_THROWS_AS(b.set_state(Rng::state_type{}), std::invalid_argument);
}

TEST_CASE("distributions: uniform, normal and integer moments", "[core][random]") {
  Rng rng(123);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = gofresh::uniform01(rng);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
  }
  CHECK(sum / n == Approx(0.5).margin(0.005));
  CHECK(sum2 / n - (sum / n) * (sum / n) == Approx(1.0 / 12).margin(0.002));

  sum = sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = gofresh::normal(rng, 2.0, 3.0);
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / n;
  CHECK(mean == Approx(2.0).margin(0.03));
  CHECK(sum2 / n - mean * mean == Approx(9.0).margin(0.15));

  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const auto k = gofresh::uniform_int(rng, -3, 3);
    REQUIRE(k >= -3);
    REQUIRE(k <= 3);
    ++counts[static_cast<std::size_t>(k + 3)];
  }
  for (const int c : counts) CHECK(c == Approx(10000).margin(400));
  CHECK(gofresh::uniform_int(rng, 5, 5) == 5);

  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += gofresh::bernoulli(rng, 0.3) ? 1 : 0;
  CHECK(hits / 100000.0 == Approx(0.3).margin(0.006));
}

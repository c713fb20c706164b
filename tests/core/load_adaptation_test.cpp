#include <catch2/catch.hpp>

#include <gofresh/core/load_adaptation.hpp>
#include <gofresh/core/parallel.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace {

using gofresh::detail::LoadAdaptation;

// A process that runs two loops (keys 1 and 2) back to back with serial work between them (a
// millisecond unless `serial(workers)` says otherwise). `speedup(t)` is how much faster the
// workers run the loops than the caller alone at time t; `key_of(workers, k)` lets the two modes
// run different loops. Counts, from `from` seconds on, the time on the workers, the time in all
// and the loops run.
struct Simulation {
  std::function<double(double)> speedup;
  std::function<std::uint64_t(bool, int)> key_of = [](bool, int k) {
    return static_cast<std::uint64_t>(k + 1);
  };
  std::function<double(bool)> serial = [](bool) { return 1e-3; };
  double now = 0;
  double on_workers = 0;
  double total = 0;
  double loops = 0;

  void run(LoadAdaptation& a, double until, double from = 0) {
    const double caller_time[2] = {2e-3, 5e-3};
    for (int k = 0; now < until; k = 1 - k) {
      const bool workers = a.use_workers(now);
      const double s = speedup(now);
      const double dt = workers ? caller_time[k] / s : caller_time[k];
      a.record(key_of(workers, k), now, now + dt);
      const double gap = serial(workers);
      if (now >= from) {
        total += dt + gap;
        loops += 1;
        if (workers) on_workers += dt;
      }
      now += dt + gap;
    }
  }
};

}  // namespace

TEST_CASE("LoadAdaptation: keeps the workers where they are faster, probing seldom",
          "[core][parallel]") {
  LoadAdaptation a;
  Simulation sim{[](double) { return 1.8; }};
  sim.run(a, 600);
  CHECK(a.workers_chosen());
  CHECK(a.switches() == 0);
  CHECK(a.probes() >= 5);
  // Probes of the caller alone cost under 2% of the loops the workers alone would have run.
  const double loop_with_workers = (2e-3 + 5e-3) / 2 / 1.8 + 1e-3;
  CHECK(sim.loops / (sim.total / loop_with_workers) > 0.98);
}

TEST_CASE("LoadAdaptation: runs loops on the caller alone where that is faster",
          "[core][parallel]") {
  LoadAdaptation a;
  Simulation sim{[](double) { return 0.6; }};
  sim.run(a,
          LoadAdaptation::kFirstProbeAt + LoadAdaptation::kSettle + LoadAdaptation::kMeasure + 0.1);
  CHECK_FALSE(a.workers_chosen());
  CHECK(a.switches() == 1);
  sim.run(a, 600, sim.now);
  CHECK_FALSE(a.workers_chosen());
  CHECK(a.switches() == 1);
  CHECK(sim.on_workers / sim.total < 0.05);
}

TEST_CASE("LoadAdaptation: follows a load that comes and goes", "[core][parallel]") {
  LoadAdaptation a;
  Simulation sim{[](double t) { return t < 100 || t >= 300 ? 0.7 : 1.9; }};
  sim.run(a, 100);
  CHECK_FALSE(a.workers_chosen());
  // The longest period plus a probe later the workers are back, and stay.
  const double back =
      LoadAdaptation::kLongestPeriod + LoadAdaptation::kSettle + LoadAdaptation::kMeasure;
  sim.run(a, 100 + back + 1);
  CHECK(a.workers_chosen());
  sim.run(a, 300);
  CHECK(a.workers_chosen());
  sim.run(a, 300 + back + 1);
  CHECK_FALSE(a.workers_chosen());
}

TEST_CASE("LoadAdaptation: a near tie goes to the caller alone", "[core][parallel]") {
  // The caller alone faster by twice its margin, where the other way's margin would keep the
  // workers.
  static_assert(2 * LoadAdaptation::kMarginToCaller < LoadAdaptation::kMargin);
  LoadAdaptation a;
  Simulation sim{[](double) { return 1 / (1 + 2 * LoadAdaptation::kMarginToCaller); }};
  sim.serial = [](bool) { return 0.0; };
  sim.run(a, 300);
  CHECK_FALSE(a.workers_chosen());
  CHECK(a.switches() == 1);
}

TEST_CASE("LoadAdaptation: counts the serial work between loops", "[core][parallel]") {
  // Loops as fast both ways, the serial work between them half again as slow with the workers
  // (their spinning takes its CPU on a loaded machine): the caller alone runs the process faster.
  LoadAdaptation a;
  Simulation sim{[](double) { return 1.0; }};
  static_assert(LoadAdaptation::kGapCap >= 0.6e-3);
  sim.serial = [](bool workers) { return workers ? 0.6e-3 : 0.4e-3; };
  sim.run(a, 300);
  CHECK_FALSE(a.workers_chosen());
  CHECK(a.switches() == 1);
}

TEST_CASE("LoadAdaptation: a pause between loops counts only up to the cap", "[core][parallel]") {
  // Workers 1.3x faster in the loops; long pauses after their loops (something else the process
  // does) would make the caller look faster if they counted in full.
  static_assert(LoadAdaptation::kGapCap <= 1e-3);
  LoadAdaptation a;
  Simulation sim{[](double) { return 1.3; }};
  sim.serial = [](bool workers) { return workers ? 20e-3 : 0.5e-3; };
  sim.run(a, 300);
  CHECK(a.workers_chosen());
  CHECK(a.switches() == 0);
  CHECK(a.probes() > 0);
}

TEST_CASE("LoadAdaptation: small differences and unmatched loops change nothing",
          "[core][parallel]") {
  SECTION("the caller alone faster by less than its margin") {
    LoadAdaptation a;
    Simulation sim{[](double) { return 1 / (1 + LoadAdaptation::kMarginToCaller / 2); }};
    sim.run(a, 300);
    CHECK(a.workers_chosen());
    CHECK(a.switches() == 0);
  }
  SECTION("the workers faster by less than theirs, once on the caller alone") {
    LoadAdaptation a;
    Simulation sim{[](double t) { return t < 10 ? 0.5 : 1 + LoadAdaptation::kMargin / 2; }};
    sim.run(a, 300);
    CHECK_FALSE(a.workers_chosen());
    CHECK(a.switches() == 1);
  }
  SECTION("no loop timed both ways") {
    LoadAdaptation a;
    Simulation sim{[](double) { return 0.1; }};
    sim.key_of = [](bool workers, int k) {
      return static_cast<std::uint64_t>(workers ? k : k + 10);
    };
    sim.run(a, 300);
    CHECK(a.workers_chosen());
    CHECK(a.probes() > 0);
  }
}

TEST_CASE("set_adapt_to_load: the same results either way", "[core][parallel]") {
  gofresh::set_num_threads(2);
  auto run = [] {
    std::vector<double> out(5000);
    gofresh::parallel_for(5000, [&](gofresh::Index i) {
      out[static_cast<std::size_t>(i)] = 0.5 * static_cast<double>(i);
    });
    return out;
  };
  CHECK(gofresh::adapts_to_load());
  const auto adaptive = run();
  gofresh::set_adapt_to_load(false);
  CHECK_FALSE(gofresh::adapts_to_load());
  const auto fixed = run();
  gofresh::set_adapt_to_load(true);
  CHECK(adaptive == fixed);
}

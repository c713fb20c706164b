// The thread pool's load adaptation (gofresh/core/load_adaptation.hpp) as benchmark counters:
// workers = 1 if the run ended with its loops on the workers, 0 if on the caller alone; probes
// and switches so far in the process.
#pragma once

#include <benchmark/benchmark.h>

#include <gofresh/core/parallel.hpp>

namespace gofresh::bench {

inline void count_load_adaptation(benchmark::State& state) {
  const auto adaptation = gofresh::detail::ThreadPool::instance().adaptation();
  state.counters["workers"] = adaptation.workers_chosen() ? 1 : 0;
  state.counters["probes"] = adaptation.probes();
  state.counters["switches"] = adaptation.switches();
}

}  // namespace gofresh::bench

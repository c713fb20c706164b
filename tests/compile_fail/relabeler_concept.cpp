// fill() rejects a relabeler whose sample() is not const (it runs from several threads at
// once); the positive control has it const.
#include <gofresh/relabel/concepts.hpp>

struct CandidateRelabeler {
#if defined(GOFRESH_COMPILE_FAIL)
  void sample(gofresh::Rng&, gofresh::SlotWriter&) {}
#else
  void sample(gofresh::Rng&, gofresh::SlotWriter&) const {}
#endif
  void finish(gofresh::ReplayBuffer&) {}
};

void refill(CandidateRelabeler& r, gofresh::ReplayBuffer& buffer, gofresh::Rng& rng) {
  gofresh::fill(r, buffer, rng);
}

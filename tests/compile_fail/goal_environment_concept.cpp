// The GoalEnvironment concept, which evaluate() requires, rejects an environment without a
// success test (success rates need it); the positive control has one.
#include <gofresh/rl/concepts.hpp>

#include <string>

struct CandidateEnv {
  [[nodiscard]] gofresh::Index num_goals() const { return 1; }
  [[nodiscard]] gofresh::Index max_steps() const { return 1; }
  [[nodiscard]] gofresh::Index obs_dim() const { return 1; }
  [[nodiscard]] gofresh::Index act_dim() const { return 1; }
  void reset(gofresh::Rng&, gofresh::Index) {}
  void step(const gofresh::Vector<float>&) {}
  [[nodiscard]] gofresh::Vector<float> observation() const { return gofresh::Vector<float>(1); }
  [[nodiscard]] gofresh::Vector<float> goal_observation() const {
    return gofresh::Vector<float>(1);
  }
  [[nodiscard]] double distance() const { return 0; }
#if !defined(GOFRESH_COMPILE_FAIL)
  [[nodiscard]] bool success() const { return true; }
#endif
  [[nodiscard]] std::string goal_group() const { return "all"; }
};

static_assert(gofresh::GoalEnvironment<CandidateEnv>);

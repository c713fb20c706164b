// SAC rejects an actor without a log-probability of its samples (the entropy term needs it);
// the positive control has one.
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/sac.hpp>

struct CandidateActor {
  using scalar_type = float;
  gofresh::Matrix<float> a;
  gofresh::RowVector<float> lp;
  [[nodiscard]] gofresh::Index act_dim() const { return 1; }
  const gofresh::Matrix<float>& act(const gofresh::Matrix<float>&, const gofresh::Matrix<float>&) {
    return a;
  }
  void sample(const gofresh::Matrix<float>&, const gofresh::Matrix<float>&,
              const gofresh::Matrix<float>&) {}
  [[nodiscard]] const gofresh::Matrix<float>& action() const { return a; }
#if !defined(GOFRESH_COMPILE_FAIL)
  [[nodiscard]] const gofresh::RowVector<float>& log_prob() const { return lp; }
#endif
  void backward(const gofresh::Matrix<float>&, const gofresh::RowVector<float>&) {}
  std::vector<gofresh::nn::Parameter<float>> parameters() { return {}; }
  std::vector<gofresh::nn::Buffer<float>> buffers() { return {}; }
};

using Agent = gofresh::SAC<CandidateActor, gofresh::TwinCritic<float>>;
static_assert(sizeof(Agent) > 0);

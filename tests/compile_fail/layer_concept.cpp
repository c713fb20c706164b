// The Layer concept rejects a type without backward(); without GOFRESH_COMPILE_FAIL the type is
// complete and the file compiles (the positive control).
#include <gofresh/nn/concepts.hpp>

struct CandidateLayer {
  using scalar_type = double;
  const gofresh::Matrix<double>& forward(const gofresh::Matrix<double>& x) { return x; }
#if !defined(GOFRESH_COMPILE_FAIL)
  const gofresh::Matrix<double>& backward(const gofresh::Matrix<double>& dy) { return dy; }
#endif
  void set_training(bool) {}
  bool is_training() const { return true; }
  std::vector<gofresh::nn::Parameter<double>> parameters() { return {}; }
  std::vector<gofresh::nn::Buffer<double>> buffers() { return {}; }
};

static_assert(gofresh::nn::Layer<CandidateLayer>);

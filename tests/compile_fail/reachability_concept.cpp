// The ReachabilityModel concept rejects a model whose logits() is not const (queries must be
// thread-safe); the positive control has it const.
#include <gofresh/reachability/concepts.hpp>

struct CandidateModel {
  using scalar_type = float;
  gofresh::Matrix<float> embed(const gofresh::Matrix<float>& x) const { return x; }
#if defined(GOFRESH_COMPILE_FAIL)
  gofresh::RowVector<float> logits(const gofresh::Matrix<float>& a, const gofresh::Matrix<float>&){
#else
  gofresh::RowVector<float> logits(const gofresh::Matrix<float>& a,
                                   const gofresh::Matrix<float>&) const {
#endif
      return a.colwise().sum();
}
}
;

static_assert(gofresh::ReachabilityModel<CandidateModel>);

// The ReachabilityModel concept rejects a model of scalar_type float whose logits() works on
// double matrices (Eigen would convert them silently in the concept's check and fail deep in the
// graph builder); check_reachability_model names the cause. The positive control is all float.
#include <gofresh/reachability/concepts.hpp>

struct CandidateModel {
  using scalar_type = float;
  gofresh::Matrix<float> embed(const gofresh::Matrix<float>& x) const { return x; }
#if defined(GOFRESH_COMPILE_FAIL)
  Eigen::RowVectorXd logits(const Eigen::MatrixXd& a, const Eigen::MatrixXd&) const {
#else
  gofresh::RowVector<float> logits(const gofresh::Matrix<float>& a,
                                   const gofresh::Matrix<float>&) const {
#endif
      return a.colwise().sum();
}
}
;

static_assert(gofresh::check_reachability_model<CandidateModel>());

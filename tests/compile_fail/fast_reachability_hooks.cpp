// A model whose prepare_nodes() result misspells a fast hook (here logits_range takes no
// direction) is refused by NodeQuery with a message, instead of silently taking the slow path;
// the positive control spells the hooks right.
#include <gofresh/reachability/node_query.hpp>

namespace {

using gofresh::Direction;
using gofresh::Index;
using gofresh::Matrix;
using gofresh::RowVector;
using gofresh::Vector;

struct Prepared {
  Matrix<float> nodes;
  Vector<float> state_key(const Vector<float>& e, Direction) const { return e; }
#if defined(GOFRESH_COMPILE_FAIL)
  void logits_range(const Vector<float>&, Index begin, Index end, float* out) const {
#else
  void logits_range(const Vector<float>&, Direction, Index begin, Index end, float* out) const {
#endif
      for (Index i = begin; i < end; ++i) out[i - begin] = 0.f;
}
};  // namespace

struct UserModel {
  using scalar_type = float;
  Matrix<float> embed(const Matrix<float>& x) const { return x; }
  RowVector<float> logits(const Matrix<float>& a, const Matrix<float>&) const {
    return a.colwise().sum();
  }
  Prepared prepare_nodes(const Matrix<float>& nodes) const { return {nodes}; }
};

}  // namespace

float first_logit(const UserModel& model, const Matrix<float>& nodes) {
  const gofresh::NodeQuery<UserModel> query(model, nodes);
  RowVector<float> out;
  query.logits(Vector<float>(nodes.col(0)), Direction::kOut, out);
  return out(0);
}

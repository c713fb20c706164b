// Finite-difference gradient checks for layers and modules.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>

#include <gofresh/core/random.hpp>
#include <gofresh/core/types.hpp>
#include <gofresh/nn/parameter.hpp>

namespace gofresh::test {

/// Relative error with a floor on the scale, so entries that are both ~0 compare absolutely.
inline double relative_error(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-3});
}

/// Result of a gradient check: the largest relative error over parameters and inputs.
struct GradientCheck {
  double max_param_error = 0;
  double max_input_error = 0;
};

/// Checks the analytic gradients of L = sum(w .* f(x)) against central differences.
/// `forward(x)` runs the module and returns its output; `backward(dy)` accumulates parameter
/// gradients and returns dL/dx (or an empty matrix to skip the input check).
template <class Forward, class Backward>
GradientCheck check_gradients(std::vector<nn::Parameter<double>> params, Matrix<double> x,
                              Forward forward, Backward backward, Rng& rng, double h = 1e-5) {
  Matrix<double> y = forward(x);
  Matrix<double> w(y.rows(), y.cols());
  fill_uniform(rng, w, -1.0, 1.0);
  auto loss = [&](const Matrix<double>& input) { return forward(input).cwiseProduct(w).sum(); };

  nn::zero_grad(params);
  (void)forward(x);
  const Matrix<double> dx = backward(w);
  GradientCheck result;
  for (auto& p : params) {
    const Matrix<double> grad = *p.grad;
    for (Index i = 0; i < p.value->size(); ++i) {
      double& theta = p.value->data()[i];
      const double saved = theta;
      theta = saved + h;
      const double up = loss(x);
      theta = saved - h;
      const double down = loss(x);
      theta = saved;
      result.max_param_error =
          std::max(result.max_param_error, relative_error(grad.data()[i], (up - down) / (2 * h)));
    }
  }
  if (dx.size() > 0) {
    for (Index i = 0; i < x.size(); ++i) {
      Matrix<double> xp = x;
      xp.data()[i] += h;
      Matrix<double> xm = x;
      xm.data()[i] -= h;
      result.max_input_error = std::max(
          result.max_input_error, relative_error(dx.data()[i], (loss(xp) - loss(xm)) / (2 * h)));
    }
  }
  return result;
}

/// A random `rows x cols` matrix with entries in [-1, 1).
inline Matrix<double> random_matrix(Rng& rng, Index rows, Index cols) {
  Matrix<double> m(rows, cols);
  fill_uniform(rng, m, -1.0, 1.0);
  return m;
}

}  // namespace gofresh::test

namespace gofresh::test {

/// check_gradients for a layer or module: uses its forward() and its backward(dy, true) (input
/// gradient requested) or backward(dy).
template <class M>
GradientCheck check_module_gradients(M& module, const Matrix<double>& x, Rng& rng) {
  return check_gradients(
      module.parameters(), x,
      [&](const Matrix<double>& in) { return Matrix<double>(module.forward(in)); },
      [&](const Matrix<double>& dy) {
        if constexpr (requires { module.backward(dy, true); })
          return Matrix<double>(module.backward(dy, true));
        else
          return Matrix<double>(module.backward(dy));
      },
      rng);
}

}  // namespace gofresh::test

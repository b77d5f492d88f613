// Fixed-step solvers. Between t and t_target they take equal steps no longer than max_step,
// so a hit at t_target is landed on exactly and the step pattern does not depend on where the
// previous interval ended.
#include <cmath>

#include "fixed_step.h"

namespace blockflow::solvers {

namespace {
// Steps left to t_target: the smallest n with (t_target - t) / n <= max_step (with a little
// slack so that 0.01 / 0.001 is 10 steps, not 11). A product with 1 / max_step instead of a
// quotient: it differs by an ulp at most, which the slack absorbs, and a division less sits on
// the path from one step to the next.
long long steps_left(double span, double inv_max_step) {
  const double n = std::ceil(span * inv_max_step - 1e-9);
  return n < 1 ? 1 : static_cast<long long>(n);
}
}  // namespace

FixedStep::FixedStep(Method method, double max_step)
    : method_(method), inv_max_step_(1.0 / max_step) {}

void FixedStep::resize(int n) {
  k1_.setZero(n);
  k2_.setZero(n);
  k3_.setZero(n);
  k4_.setZero(n);
  tmp_.setZero(n);
}

double FixedStep::step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) {
  const long long n = steps_left(t_target - t, inv_max_step_);
  const double h = (t_target - t) / static_cast<double>(n);
  // Plain loops rather than Eigen expressions: the state is often a handful of values, where a
  // dynamic-size expression's set-up costs more than its arithmetic. Same operations, same order.
  const Eigen::Index size = x.size();
  double* const xs = x.data();
  if (size > 0) {
    if (method_ == Method::Euler) {
      f.derivatives(t, x, k1_);
      for (Eigen::Index i = 0; i < size; ++i) xs[i] += h * k1_[i];
    } else {
      // Classical Runge-Kutta: x1 = x0 + h/6 (k1 + 2 k2 + 2 k3 + k4)
      const double half = 0.5 * h, sixth = h / 6.0;
      f.derivatives(t, x, k1_);
      for (Eigen::Index i = 0; i < size; ++i) tmp_[i] = xs[i] + half * k1_[i];
      f.derivatives(t + half, tmp_, k2_);
      for (Eigen::Index i = 0; i < size; ++i) tmp_[i] = xs[i] + half * k2_[i];
      f.derivatives(t + half, tmp_, k3_);
      for (Eigen::Index i = 0; i < size; ++i) tmp_[i] = xs[i] + h * k3_[i];
      f.derivatives(t + h, tmp_, k4_);
      for (Eigen::Index i = 0; i < size; ++i) xs[i] += sixth * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
    }
  }
  return n == 1 ? t_target : t + h;
}

}  // namespace blockflow::solvers

// Fixed-step solvers. Between t and t_target they take equal steps no longer than max_step,
// so a hit at t_target is landed on exactly and the step pattern does not depend on where the
// previous interval ended.
#include <cmath>

#include "fixed_step.h"

namespace blockflow::solvers {

namespace {
// Steps left to t_target: the smallest n with (t_target - t) / n <= max_step (with a little
// slack so that 0.01 / 0.001 is 10 steps, not 11).
long long steps_left(double span, double max_step) {
  const double n = std::ceil(span / max_step - 1e-9);
  return n < 1 ? 1 : static_cast<long long>(n);
}
}  // namespace

FixedStep::FixedStep(Method method, double max_step) : method_(method), max_step_(max_step) {}

void FixedStep::resize(int n) {
  k1_.setZero(n);
  k2_.setZero(n);
  k3_.setZero(n);
  k4_.setZero(n);
  tmp_.setZero(n);
}

double FixedStep::step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) {
  const long long n = steps_left(t_target - t, max_step_);
  const double h = (t_target - t) / static_cast<double>(n);
  if (x.size() > 0) {
    if (method_ == Method::Euler) {
      f.derivatives(t, x, k1_);
      x.noalias() += h * k1_;
    } else {
      // Classical Runge-Kutta: x1 = x0 + h/6 (k1 + 2 k2 + 2 k3 + k4)
      f.derivatives(t, x, k1_);
      tmp_ = x + (0.5 * h) * k1_;
      f.derivatives(t + 0.5 * h, tmp_, k2_);
      tmp_ = x + (0.5 * h) * k2_;
      f.derivatives(t + 0.5 * h, tmp_, k3_);
      tmp_ = x + h * k3_;
      f.derivatives(t + h, tmp_, k4_);
      x.noalias() += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    }
  }
  return n == 1 ? t_target : t + h;
}

}  // namespace blockflow::solvers

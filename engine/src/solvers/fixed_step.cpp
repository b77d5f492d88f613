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

void FixedStep::resize(int n) { stages_.setZero(5 * static_cast<Eigen::Index>(n)); }

namespace {
// One classical Runge-Kutta step, x1 = x0 + h/6 (k1 + 2 k2 + 2 k3 + k4). Plain loops rather than
// Eigen expressions: the state is often a handful of values, where a dynamic-size expression's
// set-up costs more than its arithmetic. kSize > 0: the size as a constant (the loops unroll);
// 0: read at run time. Same operations, same order either way. half = h / 2 and sixth = h / 6
// come from the plan (made once for its steps).
template <int kSize>
void rk4(OdeSystem& f, double t, double h, double half, double sixth, Eigen::VectorXd& x, double* stages) {
  const Eigen::Index size = kSize > 0 ? kSize : x.size();
  double* const xs = x.data();
  double* const k1 = stages;
  double* const k2 = k1 + size;
  double* const k3 = k2 + size;
  double* const k4 = k3 + size;
  double* const tmp = k4 + size;
  f.derivatives(t, xs, k1);
  for (Eigen::Index i = 0; i < size; ++i) tmp[i] = xs[i] + half * k1[i];
  f.derivatives(t + half, tmp, k2);
  for (Eigen::Index i = 0; i < size; ++i) tmp[i] = xs[i] + half * k2[i];
  f.derivatives(t + half, tmp, k3);
  for (Eigen::Index i = 0; i < size; ++i) tmp[i] = xs[i] + h * k3[i];
  f.derivatives(t + h, tmp, k4);
  for (Eigen::Index i = 0; i < size; ++i) xs[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}
}  // namespace

double FixedStep::step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) {
  // The steps to t_target are planned when it is first aimed at: n equal steps of h from t0.
  // While the caller keeps aiming at it from where the last step ended, the plan goes on (no
  // new division and rounding per step); anything else plans afresh. The Simulator's intervals
  // end at a hit, a time event or the t_stop of its advance_to, so a plan never outlives the
  // call that made it (a stopped run does not resume). Step k ends at t0 + k h (not at the
  // previous end plus h, which drifts over a long span), the last one exactly at t_target.
  if (!(t_target == plan_target_ && t == plan_next_t_ && plan_left_ > 0)) {
    plan_steps_ = plan_left_ = steps_left(t_target - t, inv_max_step_);
    plan_h_ = (t_target - t) / static_cast<double>(plan_steps_);
    plan_half_ = 0.5 * plan_h_;  // made once per plan, not per step: a division less per step
    plan_sixth_ = plan_h_ / 6.0;
    plan_t0_ = t;
    plan_target_ = t_target;
  }
  const double h = plan_h_;
  const Eigen::Index size = x.size();
  if (size > 0) {
    if (method_ == Method::Euler) {
      double* const xs = x.data();
      double* const k1 = stages_.data();
      f.derivatives(t, xs, k1);
      for (Eigen::Index i = 0; i < size; ++i) xs[i] += h * k1[i];
    } else {
      switch (size) {
        case 1: rk4<1>(f, t, h, plan_half_, plan_sixth_, x, stages_.data()); break;
        case 2: rk4<2>(f, t, h, plan_half_, plan_sixth_, x, stages_.data()); break;
        case 3: rk4<3>(f, t, h, plan_half_, plan_sixth_, x, stages_.data()); break;
        case 4: rk4<4>(f, t, h, plan_half_, plan_sixth_, x, stages_.data()); break;
        default: rk4<0>(f, t, h, plan_half_, plan_sixth_, x, stages_.data()); break;
      }
    }
  }
  --plan_left_;
  plan_next_t_ = plan_left_ == 0 ? t_target : plan_t0_ + static_cast<double>(plan_steps_ - plan_left_) * h;
  return plan_next_t_;
}

}  // namespace blockflow::solvers

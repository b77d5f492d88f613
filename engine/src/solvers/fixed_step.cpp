// Fixed-step solvers. Between t and t_target they take equal steps no longer than max_step,
// so a hit at t_target is landed on exactly and the step pattern does not depend on where the
// previous interval ended.
#include "fixed_step.h"

namespace blockflow::solvers {

FixedStep::FixedStep(Method method, double max_step)
    : method_(method), inv_max_step_(1.0 / max_step) {}

void FixedStep::resize(int n) { stages_.setZero(5 * static_cast<Eigen::Index>(n)); }

namespace {
// The step and the plan are compiled::rk4_step and compiled::make_plan (compiled_runtime.h),
// which a compiled diagram's code calls too: the two modes do the same arithmetic.
template <int kSize>
void rk4(OdeSystem& f, const compiled::Plan& p, double t, Eigen::VectorXd& x, double* stages) {
  compiled::rk4_step<kSize>([&f](double ts, const double* xs, double* k) { f.derivatives(ts, xs, k); }, t, p.h,
                            p.half, p.sixth, static_cast<long>(x.size()), x.data(), stages);
}
}  // namespace

double FixedStep::step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) {
  // The steps to t_target are planned when it is first aimed at: n equal steps of h from t0.
  // While the caller keeps aiming at it from where the last step ended, the plan goes on (no
  // new division and rounding per step); anything else plans afresh. The Simulator's intervals
  // end at a hit, a time event or the t_stop of its advance_to, so a plan never outlives the
  // call that made it (a stopped run does not resume). Step k ends at t0 + k h (not at the
  // previous end plus h, which drifts over a long span), the last one exactly at t_target.
  if (!(t_target == plan_.target && t == plan_next_t_ && plan_left_ > 0)) {
    plan_ = compiled::make_plan(t, t_target, inv_max_step_);
    plan_left_ = plan_.n;
  }
  const double h = plan_.h;
  const Eigen::Index size = x.size();
  if (size > 0) {
    if (method_ == Method::Euler) {
      double* const xs = x.data();
      double* const k1 = stages_.data();
      compiled::euler_step<0>([&f](double ts, const double* xv, double* k) { f.derivatives(ts, xv, k); }, t, h,
                              static_cast<long>(size), xs, k1);
    } else {
      switch (size) {
        case 1: rk4<1>(f, plan_, t, x, stages_.data()); break;
        case 2: rk4<2>(f, plan_, t, x, stages_.data()); break;
        case 3: rk4<3>(f, plan_, t, x, stages_.data()); break;
        case 4: rk4<4>(f, plan_, t, x, stages_.data()); break;
        default: rk4<0>(f, plan_, t, x, stages_.data()); break;
      }
    }
  }
  --plan_left_;
  plan_next_t_ = plan_.time(plan_.n - plan_left_);
  return plan_next_t_;
}

}  // namespace blockflow::solvers

#pragma once
#include "blockflow/solver.h"

namespace blockflow::solvers {

class FixedStep : public Solver {
 public:
  enum class Method { Euler, RK4 };
  FixedStep(Method method, double max_step);
  const char* name() const override { return method_ == Method::Euler ? "euler" : "rk4"; }
  bool variable_step() const override { return false; }
  void resize(int n) override;
  double step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) override;

 private:
  Method method_;
  double inv_max_step_;  // 1 / max_step
  // The stages k1 .. k4 and the stage state, n values each, one after the other in one buffer:
  // a step touches two or three cache lines for a small state instead of five.
  Eigen::VectorXd stages_;
  // The steps planned towards plan_target_: plan_steps_ of plan_h_ from plan_t0_, plan_left_ of
  // them still to take, the next from plan_next_t_.
  double plan_target_ = 0.0, plan_t0_ = 0.0, plan_next_t_ = 0.0, plan_h_ = 0.0;
  double plan_half_ = 0.0, plan_sixth_ = 0.0;  // h / 2 and h / 6 of the plan
  long long plan_steps_ = 0, plan_left_ = 0;
};

}  // namespace blockflow::solvers

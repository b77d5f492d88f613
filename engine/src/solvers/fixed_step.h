#pragma once
#include "blockflow/compiled_runtime.h"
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
  bool euler() const { return method_ == Method::Euler; }
  double inv_max_step() const { return inv_max_step_; }

 private:
  Method method_;
  double inv_max_step_;  // 1 / max_step
  // The stages k1 .. k4 and the stage state, n values each, one after the other in one buffer:
  // a step touches two or three cache lines for a small state instead of five.
  Eigen::VectorXd stages_;
  // The steps planned towards plan_.target, plan_left_ of them still to take, the next from
  // plan_next_t_.
  compiled::Plan plan_;
  double plan_next_t_ = 0.0;
  long long plan_left_ = 0;
};

}  // namespace blockflow::solvers

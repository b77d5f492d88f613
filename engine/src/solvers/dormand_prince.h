#pragma once
#include "blockflow/solver.h"

namespace blockflow::solvers {

// Dormand & Prince (1980) RK5(4)7M: the 5th-order solution is propagated, the embedded
// 4th-order one estimates the error (Hairer, Norsett & Wanner, Solving ODEs I, II.5).
class DormandPrince : public Solver {
 public:
  explicit DormandPrince(const SimulationSettings& s);
  const char* name() const override { return "dopri45"; }
  bool variable_step() const override { return true; }
  void resize(int n) override;
  double step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) override;

 private:
  double initial_step(OdeSystem& f, double t, const Eigen::VectorXd& x);
  double rtol_, atol_, max_step_, min_step_, h_ = 0.0;
  Eigen::VectorXd k1_, k2_, k3_, k4_, k5_, k6_, k7_, y_, x5_, err_;
};

}  // namespace blockflow::solvers

#pragma once
// Integrators of xdot = f(t, x) over the flat continuous state. A solver knows nothing of
// blocks: the Simulator hands it an OdeSystem that evaluates the diagram's derivatives with the
// discrete outputs held. Internal to the engine: a diagram names its solver
// (simulation.solver), solvers are not plugged in, and OdeSystem is not part of the plugin API.
#include <Eigen/Dense>
#include <memory>
#include <string>

#include "blockflow/diagram_spec.h"

namespace blockflow {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  // xdot = f(t, x); x and xdot each hold the n values of the state (Solver::resize(n)).
  virtual void derivatives(double t, const double* x, double* xdot) = 0;
  void derivatives(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xdot) { derivatives(t, x.data(), xdot.data()); }
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual const char* name() const = 0;
  virtual bool variable_step() const = 0;
  // Prepares work buffers for n states.
  virtual void resize(int n) = 0;
  // One accepted step from t towards t_target (never beyond it). Updates x and returns the time
  // reached; returns exactly t_target when the step lands on it. Throws RunError when it cannot.
  virtual double step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) = 0;
};

// Fixed step: between t and t_target, equal steps no longer than max_step.
//   euler:  x1 = x0 + h f(t0, x0)
//   rk4:    classical 4-stage Runge-Kutta (local error O(h^5), global O(h^4))
// Variable step:
//   dopri45: Dormand-Prince 5(4), local extrapolation, error norm
//            sqrt(mean((e_i / (atol + rtol max(|x0_i|, |x1_i|)))^2)) <= 1,
//            step factor 0.9 (1/err)^(1/5) clamped to [0.2, 5]; fails below min_step.
std::unique_ptr<Solver> make_solver(const SimulationSettings& settings);  // throws DiagramError

}  // namespace blockflow

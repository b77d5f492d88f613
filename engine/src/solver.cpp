#include "blockflow/solver.h"

#include "blockflow/errors.h"
#include "solvers/dormand_prince.h"
#include "solvers/fixed_step.h"

namespace blockflow {

std::unique_ptr<Solver> make_solver(const SimulationSettings& s) {
  if (s.solver == "euler") return std::make_unique<solvers::FixedStep>(solvers::FixedStep::Method::Euler, s.max_step);
  if (s.solver == "rk4") return std::make_unique<solvers::FixedStep>(solvers::FixedStep::Method::RK4, s.max_step);
  if (s.solver == "dopri45") return std::make_unique<solvers::DormandPrince>(s);
  throw DiagramError("sim.solver", "/simulation/solver", "unknown solver '" + s.solver + "'; expected one of: euler, rk4, dopri45");
}

}  // namespace blockflow

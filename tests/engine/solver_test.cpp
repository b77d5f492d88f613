// Solvers against analytic solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "blockflow/diagram_builder.h"
#include "blockflow/simulator.h"
#include "engine/test_blocks.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

// Final state of x' = A x from x0 over [0, t_end].
Eigen::VectorXd integrate(const Eigen::MatrixXd& A, const Eigen::VectorXd& x0, SimulationSettings s) {
  DiagramBuilder b;
  b.add_block("ode", std::make_unique<LinearOde>(A, x0));
  auto d = b.build();
  Simulator sim(*d, s);
  sim.run();
  EXPECT_EQ(sim.context().t, s.t_end);
  return sim.context().x;
}

SimulationSettings fixed(const char* solver, double h, double t_end) {
  SimulationSettings s;
  s.solver = solver;
  s.max_step = h;
  s.t_end = t_end;
  return s;
}

// x' = -x, x(0) = 1: x(t) = exp(-t).
TEST(Rk4, DecayErrorShrinks16TimesWhenTheStepHalves) {
  Eigen::MatrixXd A(1, 1);
  A << -1.0;
  Eigen::VectorXd x0(1);
  x0 << 1.0;
  const double exact = std::exp(-2.0);
  const double e1 = std::fabs(integrate(A, x0, fixed("rk4", 0.1, 2.0))[0] - exact);
  const double e2 = std::fabs(integrate(A, x0, fixed("rk4", 0.05, 2.0))[0] - exact);
  const double e3 = std::fabs(integrate(A, x0, fixed("rk4", 0.025, 2.0))[0] - exact);
  // 4th order: the ratio tends to 2^4 = 16 as h -> 0.
  EXPECT_NEAR(e1 / e2, 16.0, 1.0);
  EXPECT_NEAR(e2 / e3, 16.0, 0.5);
  EXPECT_LT(e3, 1e-7);
}

// x'' + 2 zeta w x' + w^2 x = 0 as a first-order system; exact solution by hand.
Eigen::Vector2d damped_exact(double t, double w, double zeta) {
  const double wd = w * std::sqrt(1 - zeta * zeta);
  const double a = zeta * w;
  // x(0) = 1, v(0) = 0: x = e^{-a t}(cos wd t + a/wd sin wd t)
  const double x = std::exp(-a * t) * (std::cos(wd * t) + a / wd * std::sin(wd * t));
  const double v = -std::exp(-a * t) * (w * w / wd) * std::sin(wd * t);
  return {x, v};
}

TEST(Rk4, DampedOscillatorErrorShrinks16TimesWhenTheStepHalves) {
  const double w = 3.0, zeta = 0.2;
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -w * w, -2 * zeta * w;
  Eigen::VectorXd x0(2);
  x0 << 1, 0;
  const Eigen::Vector2d exact = damped_exact(5.0, w, zeta);
  const double e1 = (integrate(A, x0, fixed("rk4", 0.02, 5.0)) - exact).norm();
  const double e2 = (integrate(A, x0, fixed("rk4", 0.01, 5.0)) - exact).norm();
  EXPECT_NEAR(e1 / e2, 16.0, 1.0);
  EXPECT_LT(e2, 1e-7);
}

TEST(Euler, DecayErrorHalvesWhenTheStepHalves) {
  Eigen::MatrixXd A(1, 1);
  A << -1.0;
  Eigen::VectorXd x0(1);
  x0 << 1.0;
  const double exact = std::exp(-1.0);
  const double e1 = std::fabs(integrate(A, x0, fixed("euler", 0.001, 1.0))[0] - exact);
  const double e2 = std::fabs(integrate(A, x0, fixed("euler", 0.0005, 1.0))[0] - exact);
  EXPECT_NEAR(e1 / e2, 2.0, 0.01);
  // One Euler step is exactly x (1 - h).
  EXPECT_DOUBLE_EQ(integrate(A, x0, fixed("euler", 0.5, 0.5))[0], 0.5);
}

TEST(Dopri45, WithinToleranceOfTheAnalyticSolution) {
  const double w = 3.0, zeta = 0.2;
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -w * w, -2 * zeta * w;
  Eigen::VectorXd x0(2);
  x0 << 1, 0;
  const Eigen::Vector2d exact = damped_exact(5.0, w, zeta);
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    SimulationSettings s;
    s.solver = "dopri45";
    s.t_end = 5.0;
    s.rtol = tol;
    s.atol = tol;
    const double err = (integrate(A, x0, s) - exact).cwiseAbs().maxCoeff();
    // Global error of a well-behaved non-stiff problem stays within a small multiple of the
    // local tolerance over a few periods.
    EXPECT_LT(err, 10 * tol) << "tol " << tol;
  }
}

TEST(Dopri45, TakesFewerStepsWhenTheToleranceIsLooser) {
  Eigen::MatrixXd A(1, 1);
  A << -1.0;
  Eigen::VectorXd x0(1);
  x0 << 1.0;
  auto steps = [&](double tol) {
    DiagramBuilder b;
    b.add_block("ode", std::make_unique<LinearOde>(A, x0));
    auto d = b.build();
    SimulationSettings s;
    s.solver = "dopri45";
    s.t_end = 10.0;
    s.rtol = tol;
    s.atol = tol;
    Simulator sim(*d, s);
    sim.run();
    EXPECT_NEAR(sim.context().x[0], std::exp(-10.0), 20 * tol);
    return sim.steps();
  };
  EXPECT_LT(steps(1e-4), steps(1e-9));
}

// x' = -0.5 x, x(0) = 1: x(t) = exp(-t / 2).
std::unique_ptr<LinearOde> half_decay() {
  Eigen::MatrixXd A(1, 1);
  A << -0.5;
  Eigen::VectorXd x0(1);
  x0 << 1.0;
  return std::make_unique<LinearOde>(A, x0);
}

// The solver must land exactly on every discrete hit, whatever its own step choice.
TEST(Dopri45, LandsExactlyOnDiscreteHitsAndTEnd) {
  DiagramBuilder b;
  b.add_block("ode", half_decay());
  b.add_block("probe", std::make_unique<Probe>(SampleTime::discrete(0.3)));
  b.connect("ode.y", "probe.u");
  auto d = b.build();
  SimulationSettings s;
  s.solver = "dopri45";
  s.t_end = 3.05;
  s.rtol = 1e-8;
  s.atol = 1e-10;
  Simulator sim(*d, s);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("probe");
  ASSERT_EQ(tr.t.size(), 11u);  // 0, 0.3, ..., 3.0
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_EQ(tr.t[k], decimal(3 * static_cast<long long>(k), 1));  // 0.9, not 3 * 0.3 = 0.8999999999999999
    EXPECT_NEAR(tr.rows[k][0], std::exp(-0.5 * tr.t[k]), 1e-7);
  }
  EXPECT_EQ(sim.context().t, 3.05);
}

// Between hits 0.01 s apart with max_step 0.001, the grid times' rounding leaves the last step
// of an interval 1e-12 relative short of the hit: a step may not stop there and leave a 1e-15 s
// sliver to go. Every major step (recorded by a probe at every step) is at least min_step long.
TEST(Dopri45, TakesNoSliverStepBeforeAHit) {
  DiagramBuilder b;
  b.add_block("ode", half_decay());
  b.add_block("ticks", std::make_unique<Probe>(SampleTime::discrete(0.01)));
  b.add_block("every", std::make_unique<Probe>(SampleTime::continuous()));
  b.connect("ode.y", "ticks.u");
  b.connect("ode.y", "every.u");
  auto d = b.build();
  SimulationSettings s;
  s.solver = "dopri45";
  s.t_end = 3.2;
  s.max_step = 0.001;
  Simulator sim(*d, s);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("every");
  ASSERT_GT(tr.t.size(), 3200u);
  const double min_step = 1e-12 * 3.2;  // the default
  double shortest = 1.0;
  for (std::size_t k = 1; k < tr.t.size(); ++k) shortest = std::min(shortest, tr.t[k] - tr.t[k - 1]);
  EXPECT_GE(shortest, min_step);
  EXPECT_EQ(rec.trace("ticks").t.size(), 320u);  // 0, 0.01, ..., 3.19: every hit still taken
}

// max_step dividing the hits' period: every interval is max_step steps, whatever the rounding of
// the grid times (a span a few ulps over max_step was taken in two halves, 9 % more steps over
// 20 s). x' = -x/2 keeps the error far below the tolerance, so only max_step bounds the step.
TEST(Dopri45, AnIntervalOfWholeMaxStepsTakesNoHalfSteps) {
  DiagramBuilder b;
  b.add_block("ode", half_decay());
  b.add_block("ticks", std::make_unique<Probe>(SampleTime::discrete(0.01)));
  b.add_block("every", std::make_unique<Probe>(SampleTime::continuous()));
  b.connect("ode.y", "ticks.u");
  b.connect("ode.y", "every.u");
  auto d = b.build();
  SimulationSettings s;
  s.solver = "dopri45";
  s.t_end = 20;
  s.max_step = 0.001;
  s.rtol = 1e-3;
  Simulator sim(*d, s);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("every");
  int short_steps = 0;  // shorter than 0.9 max_step: the first ones (the starting step grows) and halves
  for (std::size_t k = 1; k < tr.t.size(); ++k) short_steps += tr.t[k] - tr.t[k - 1] < 0.0009;
  EXPECT_LE(short_steps, 10) << tr.t.size() << " steps";
  EXPECT_LE(tr.t.size(), 20000u + 10u);
}

// x' = 1e200 from 0: x(t) = 1e200 t. The starting step's norms overflow (f / scale ~ 1e209);
// the step must start small, not at 0 (which was accepted with an error of 0 and never moved t),
// and grow. The same with atol = 1e-300, where f / scale overflows from f = 1e9 on.
TEST(Dopri45, HugeDerivativesStillAdvance) {
  class Rate : public Block {
   public:
    explicit Rate(double r) : r_(r) {
      add_output("y", 1);
      set_continuous_state_size(1);
      set_sample_time(SampleTime::continuous());
    }
    void output(const BlockContext& c) const override { c.out(0) = c.x(); }
    void derivatives(const BlockContext&, Vector xdot) const override { xdot[0] = r_; }

   private:
    double r_;
  };
  for (const auto& [rate, atol] : {std::pair{1e200, 1e-9}, std::pair{1e10, 1e-300}}) {
    DiagramBuilder b;
    b.add_block("x", std::make_unique<Rate>(rate));
    auto d = b.build();
    SimulationSettings s;
    s.solver = "dopri45";
    s.t_end = 1.0;
    s.atol = atol;
    Simulator sim(*d, s);
    sim.run();
    EXPECT_EQ(sim.context().t, 1.0);
    EXPECT_NEAR(sim.context().x[0] / rate, 1.0, 1e-12) << rate;
    EXPECT_LT(sim.steps(), 1000) << rate;  // from min_step up by 5x a step: about 70
  }
}

TEST(Dopri45, FailsWithAClearErrorBelowMinStep) {
  // x' = x^2 from 1 blows up at t = 1; the step size collapses before it.
  class Blowup : public Block {
   public:
    Blowup() {
      add_output("y", 1);
      set_continuous_state_size(1);
      set_sample_time(SampleTime::continuous());
    }
    void initialize(Vector x0, Vector) const override { x0[0] = 1.0; }
    void output(const BlockContext& c) const override { c.out(0) = c.x(); }
    void derivatives(const BlockContext& c, Vector xdot) const override { xdot[0] = c.x()[0] * c.x()[0]; }
  };
  DiagramBuilder b;
  b.add_block("blow", std::make_unique<Blowup>());
  auto d = b.build();
  SimulationSettings s;
  s.solver = "dopri45";
  s.t_end = 2.0;
  s.min_step = 1e-6;
  Simulator sim(*d, s);
  try {
    sim.run();
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_TRUE(e.id() == "solver.min_step" || e.id() == "run.nonfinite") << e.id();
    EXPECT_LT(sim.context().t, 1.0);
  }
}

}  // namespace
}  // namespace blockflow::testing

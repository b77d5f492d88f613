#include <gtest/gtest.h>

#include <cmath>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// constant `value` -> integrator `params` -> scope every 0.1 s.
std::string integrate(const char* value, const std::string& params) {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(value) + R"(}},
      {"id": "i", "type": "integrator", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                 R"([{"from": "c.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"}])");
}

// The integral of a constant is a ramp, which rk4 reproduces to rounding (100 steps of ~1e-16).
TEST(Integrator, ConstantGivesARampFromInitial) {
  auto r = run_json(integrate("2", R"({"initial": 1})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("i.y");
  ASSERT_EQ(y.size(), 10u);
  EXPECT_EQ(y[0], 1.0);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 1.0 + 2.0 * tr.t[k], 1e-12);
}

TEST(Integrator, VectorInitialSetsTheWidth) {
  auto r = run_json(integrate("[1, 2]", R"({"initial": [1, -1]})"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"i.y[0]", "i.y[1]"}));
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_NEAR(tr.rows[k][0], 1.0 + tr.t[k], 1e-12);
    EXPECT_NEAR(tr.rows[k][1], -1.0 + 2.0 * tr.t[k], 1e-12);
  }
}

TEST(Integrator, ScalarInitialIsBroadcast) {
  auto r = run_json(integrate("[1, 2]", R"({"initial": 3})"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns.size(), 2u);
  EXPECT_EQ(tr.rows[0], (std::vector<double>{3.0, 3.0}));
  EXPECT_NEAR(tr.rows.back()[0], 3.0 + tr.t.back(), 1e-12);
  EXPECT_NEAR(tr.rows.back()[1], 3.0 + 2.0 * tr.t.back(), 1e-12);
}

// Two integrators in series from a constant 1: y = t^2 / 2, a polynomial rk4 integrates exactly.
TEST(Integrator, DoubleIntegratorGivesHalfTSquared) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant"},
      {"id": "v", "type": "integrator"},
      {"id": "p", "type": "integrator"},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "c.y", "to": "v.u"}, {"from": "v.y", "to": "p.u"},
                                {"from": "p.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("p.y");
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 0.5 * tr.t[k] * tr.t[k], 1e-12);
}

// x'' = -x + f, f = 0, x(0) = 1: cos t. The loop has no algebraic part because an integrator's
// output depends on its state only. (The forcing input f gives the loop its width: a loop of
// blocks that all inherit widths has none.) rk4's phase error is h^5/120 per step: 100 steps of
// 0.01 give ~1e-12; 1e-9 leaves room without hiding a wrong law (Euler would be off by ~5e-3).
TEST(Integrator, ClosesAFeedbackLoop) {
  auto r = run_json(diagram(R"([
      {"id": "f", "type": "constant", "params": {"value": 0}},
      {"id": "s", "type": "sum", "params": {"signs": "+-"}},
      {"id": "v", "type": "integrator"},
      {"id": "x", "type": "integrator", "params": {"initial": 1}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "f.y", "to": "s.u1"}, {"from": "x.y", "to": "s.u2"},
                                {"from": "s.y", "to": "v.u"}, {"from": "v.y", "to": "x.u"},
                                {"from": "x.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("x.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], std::cos(tr.t[k]), 1e-9) << "t = " << tr.t[k];
}

TEST(Integrator, RejectsAnInputOtherThanTheWidthOfInitial) {
  expect_rejected(integrate("[1, 2, 3]", R"({"initial": [0, 0]})"), "connect.width", "/connections/0");
}

}  // namespace

namespace {

// dopri45 on x' = sin(w t), x(0) = 0: x(t) = (1 - cos w t) / w. `every` records every major step.
std::string sine_integral(double w, const std::string& simulation, const char* period) {
  return blockflow::testing::diagram(R"([{"id": "src", "type": "sine", "params": {"amplitude": 1, "frequency": )" +
                                         std::to_string(w) + R"(}},
                      {"id": "i", "type": "integrator"},
                      {"id": "log", "type": "scope", "params": {"period": )" +
                                         std::string(period) + R"(}},
                      {"id": "every", "type": "scope"}])",
                                     R"([{"from": "src.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"},
                                         {"from": "i.y", "to": "every.u1"}])",
                                     simulation);
}

// A step stretched to land on a hit (it would have left a sliver) that fails its error test is
// retried shorter, not stretched again: with min_step large against the steps (0.001 s) and
// tight tolerances the same step was rejected for ever. The run ends, on the exact answer.
TEST(Dopri45Landing, ARejectedLandingStepIsRetriedShorter) {
  const double w = 20.0;
  auto r = blockflow::testing::run_json(sine_integral(
      w, R"({"t_end": 1, "solver": "dopri45", "max_step": 0.01, "min_step": 0.001, "rtol": 1e-10, "atol": 1e-13})", "0.01"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 100u);
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    EXPECT_NEAR(tr.rows[k][0], (1.0 - std::cos(w * tr.t[k])) / w, 1e-9) << "t = " << tr.t[k];
}

// No step is longer than max_step: with hits every 0.015 s, max_step 0.01 and min_step 0.009,
// a step of max_step leaves 0.005 s to the hit. That was taken for a sliver (less than
// min_step) and absorbed, a step of 0.015 s; a stretch is now at most 1 % and never past
// max_step, so the steps are 0.01 and 0.005 s.
TEST(Dopri45Landing, NoStepIsLongerThanMaxStep) {
  auto r = blockflow::testing::run_json(
      sine_integral(3.0, R"({"t_end": 1.5, "solver": "dopri45", "max_step": 0.01, "min_step": 0.009})", "0.015"));
  const auto& t = r.recorder.trace("every").t;
  ASSERT_GT(t.size(), 150u);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_LE(t[k] - t[k - 1], 0.01 + 1e-15) << "t = " << t[k];
  EXPECT_EQ(r.recorder.trace("log").t.size(), 100u);  // every hit taken
}

}  // namespace

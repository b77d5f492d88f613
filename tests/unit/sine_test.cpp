#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::run_json;

// y = 1 + 2 sin(pi/2 t + pi/2) = 1 + 2 cos(pi/2 t): 3, 1, -1, 1 at t = 0, 1, 2, 3.
TEST(Sine, MatchesHandValuesAtQuarterPeriods) {
  auto r = run_json(diagram(R"([
      {"id": "w", "type": "sine", "params": {"amplitude": 2, "frequency": 1.5707963267948966,
                                             "phase": 1.5707963267948966, "bias": 1}},
      {"id": "log", "type": "scope", "params": {"period": 1}}])",
                            R"([{"from": "w.y", "to": "log.u1"}])",
                            R"({"t_end": 4.0, "solver": "rk4", "max_step": 0.1})"));
  const auto y = r.recorder.trace("log").column("w.y");
  ASSERT_EQ(y.size(), 4u);
  // pi/2 is rounded to a double, so cos(k pi/2) is off by ~1e-16 per unit of k.
  EXPECT_NEAR(y[0], 3.0, 1e-12);
  EXPECT_NEAR(y[1], 1.0, 1e-12);
  EXPECT_NEAR(y[2], -1.0, 1e-12);
  EXPECT_NEAR(y[3], 1.0, 1e-12);
}

// A continuous sine is evaluated at the solver's stage times: its integral from 0 is 1 - cos t.
// rk4 on a pure quadrature is Simpson's rule, error h^4/2880 max|sin''''| per unit time with
// h = 0.01: about 4e-12 over 1 s. A sine held over each step would be off by ~5e-3.
TEST(Sine, ContinuousSineIntegratesToOneMinusCosine) {
  auto r = run_json(diagram(R"([
      {"id": "w", "type": "sine"},
      {"id": "i", "type": "integrator"},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "w.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("i.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k)
    EXPECT_NEAR(y[k], 1.0 - std::cos(tr.t[k]), 1e-11) << "t = " << tr.t[k];
}

// With a period the sine is sampled at t = 0, 1, 2 and held: sin(0) = 0, sin(pi/2) = 1,
// sin(pi) = 0, each until the next hit (t_end = 3 itself is not a hit).
TEST(Sine, WithPeriodIsSampledAndHeld) {
  auto r = run_json(diagram(R"([
      {"id": "w", "type": "sine", "params": {"frequency": 1.5707963267948966, "period": 1}},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "w.y", "to": "log.u1"}])",
                            R"({"t_end": 3.0, "solver": "rk4", "max_step": 0.25})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("w.y");
  const double held[] = {0.0, 1.0, 0.0};
  int between = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const int hit = std::min(2, static_cast<int>(std::floor(tr.t[k] + 1e-9)));
    EXPECT_NEAR(y[k], held[hit], 1e-12) << "t = " << tr.t[k];
    between += std::fabs(tr.t[k] - std::round(tr.t[k])) > 1e-9;
  }
  EXPECT_GE(between, 6) << "the continuous scope should record between the sine's hits";
}

}  // namespace

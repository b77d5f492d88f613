#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::run_json;

TEST(Step, SwitchesFromBeforeToAfterAtTime) {
  auto r = run_json(diagram(R"([
      {"id": "s", "type": "step", "params": {"time": 0.5, "before": 2, "after": 5}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "s.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("s.y");
  ASSERT_EQ(y.size(), 10u);
  // t = 0 ... 0.4: before; t = 0.5 (the switch itself) ... 0.9: after.
  for (int k = 0; k < 5; ++k) EXPECT_EQ(y[k], 2.0) << "t = " << tr.t[k];
  for (int k = 5; k < 10; ++k) EXPECT_EQ(y[k], 5.0) << "t = " << tr.t[k];
}

TEST(Step, AtTimeZeroIsAfterFromTheStart) {
  auto r = run_json(diagram(R"([
      {"id": "s", "type": "step", "params": {"time": 0, "before": -1, "after": 3}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "s.y", "to": "log.u1"}])"));
  const auto y = r.recorder.trace("log").column("s.y");
  ASSERT_EQ(y.size(), 2u);
  EXPECT_EQ(y[0], 3.0);
  EXPECT_EQ(y[1], 3.0);
}

// The switch at 0.55 s lies inside a 0.1 s solver step. The simulator must land a major step
// on it (next_time_event); then the integral of the step is exactly the ramp max(0, t - 0.55).
// Integrating across the switch instead would be off by up to 0.05.
TEST(Step, IntegratorSeesACleanSwitch) {
  auto r = run_json(diagram(R"([
      {"id": "s", "type": "step", "params": {"time": 0.55}},
      {"id": "i", "type": "integrator"},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "s.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"}])",
                            R"({"t_end": 1.0, "solver": "rk4", "max_step": 0.1})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("i.y");
  EXPECT_NE(std::find(tr.t.begin(), tr.t.end(), 0.55), tr.t.end()) << "no major step at the switch";
  for (std::size_t k = 0; k < y.size(); ++k) {
    // rk4 integrates a constant exactly; only rounding of t accumulates (~1e-16 per step).
    EXPECT_NEAR(y[k], std::max(0.0, tr.t[k] - 0.55), 1e-12) << "t = " << tr.t[k];
  }
  EXPECT_NEAR(y.back(), 0.45, 1e-12);
}

}  // namespace

#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::run_json;

TEST(Clock, OutputsTheTimeOfEveryMajorStep) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "clk.y", "to": "log.u1"}])",
                            R"({"t_end": 0.5, "solver": "rk4", "max_step": 0.05})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("clk.y");
  ASSERT_GE(y.size(), 11u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], tr.t[k]);
  EXPECT_EQ(y.back(), 0.5);
}

// The clock is continuous, so the solver's stages see their own t: the integral of t is t^2/2,
// which rk4 (exact for polynomials up to degree 4) reproduces to rounding.
TEST(Clock, IntegratesToHalfTSquared) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "i", "type": "integrator"},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "clk.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("i.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 0.5 * tr.t[k] * tr.t[k], 1e-12);
}

}  // namespace

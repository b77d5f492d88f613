#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// A hold of the clock, recorded at every major step: y = t_k, the last hit at or before t. The
// hits are 0, 0.1, ..., 0.4 (t_end = 0.5 is not one), so the last row still holds 0.4.
TEST(ZeroOrderHold, HoldsTheSampleBetweenHits) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "h", "type": "zero_order_hold", "params": {"period": 0.1}},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "clk.y", "to": "h.u"}, {"from": "h.y", "to": "log.u1"}])",
                            R"({"t_end": 0.5, "solver": "rk4", "max_step": 0.025})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("h.y");
  int held = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double last_hit = 0.1 * std::min(4.0, std::floor(tr.t[k] / 0.1 + 1e-9));
    EXPECT_NEAR(y[k], last_hit, 1e-12) << "t = " << tr.t[k];
    held += y[k] < tr.t[k] - 1e-9;
  }
  EXPECT_GE(held, 15) << "the hold should be recorded between hits (3 rows per 0.1 s)";
  EXPECT_NEAR(y.back(), 0.4, 1e-12);
}

// Recorded at twice its rate, the hold repeats each sample once: rows 2j and 2j+1 both show
// the clock of row 2j.
TEST(ZeroOrderHold, SamplesAtItsOwnRate) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "h", "type": "zero_order_hold", "params": {"period": 0.1}},
      {"id": "log", "type": "scope", "params": {"period": 0.05}}])",
                            R"([{"from": "clk.y", "to": "h.u"}, {"from": "clk.y", "to": "log.u1"},
                                {"from": "h.y", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto t = tr.column("clk.y");
  const auto h = tr.column("h.y");
  ASSERT_EQ(h.size(), 20u);
  for (std::size_t k = 0; k < h.size(); ++k) EXPECT_EQ(h[k], t[k - k % 2]) << "k = " << k;
}

// Hits at 0.1, 0.3, ...: before the first one the output is the engine's initial signal, 0.
TEST(ZeroOrderHold, HonoursTheOffset) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "h", "type": "zero_order_hold", "params": {"period": 0.2, "offset": 0.1}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "clk.y", "to": "h.u"}, {"from": "clk.y", "to": "log.u1"},
                                {"from": "h.y", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto t = tr.column("clk.y");
  const auto h = tr.column("h.y");
  ASSERT_EQ(h.size(), 10u);
  EXPECT_EQ(h[0], 0.0);
  for (std::size_t k = 1; k < h.size(); ++k) {
    const std::size_t hit = k % 2 == 1 ? k : k - 1;  // rows 1, 3, 5, ... are hits
    EXPECT_EQ(h[k], t[hit]) << "k = " << k;
  }
}

TEST(ZeroOrderHold, RejectsAnOffsetBeyondThePeriod) {
  expect_rejected(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "h", "type": "zero_order_hold", "params": {"period": 0.1, "offset": 0.25}},
      {"id": "log", "type": "scope"}])",
                          R"([{"from": "clk.y", "to": "h.u"}, {"from": "h.y", "to": "log.u1"}])"),
                  "param.value", "/blocks/1/params/offset");
}

}  // namespace

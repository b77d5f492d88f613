#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// y(t_k) = u(t_(k-1)), y(t_0) = initial: the delayed clock is the previous row's time.
TEST(UnitDelay, ShiftsBySampleAndStartsAtInitial) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.1, "initial": -1}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "clk.y", "to": "z.u"}, {"from": "clk.y", "to": "log.u1"},
                                {"from": "z.y", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto t = tr.column("clk.y");
  const auto z = tr.column("z.y");
  ASSERT_EQ(z.size(), 10u);
  EXPECT_EQ(z[0], -1.0);
  for (std::size_t k = 1; k < z.size(); ++k) EXPECT_EQ(z[k], t[k - 1]) << "k = " << k;
}

// z -> sum(+1) -> z counts samples: y_k = k. Builds only because the delay's output does not
// depend on its input (no algebraic loop), and the loop's width comes from the constant.
TEST(UnitDelay, CountsInAFeedbackLoop) {
  auto r = run_json(diagram(R"([
      {"id": "one", "type": "constant"},
      {"id": "s", "type": "sum"},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.1}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "z.y", "to": "s.u1"}, {"from": "one.y", "to": "s.u2"},
                                {"from": "s.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}])"));
  const auto y = r.recorder.trace("log").column("z.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], static_cast<double>(k));
}

TEST(UnitDelay, VectorInitialSetsTheWidth) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [5, 6]}},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.25, "initial": [1, 2]}},
      {"id": "log", "type": "scope", "params": {"period": 0.25}}])",
                            R"([{"from": "c.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.rows.size(), 4u);
  EXPECT_EQ(tr.rows[0], (std::vector<double>{1.0, 2.0}));
  for (std::size_t k = 1; k < tr.rows.size(); ++k) EXPECT_EQ(tr.rows[k], (std::vector<double>{5.0, 6.0}));
}

TEST(UnitDelay, ScalarInitialIsBroadcast) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [5, 6, 7]}},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.5, "initial": 3}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.rows.size(), 2u);
  EXPECT_EQ(tr.rows[0], (std::vector<double>{3.0, 3.0, 3.0}));
  EXPECT_EQ(tr.rows[1], (std::vector<double>{5.0, 6.0, 7.0}));
}

// Hits at 0.05, 0.15, ..., 0.95: ten of them below t_end = 1.
TEST(UnitDelay, HonoursTheOffset) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.1, "offset": 0.05}},
      {"id": "log", "type": "scope", "params": {"period": 0.1, "offset": 0.05}}])",
                            R"([{"from": "clk.y", "to": "z.u"}, {"from": "clk.y", "to": "log.u1"},
                                {"from": "z.y", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto t = tr.column("clk.y");
  const auto z = tr.column("z.y");
  ASSERT_EQ(z.size(), 10u);
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(t[k], 0.05 + 0.1 * static_cast<double>(k), 1e-12);
  EXPECT_EQ(z[0], 0.0);
  for (std::size_t k = 1; k < z.size(); ++k) EXPECT_EQ(z[k], t[k - 1]) << "k = " << k;
}

// Before its first hit at t = offset the delay already outputs `initial` (Simulink's initial
// condition), not 0: a scope recording every major step sees it from t = 0.
TEST(UnitDelay, OutputsInitialBeforeItsFirstHit) {
  auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 0.3, "solver": "rk4", "max_step": 0.05},
    "blocks": [{"id": "c", "type": "constant", "params": {"value": 5}},
               {"id": "z", "type": "unit_delay", "params": {"period": 0.1, "offset": 0.05, "initial": 3}},
               {"id": "log", "type": "scope"}],
    "connections": [{"from": "c.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}]})");
  const auto& tr = r.recorder.trace("log");
  const auto z = tr.column("z.y");
  ASSERT_EQ(tr.t.size(), 7u);  // 0, 0.05, ..., 0.3
  EXPECT_EQ(tr.t[0], 0.0);
  EXPECT_EQ(z[0], 3.0);  // before the first hit at 0.05
  EXPECT_EQ(z[1], 3.0);  // the first hit: the initial sample
  EXPECT_EQ(z[2], 3.0);  // held
  EXPECT_EQ(z[3], 5.0);  // t = 0.15: u of the hit at 0.05
}

TEST(UnitDelay, RejectsAnOffsetOfAWholePeriod) {
  const std::string message =
      expect_rejected(diagram(R"([
      {"id": "c", "type": "constant"},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.1, "offset": 0.1}},
      {"id": "log", "type": "scope"}])",
                              R"([{"from": "c.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}])"),
                      "param.value", "/blocks/1/params/offset");
  EXPECT_NE(message.find("0.1"), std::string::npos) << message;
}

TEST(UnitDelay, RejectsAnInputWiderThanInitial) {
  expect_rejected(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, 2, 3]}},
      {"id": "z", "type": "unit_delay", "params": {"period": 0.1, "initial": [0, 0]}},
      {"id": "log", "type": "scope"}])",
                          R"([{"from": "c.y", "to": "z.u"}, {"from": "z.y", "to": "log.u1"}])"),
                  "connect.width", "/connections/0");
}

}  // namespace

#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// Hits t = k * 0.1 for t < t_end: ten rows, the last at 0.9, never at t_end.
TEST(Scope, WithPeriodRecordsAtItsHitsBelowTEnd) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "clk.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 10u);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_NEAR(tr.t[k], 0.1 * static_cast<double>(k), 1e-12);
    EXPECT_EQ(tr.rows[k][0], tr.t[k]);
  }
}

// 0.1, 0.35, 0.6, 0.85.
TEST(Scope, OffsetShiftsTheHits) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "log", "type": "scope", "params": {"period": 0.25, "offset": 0.1}}])",
                            R"([{"from": "clk.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 4u);
  const double expected[] = {0.1, 0.35, 0.6, 0.85};
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(tr.t[k], expected[k], 1e-12);
}

// Without a period: every major step, from t = 0 to t_end included, no gap above max_step.
TEST(Scope, WithoutPeriodRecordsEveryMajorStepIncludingTEnd) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "clk.y", "to": "log.u1"}])",
                            R"({"t_end": 1.0, "solver": "rk4", "max_step": 0.1})"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_GE(tr.t.size(), 11u);
  EXPECT_EQ(tr.t.front(), 0.0);
  EXPECT_EQ(tr.t.back(), 1.0);
  for (std::size_t k = 1; k < tr.t.size(); ++k) EXPECT_LE(tr.t[k] - tr.t[k - 1], 0.1 + 1e-12);
}

TEST(Scope, ColumnsDefaultToTheSources) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 1}},
      {"id": "b", "type": "constant", "params": {"value": [2, 3]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "a.y", "to": "log.u1"}, {"from": "b.y", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  EXPECT_EQ(tr.columns, (std::vector<std::string>{"a.y", "b.y[0]", "b.y[1]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{1.0, 2.0, 3.0}));
}

TEST(Scope, LabelsNameTheColumns) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 1}},
      {"id": "b", "type": "constant", "params": {"value": [2, 3]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5, "labels": ["pos", "vel"]}}])",
                            R"([{"from": "b.y", "to": "log.u2"}, {"from": "a.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  EXPECT_EQ(tr.columns, (std::vector<std::string>{"pos", "vel[0]", "vel[1]"}));
  EXPECT_EQ(tr.column("vel[1]")[0], 3.0);
}

// "to": "log" names no port: it reaches the only input of a one-input scope, and the column
// is still named after the source.
TEST(Scope, ConnectionWithoutPortReachesU1) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 4}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "a.y", "to": "log"}])"));
  const auto& tr = r.recorder.trace("log");
  EXPECT_EQ(tr.columns, (std::vector<std::string>{"a.y"}));
  EXPECT_EQ(tr.rows[0][0], 4.0);
}

TEST(Scope, RejectsLabelsOfTheWrongCount) {
  const std::string message = expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"labels": ["x", "y"]}}])",
                                                      R"([{"from": "a.y", "to": "log.u1"}])"),
                                              "param.value", "/blocks/1/params/labels");
  EXPECT_NE(message.find('1'), std::string::npos) << message;
  EXPECT_NE(message.find('2'), std::string::npos) << message;
}

TEST(Scope, RejectsAnOffsetOfAWholePeriod) {
  expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"period": 0.5, "offset": 0.5}}])",
                          R"([{"from": "a.y", "to": "log.u1"}])"),
                  "param.value", "/blocks/1/params/offset");
}

}  // namespace

#include <gtest/gtest.h>

#include <cmath>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::rejection;
using blockflow::testing::run_json;

// constant `value` -> state_space `params` -> scope every 0.1 s.
std::string drive(const char* value, const std::string& params) {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(value) + R"(}},
      {"id": "ss", "type": "state_space", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                 R"([{"from": "c.y", "to": "ss.u"}, {"from": "ss.y", "to": "log.u1"}])");
}

// x' = -x + u, u = 1, x(0) = 0: y = 1 - exp(-t). rk4's local error for x' = -x is |h|^5/120:
// 8e-13 per 0.01 s step, under 1e-10 over 1 s.
TEST(StateSpace, FirstOrderLagMatchesExponential) {
  auto r = run_json(drive("1", R"({"A": -1, "B": 1, "C": 1})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("ss.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k)
    EXPECT_NEAR(y[k], 1.0 - std::exp(-tr.t[k]), 1e-9) << "t = " << tr.t[k];
}

// Double integrator: position p = 0.5 - t + t^2/2 from p(0) = 0.5, v(0) = -1, u = 1. A
// polynomial of degree 2: rk4 reproduces it to rounding.
TEST(StateSpace, DoubleIntegratorIsExact) {
  auto r = run_json(
      drive("1", R"({"A": [[0, 1], [0, 0]], "B": [[0], [1]], "C": [[1, 0]], "initial": [0.5, -1]})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("ss.y");
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = tr.t[k];
    EXPECT_NEAR(y[k], 0.5 - t + 0.5 * t * t, 1e-12) << "t = " << t;
  }
}

// C = 0: y = D u = 2 * 3 at every step, whatever the state does.
TEST(StateSpace, DFeedsTheInputThrough) {
  auto r = run_json(drive("3", R"({"A": -1, "B": 1, "C": 0, "D": 2})"));
  for (double y : r.recorder.trace("log").column("ss.y")) EXPECT_EQ(y, 6.0);
}

// Two decoupled lags x1' = -x1 + u1, x2' = -2 x2 + u2 with y1 = x1 + u2, y2 = x2; u = [1, 2]:
// y1 = 1 - exp(-t) + 2, y2 = 1 - exp(-2t). Checks the orientation of B, C and D. rk4 error for
// rate 2 is (0.02)^5/120 per step, ~3e-9 over 1 s.
TEST(StateSpace, MultiInputMultiOutput) {
  auto r = run_json(drive("[1, 2]", R"({"A": [[-1, 0], [0, -2]], "B": [[1, 0], [0, 1]], "C": [[1, 0], [0, 1]],
                                        "D": [[0, 1], [0, 0]]})"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"ss.y[0]", "ss.y[1]"}));
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    EXPECT_NEAR(tr.rows[k][0], 3.0 - std::exp(-t), 1e-8) << "t = " << t;
    EXPECT_NEAR(tr.rows[k][1], 1.0 - std::exp(-2.0 * t), 1e-8) << "t = " << t;
  }
}

// y = x, u = -y, x(0) = 1: exp(-t). Without D the block does not feed u to y, so the loop is
// not algebraic.
std::string loop(const std::string& params) {
  return diagram(
      R"([
      {"id": "ss", "type": "state_space", "params": )" +
          params + R"(},
      {"id": "k", "type": "gain", "params": {"k": -1}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
      R"([{"from": "ss.y", "to": "k.u"}, {"from": "k.y", "to": "ss.u"}, {"from": "ss.y", "to": "log.u1"}])");
}

TEST(StateSpace, StrictlyProperSystemClosesALoop) {
  auto r = run_json(loop(R"({"A": 0, "B": 1, "C": 1, "initial": 1})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("ss.y");
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], std::exp(-tr.t[k]), 1e-9) << "t = " << tr.t[k];
}

TEST(StateSpace, NonzeroDMakesTheLoopAlgebraic) {
  const auto diags = rejection(loop(R"({"A": 0, "B": 1, "C": 1, "D": 0.5, "initial": 1})"));
  ASSERT_FALSE(diags.empty());
  EXPECT_EQ(diags[0].id, "algebraic_loop") << diags[0].format();
}

TEST(StateSpace, RejectsANonSquareA) {
  const std::string message =
      expect_rejected(drive("1", R"({"A": [[1, 2]], "B": 1, "C": 1})"), "param.value", "/blocks/1/params/A");
  EXPECT_NE(message.find("1x2"), std::string::npos) << message;
}

TEST(StateSpace, RejectsBWithTheWrongRows) {
  const std::string message =
      expect_rejected(drive("1", R"({"A": [[0, 1], [0, 0]], "B": [0, 1], "C": [[1, 0]]})"), "param.value",
                      "/blocks/1/params/B");
  EXPECT_NE(message.find("1x2"), std::string::npos) << message;  // B as given, one row
  EXPECT_NE(message.find("2x2"), std::string::npos) << message;  // A
}

TEST(StateSpace, RejectsCWithTheWrongColumns) {
  const std::string message =
      expect_rejected(drive("1", R"({"A": [[0, 1], [0, 0]], "B": [[0], [1]], "C": [1, 0, 0]})"),
                      "param.value", "/blocks/1/params/C");
  EXPECT_NE(message.find("1x3"), std::string::npos) << message;
}

TEST(StateSpace, RejectsDOfTheWrongShape) {
  const std::string message = expect_rejected(drive("1", R"({"A": -1, "B": 1, "C": 1, "D": [1, 1]})"),
                                              "param.value", "/blocks/1/params/D");
  EXPECT_NE(message.find("1x1"), std::string::npos) << message;  // expected p x m
  EXPECT_NE(message.find("1x2"), std::string::npos) << message;  // given
}

TEST(StateSpace, RejectsInitialOfTheWrongLength) {
  const std::string message = expect_rejected(
      drive("1", R"({"A": [[0, 1], [0, 0]], "B": [[0], [1]], "C": [[1, 0]], "initial": [1, 2, 3]})"),
      "param.value", "/blocks/1/params/initial");
  EXPECT_NE(message.find("length 3"), std::string::npos) << message;
}

}  // namespace

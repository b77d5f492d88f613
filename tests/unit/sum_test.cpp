#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// Three constants a, b, c into one block's u1..u3, recorded by a scope.
std::string three_inputs(const std::string& block, const char* a, const char* b, const char* c) {
  return diagram(
      R"([
      {"id": "a", "type": "constant", "params": {"value": )" +
          std::string(a) + R"(}},
      {"id": "b", "type": "constant", "params": {"value": )" +
          std::string(b) + R"(}},
      {"id": "c", "type": "constant", "params": {"value": )" +
          std::string(c) + R"(}},
      )" + block +
          R"(,
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
      R"([{"from": "a.y", "to": "s.u1"}, {"from": "b.y", "to": "s.u2"}, {"from": "c.y", "to": "s.u3"},
                     {"from": "s.y", "to": "log.u1"}])");
}

TEST(Sum, AppliesOneSignPerInput) {
  auto r = run_json(three_inputs(R"({"id": "s", "type": "sum", "params": {"signs": "+-+"}})", "1", "2", "4"));
  EXPECT_EQ(r.recorder.trace("log").column("s.y")[0], 3.0);  // 1 - 2 + 4
}

TEST(Sum, WithoutSignsAddsEveryConnectedInput) {
  auto r = run_json(three_inputs(R"({"id": "s", "type": "sum"})", "1", "2", "4"));
  EXPECT_EQ(r.recorder.trace("log").column("s.y")[0], 7.0);
}

TEST(Sum, OneInputPassesThrough) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": -2.5}},
      {"id": "s", "type": "sum"},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "a.y", "to": "s.u1"}, {"from": "s.y", "to": "log.u1"}])"));
  EXPECT_EQ(r.recorder.trace("log").column("s.y")[0], -2.5);
}

// One input of width 3: its elements added (Simulink's and Xcos's collapse), the sign applied.
TEST(Sum, OneVectorInputIsCollapsedToItsSum) {
  for (const auto& [signs, expected] : {std::pair<std::string, double>{"", 10.5}, {R"(, "params": {"signs": "-"})", -10.5}}) {
    auto r = run_json(diagram(R"([
        {"id": "a", "type": "constant", "params": {"value": [1, 2, 7.5]}},
        {"id": "s", "type": "sum")" + signs + R"(},
        {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                              R"([{"from": "a.y", "to": "s.u1"}, {"from": "s.y", "to": "log.u1"}])"));
    const auto& tr = r.recorder.trace("log");
    ASSERT_EQ(tr.columns, (std::vector<std::string>{"s.y"})) << signs;
    EXPECT_EQ(tr.rows[0], (std::vector<double>{expected})) << signs;  // 1 + 2 + 7.5, and its negation
  }
}

TEST(Sum, ExpandsWidthOneInputs) {
  auto r = run_json(
      three_inputs(R"({"id": "s", "type": "sum", "params": {"signs": "-+-"}})", "10", "[1, 2, 3]", "0.5"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"s.y[0]", "s.y[1]", "s.y[2]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{-9.5, -8.5, -7.5}));  // -10 + [1 2 3] - 0.5
}

TEST(Sum, AddsVectorsElementwise) {
  auto r = run_json(three_inputs(R"({"id": "s", "type": "sum", "params": {"signs": "++-"}})", "[1, 2]",
                                 "[10, 20]", "[0.5, 0.25]"));
  EXPECT_EQ(r.recorder.trace("log").rows[0], (std::vector<double>{10.5, 21.75}));
}

TEST(Sum, RejectsSignsOtherThanPlusAndMinus) {
  const std::string message = expect_rejected(
      three_inputs(R"({"id": "s", "type": "sum", "params": {"signs": "+*-"}})", "1", "2", "3"), "param.value",
      "/blocks/3/params/signs");
  EXPECT_NE(message.find('*'), std::string::npos) << message;
}

TEST(Sum, RejectsEmptySigns) {
  expect_rejected(three_inputs(R"({"id": "s", "type": "sum", "params": {"signs": ""}})", "1", "2", "3"),
                  "param.value", "/blocks/3/params/signs");
}

TEST(Sum, RejectsUnequalVectorWidths) {
  const std::string message =
      expect_rejected(three_inputs(R"({"id": "s", "type": "sum"})", "[1, 2]", "[1, 2, 3]", "1"),
                      "connect.width", "/blocks/3");
  EXPECT_NE(message.find("width 2"), std::string::npos) << message;
  EXPECT_NE(message.find("width 3"), std::string::npos) << message;
}

}  // namespace

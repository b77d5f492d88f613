#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "blockflow/errors.h"
#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// Constants a and b into p.u1 and p.u2, recorded by a scope.
std::string two_inputs(const std::string& params, const char* a, const char* b) {
  return diagram(
      R"([
      {"id": "a", "type": "constant", "params": {"value": )" +
          std::string(a) + R"(}},
      {"id": "b", "type": "constant", "params": {"value": )" +
          std::string(b) + R"(}},
      {"id": "p", "type": "product", "params": )" +
          params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
      R"([{"from": "a.y", "to": "p.u1"}, {"from": "b.y", "to": "p.u2"}, {"from": "p.y", "to": "log.u1"}])");
}

TEST(Product, MultipliesAndDivides) {
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "*/"})", "6", "4")).recorder.trace("log").column("p.y")[0], 1.5);
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "**"})", "6", "4")).recorder.trace("log").column("p.y")[0], 24.0);
}

TEST(Product, LeadingDivideIsTheReciprocal) {
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "/*"})", "4", "2")).recorder.trace("log").column("p.y")[0], 0.5);
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "//"})", "4", "2")).recorder.trace("log").column("p.y")[0], 0.125);
}

TEST(Product, WithoutOpsMultipliesEveryConnectedInput) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 2}},
      {"id": "b", "type": "constant", "params": {"value": 3}},
      {"id": "c", "type": "constant", "params": {"value": 4}},
      {"id": "p", "type": "product"},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "a.y", "to": "p.u1"}, {"from": "b.y", "to": "p.u2"},
                                {"from": "c.y", "to": "p.u3"}, {"from": "p.y", "to": "log.u1"}])"));
  EXPECT_EQ(r.recorder.trace("log").column("p.y")[0], 24.0);
}

TEST(Product, IsElementwiseOnVectors) {
  auto r = run_json(two_inputs(R"({})", "[1, 2, 3]", "[4, 5, 6]"));
  EXPECT_EQ(r.recorder.trace("log").rows[0], (std::vector<double>{4.0, 10.0, 18.0}));
}

// One input of width 3: its elements multiplied, or divided in turn into 1 (Simulink's collapse).
TEST(Product, OneVectorInputIsCollapsed) {
  for (const auto& [ops, expected] : {std::pair<std::string, double>{"*", 24.0}, {"/", 1.0 / 24.0}}) {
    auto r = run_json(diagram(R"([
        {"id": "a", "type": "constant", "params": {"value": [2, 4, 3]}},
        {"id": "p", "type": "product", "params": {"ops": ")" + ops + R"("}},
        {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                              R"([{"from": "a.y", "to": "p.u1"}, {"from": "p.y", "to": "log.u1"}])"));
    const auto& tr = r.recorder.trace("log");
    ASSERT_EQ(tr.columns, (std::vector<std::string>{"p.y"})) << ops;
    // 2 * 4 * 3; ((1 / 2) / 4) / 3: 0.5 and 0.125 exact, then 0.125 / 3 rounded once, as 1.0 / 24.0 is
    EXPECT_EQ(tr.rows[0][0], expected) << ops;
  }
}

TEST(Product, ExpandsWidthOneInputs) {
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "*/"})", "[2, 4, 8]", "2")).recorder.trace("log").rows[0],
            (std::vector<double>{1.0, 2.0, 4.0}));
  EXPECT_EQ(run_json(two_inputs(R"({"ops": "*/"})", "8", "[1, 2, 4]")).recorder.trace("log").rows[0],
            (std::vector<double>{8.0, 4.0, 2.0}));
}

TEST(Product, DivisionByZeroStopsTheRun) {
  try {
    run_json(two_inputs(R"({"ops": "*/"})", "1", "0"));
    ADD_FAILURE() << "the run should stop on an infinite output";
  } catch (const blockflow::RunError& e) {
    EXPECT_EQ(e.id(), "run.nonfinite");
  }
}

TEST(Product, RejectsOpsOtherThanTimesAndDivide) {
  const std::string message =
      expect_rejected(two_inputs(R"({"ops": "*+"})", "1", "2"), "param.value", "/blocks/2/params/ops");
  EXPECT_NE(message.find('+'), std::string::npos) << message;
}

}  // namespace

#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

TEST(Constant, OutputsItsVectorAtEveryRecord) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1.5, -2]}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "c.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"c.y[0]", "c.y[1]"}));
  ASSERT_EQ(tr.t.size(), 10u);  // hits t = 0, 0.1, ..., 0.9 below t_end = 1
  for (const auto& row : tr.rows) {
    EXPECT_EQ(row[0], 1.5);
    EXPECT_EQ(row[1], -2.0);
  }
}

TEST(Constant, DefaultIsTheScalarOne) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"c.y"}));
  ASSERT_EQ(tr.t.size(), 2u);
  EXPECT_EQ(tr.rows[0][0], 1.0);
  EXPECT_EQ(tr.rows[1][0], 1.0);
}

TEST(Constant, EmptyValueIsRejected) {
  expect_rejected(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": []}},
      {"id": "log", "type": "scope"}])",
                          R"([{"from": "c.y", "to": "log.u1"}])"),
                  "param.type", "/blocks/0/params/value");
}

}  // namespace

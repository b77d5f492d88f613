#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

TEST(Gain, ScalarScalesEveryElement) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, -2, 0.5]}},
      {"id": "g", "type": "gain", "params": {"k": 3}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"g.y[0]", "g.y[1]", "g.y[2]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{3.0, -6.0, 1.5}));
}

TEST(Gain, DefaultIsIdentity) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": 7.25}},
      {"id": "g", "type": "gain"},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "log.u1"}])"));
  EXPECT_EQ(r.recorder.trace("log").column("g.y")[0], 7.25);
}

// [[1 2] [3 4] [5 6]] [1 10]' = [21 43 65]'
TEST(Gain, MatrixMapsUToKTimesU) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, 10]}},
      {"id": "g", "type": "gain", "params": {"k": [[1, 2], [3, 4], [5, 6]]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns.size(), 3u);
  EXPECT_EQ(tr.rows[0], (std::vector<double>{21.0, 43.0, 65.0}));
}

// A flat array is one row, as MATLAB's [1 2 3]: a 1x3 K takes width 3 to width 1.
TEST(Gain, RowMatrixSumsWeightedElements) {
  auto r = run_json(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, 1, 2]}},
      {"id": "g", "type": "gain", "params": {"k": [1, 2, 3]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "log.u1"}])"));
  EXPECT_EQ(r.recorder.trace("log").column("g.y")[0], 9.0);  // 1 + 2 + 6
}

TEST(Gain, MatrixRejectsAnInputOfTheWrongWidth) {
  const std::string message =
      expect_rejected(diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, 2, 3]}},
      {"id": "g", "type": "gain", "params": {"k": [[1, 2], [3, 4]]}},
      {"id": "log", "type": "scope"}])",
                              R"([{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "log.u1"}])"),
                      "connect.width", "/connections/0");
  EXPECT_NE(message.find('3'), std::string::npos) << message;
  EXPECT_NE(message.find('2'), std::string::npos) << message;
}

}  // namespace

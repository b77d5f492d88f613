#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// constant `value` -> demux `params` -> scope, with the demux's outputs y1..yn on u1..un.
std::string split(const char* value, const std::string& params, int outputs) {
  std::string connections = R"([{"from": "c.y", "to": "d.u"})";
  for (int i = 1; i <= outputs; ++i)
    connections +=
        R"(, {"from": "d.y)" + std::to_string(i) + R"(", "to": "log.u)" + std::to_string(i) + R"("})";
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(value) + R"(}},
      {"id": "d", "type": "demux", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                 connections + "]");
}

TEST(Demux, DefaultsToTwoEqualHalves) {
  auto r = run_json(split("[1, 2, 3, 4]", "{}", 2));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"d.y1[0]", "d.y1[1]", "d.y2[0]", "d.y2[1]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
}

TEST(Demux, SplitsIntoOutputsEqualPieces) {
  auto r = run_json(split("[1, 2, 3, 4, 5, 6]", R"({"outputs": 3})", 3));
  const auto& tr = r.recorder.trace("log");
  EXPECT_EQ(tr.column("d.y1[1]")[0], 2.0);
  EXPECT_EQ(tr.column("d.y2[0]")[0], 3.0);
  EXPECT_EQ(tr.column("d.y3[1]")[0], 6.0);
}

TEST(Demux, WidthsGiveEachOutputItsWidth) {
  auto r = run_json(split("[1, 2, 3, 4]", R"({"widths": [1, 3]})", 2));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"d.y1", "d.y2[0]", "d.y2[1]", "d.y2[2]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
}

TEST(Demux, UndoesAMux) {
  auto r = run_json(
      diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": [7, 8]}},
      {"id": "b", "type": "constant", "params": {"value": 9}},
      {"id": "m", "type": "mux"},
      {"id": "d", "type": "demux", "params": {"widths": [2, 1]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5, "labels": ["first", "second"]}}])",
              R"([{"from": "a.y", "to": "m.u1"}, {"from": "b.y", "to": "m.u2"}, {"from": "m.y", "to": "d.u"},
                                {"from": "d.y1", "to": "log.u1"}, {"from": "d.y2", "to": "log.u2"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"first[0]", "first[1]", "second"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{7.0, 8.0, 9.0}));
}

TEST(Demux, RejectsAWidthThatDoesNotSplitEvenly) {
  const std::string message =
      expect_rejected(split("[1, 2, 3, 4, 5]", "{}", 2), "block.invalid", "/blocks/1");
  EXPECT_NE(message.find("width 5"), std::string::npos) << message;
  EXPECT_NE(message.find("multiple of 2"), std::string::npos) << message;
}

TEST(Demux, RejectsAWidthOtherThanTheSumOfWidths) {
  const std::string message =
      expect_rejected(split("[1, 2, 3, 4, 5]", R"({"widths": [1, 3]})", 2), "block.invalid", "/blocks/1");
  EXPECT_NE(message.find("width 5"), std::string::npos) << message;
  EXPECT_NE(message.find("expected 4"), std::string::npos) << message;
}

TEST(Demux, RejectsFractionalWidths) {
  expect_rejected(split("[1, 2, 3]", R"({"widths": [1.5, 1.5]})", 2), "param.value",
                  "/blocks/1/params/widths");
}

TEST(Demux, RejectsOutputsThatDisagreeWithWidths) {
  const std::string message = expect_rejected(split("[1, 2, 3]", R"({"outputs": 3, "widths": [1, 2]})", 2),
                                              "param.value", "/blocks/1/params/outputs");
  EXPECT_NE(message.find("expected 2"), std::string::npos) << message;
}

}  // namespace

#include <gtest/gtest.h>

#include "sinks/scope.h"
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

// "from": "b" (the block alone) means its only output: the column is still "b.y".
TEST(Scope, ColumnsAreNamedBlockDotPortWhenTheConnectionNamesOnlyTheBlock) {
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 1}},
      {"id": "b", "type": "constant", "params": {"value": [2, 3]}},
      {"id": "log", "type": "scope", "params": {"period": 0.5, "plots": [{"file": "p.png", "signals": ["b.y[1]"]}]}}])",
                            R"([{"from": "a", "to": "log.u1"}, {"from": "b", "to": "log.u2"}])"));
  EXPECT_EQ(r.recorder.trace("log").columns, (std::vector<std::string>{"a.y", "b.y[0]", "b.y[1]"}));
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

TEST(Scope, AnEmptyLabelIsCalledEmpty) {
  const std::string message = expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"labels": [""]}}])",
                                                      R"([{"from": "a.y", "to": "log.u1"}])"),
                                              "param.value", "/blocks/1/params/labels");
  EXPECT_NE(message.find("expected a non-empty column name, got label 1 \"\""), std::string::npos) << message;
}

TEST(Scope, RejectsAnOffsetOfAWholePeriod) {
  expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"period": 0.5, "offset": 0.5}}])",
                          R"([{"from": "a.y", "to": "log.u1"}])"),
                  "param.value", "/blocks/1/params/offset");
}

// An offset without a period would be ignored (the scope records every major step): refused.
TEST(Scope, RejectsAnOffsetWithoutAPeriod) {
  const std::string message = expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "log", "type": "scope", "params": {"offset": 0.1}}])",
                                                      R"([{"from": "a.y", "to": "log.u1"}])"),
                                              "param.value", "/blocks/1/params/offset");
  EXPECT_NE(message.find("an offset needs a period"), std::string::npos) << message;
}

// --- plots: checked when the diagram is built, each problem at the element that has it ---

// A scope fed a width-2 constant (columns c.y[0], c.y[1]) with the given "plots" value.
std::string with_plots(const std::string& plots) {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": [1, 2]}},
      {"id": "log", "type": "scope", "params": {"plots": )" + plots + R"(}}])",
                 R"([{"from": "c.y", "to": "log.u1"}])");
}

const blockflow::blocks::Scope& scope_of(const blockflow::Diagram& d) {
  return dynamic_cast<const blockflow::blocks::Scope&>(d.block(d.find_block("log")));
}

TEST(Scope, PlotsTakeTheirDefaultsAndAllColumns) {
  auto d = blockflow::testing::build_json(with_plots(R"J([{"file": "a.png"},
      {"file": "zoom/b.svg", "title": "B", "from": 0.25, "to": 0.5, "signals": ["c.y[1]"], "ylabel": "angle (rad)",
       "xlabel": "t (s)"}])J"));
  const auto& plots = scope_of(*d).plots();
  ASSERT_EQ(plots.size(), 2u);
  EXPECT_EQ(plots[0].file, "a.png");
  EXPECT_EQ(plots[0].title, "log");
  EXPECT_EQ(plots[0].xlabel, "time (s)");
  EXPECT_EQ(plots[0].ylabel, "value");
  EXPECT_FALSE(plots[0].from.has_value());
  EXPECT_FALSE(plots[0].to.has_value());
  EXPECT_EQ(plots[0].signals, (std::vector<std::string>{"c.y[0]", "c.y[1]"}));
  EXPECT_FALSE(plots[0].svg());
  EXPECT_EQ(plots[0].script(), "a.gp");
  EXPECT_EQ(plots[1].title, "B");
  EXPECT_EQ(*plots[1].from, 0.25);
  EXPECT_EQ(*plots[1].to, 0.5);
  EXPECT_EQ(plots[1].signals, (std::vector<std::string>{"c.y[1]"}));
  EXPECT_EQ(plots[1].ylabel, "angle (rad)");
  EXPECT_EQ(plots[1].xlabel, "t (s)");
  EXPECT_TRUE(plots[1].svg());
  EXPECT_EQ(plots[1].script(), "zoom/b.gp");
}

TEST(Scope, PlotsWithoutTheParameterAreNone) {
  auto d = blockflow::testing::build_json(diagram(R"([
      {"id": "c", "type": "constant"}, {"id": "log", "type": "scope"}])",
                                                  R"([{"from": "c.y", "to": "log.u1"}])"));
  EXPECT_TRUE(scope_of(*d).plots().empty());
}

struct BadPlot {
  const char* plots;
  const char* id;
  const char* pointer;  // under /blocks/1/params/
  const char* says;     // part of the message
};

TEST(Scope, RejectsBadPlotsAtTheElementWithTheProblem) {
  const BadPlot cases[] = {
      {R"({"file": "a.png"})", "param.type", "plots", "expected an array of plot objects"},
      {R"(["a.png"])", "param.type", "plots/0", "expected a plot object"},
      {R"([{"title": "t"}])", "param.missing", "plots/0/file", "needs 'file'"},
      {R"([{"file": 3}])", "param.type", "plots/0/file", "got number 3"},
      {R"([{"file": "a.jpg"}])", "param.value", "plots/0/file", "ending in .png or .svg"},
      {R"([{"file": "a.PNG"}])", "param.value", "plots/0/file", "(lower case)"},
      {R"([{"file": ".svg"}])", "param.value", "plots/0/file", "ending in .png or .svg"},
      {R"([{"file": "../a.png"}])", "param.value", "plots/0/file", "inside the output folder"},
      {R"([{"file": "x/../../a.png"}])", "param.value", "plots/0/file", "without '.' or '..'"},
      {R"([{"file": "./a.png"}])", "param.value", "plots/0/file", "without '.' or '..'"},
      {R"([{"file": "/tmp/a.png"}])", "param.value", "plots/0/file", "absolute path"},
      {R"([{"file": "x//a.png"}])", "param.value", "plots/0/file", "empty folder name"},
      {R"([{"file": "x\\a.png"}])", "param.value", "plots/0/file", "backslash"},
      {R"([{"file": "a\tb.png"}])", "param.value", "plots/0/file", "control characters"},
      {R"([{"file": "a.png", "colour": "red"}])", "param.unknown", "plots/0/colour",
       "no key 'colour'; its keys are file, title, from, to, signals, xlabel, ylabel"},
      {R"([{"file": "a.png", "a/b~": 1}])", "param.unknown", "plots/0/a~1b~0", "no key 'a/b~'"},
      {R"([{"file": "a.png"}, {"file": "b.png", "from": "0"}])", "param.type", "plots/1/from",
       "expected a time in seconds (a number), got string \"0\""},
      {R"([{"file": "a.png", "to": null}])", "param.type", "plots/0/to", "got null"},
      {R"([{"file": "a.png", "from": 0.5, "to": 0.5}])", "param.value", "plots/0/to", "expected to > from (0.5 s), got 0.5 s"},
      {R"([{"file": "a.png", "title": 1}])", "param.type", "plots/0/title", "a title (a string)"},
      {R"([{"file": "a.png", "title": "a\nb"}])", "param.value", "plots/0/title", "without control characters"},
      {R"([{"file": "a.png", "ylabel": ["V"]}])", "param.type", "plots/0/ylabel", "an axis label (a string)"},
      {R"([{"file": "a.png", "xlabel": "t\r"}])", "param.value", "plots/0/xlabel", "without control characters"},
      {R"([{"file": "a.png", "signals": "c.y[0]"}])", "param.type", "plots/0/signals", "an array of column names"},
      {R"([{"file": "a.png", "signals": []}])", "param.value", "plots/0/signals", "at least one"},
      {R"([{"file": "a.png", "signals": ["c.y[0]", 1]}])", "param.type", "plots/0/signals/1", "a column name"},
      {R"([{"file": "a.png", "signals": ["c.y[0]", "c.y[0]"]}])", "param.value", "plots/0/signals/1", "twice"},
      {R"([{"file": "a.png"}, {"file": "b.png", "signals": ["c.y[1]", "c.y"]}])", "param.value", "plots/1/signals/1",
       "expected a column of this scope (c.y[0], c.y[1]), got 'c.y'"},
      {R"([{"file": "a.png"}, {"file": "a.png"}])", "param.value", "plots/1/file", "also written by plot 0"},
      {R"([{"file": "p/a.png"}, {"file": "p/a.svg"}])", "param.value", "plots/1/file", "share its gnuplot script 'p/a.gp'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.plots);
    const std::string message = expect_rejected(with_plots(c.plots), c.id, std::string("/blocks/1/params/") + c.pointer);
    EXPECT_NE(message.find("block 'log' (scope)"), std::string::npos) << message;
    EXPECT_NE(message.find(c.says), std::string::npos) << message;
  }
}

TEST(Scope, RejectsMoreThanAHundredPlots) {
  std::string plots = "[";
  for (int i = 0; i <= blockflow::blocks::kMaxPlotsPerScope; ++i) plots += (i ? "," : "") + std::string("{\"file\": \"p") + std::to_string(i) + ".png\"}";
  const std::string message = expect_rejected(with_plots(plots + "]"), "param.value", "/blocks/1/params/plots");
  EXPECT_NE(message.find("at most 100 plots, got 101"), std::string::npos) << message;
}

}  // namespace

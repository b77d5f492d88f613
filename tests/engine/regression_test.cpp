// Regression testing: golden traces, tolerances, failure reports, `blockflow test`.
#include "blockflow/regression.h"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

Table table(std::vector<double> t, std::vector<double> y) {
  Table x;
  x.columns = {"y"};
  x.t = std::move(t);
  for (double v : y) x.rows.push_back({v});
  return x;
}

TEST(Regression, ReportsFirstAndLargestErrorOfTheSignal) {
  TestConfig c;
  c.tolerance = {1e-6, 0, 0};
  auto r = compare_tables("log", table({0, 1, 2, 3}, {0, 1, 2, 3}), table({0, 1, 2, 3}, {0, 1.00001, 2, 2.5}), c);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.signals.size(), 1u);
  const auto& s = r.signals[0];
  EXPECT_EQ(s.signal, "log.y");
  EXPECT_EQ(s.failures, 2);
  EXPECT_EQ(s.first_t, 1.0);
  EXPECT_EQ(s.first_actual, 1.00001);
  EXPECT_EQ(s.worst_t, 3.0);
  EXPECT_DOUBLE_EQ(s.worst_error, 0.5);
  EXPECT_EQ(describe(s),
            "log.y: 2 of 4 samples outside |actual - expected| <= 1e-06 + 0 |expected|; first at t = 1 (expected 1, "
            "actual 1.00001); largest error 0.5 at t = 3 (expected 3, actual 2.5)");
}

TEST(Regression, RelativeToleranceScalesWithTheExpectedValue) {
  TestConfig c;
  c.tolerance = {0, 1e-3, 0};
  EXPECT_TRUE(compare_tables("s", table({0, 1}, {1000, 1}), table({0, 1}, {1000.9, 1.0009}), c).ok());
  EXPECT_FALSE(compare_tables("s", table({0, 1}, {1000, 1}), table({0, 1}, {1001.1, 1}), c).ok());
}

TEST(Regression, TimeToleranceAcceptsAnEventShiftedByOneSample) {
  // A step expected at t = 2 arrives at t = 3.
  const auto expected = table({0, 1, 2, 3, 4}, {0, 0, 1, 1, 1});
  const auto actual = table({0, 1, 2, 3, 4}, {0, 0, 0, 1, 1});
  TestConfig c;
  c.tolerance = {1e-9, 0, 0};
  EXPECT_FALSE(compare_tables("s", expected, actual, c).ok());
  c.tolerance.time_tol = 1.0;
  EXPECT_TRUE(compare_tables("s", expected, actual, c).ok());
  c.tolerance.time_tol = 0.5;
  EXPECT_FALSE(compare_tables("s", expected, actual, c).ok());
}

// The sample times of a 0.01 s scope are k * 0.01 in doubles, so one period apart can be more
// than 0.01 (1.01 - 1.0 = 0.010000000000000009): time_tol = one period must still reach it.
TEST(Regression, TimeToleranceOfOnePeriodReachesTheNextSampleDespiteRounding) {
  const auto expected = table({0.99, 1.0, 1.01, 1.02}, {0, 1, 1, 1});
  const auto actual = table({0.99, 1.0, 1.01, 1.02}, {0, 0, 1, 1});
  ASSERT_GT(1.01 - 1.0, 0.01);
  TestConfig c;
  c.tolerance = {1e-9, 0, 0.01};
  EXPECT_TRUE(compare_tables("s", expected, actual, c).ok());
  c.tolerance.time_tol = 0.0099;
  EXPECT_FALSE(compare_tables("s", expected, actual, c).ok());
}

TEST(Regression, PerSignalToleranceOverridesTheDiagramsOwn) {
  TestConfig c;
  c.tolerance = {1e-9, 0, 0};
  c.signals["s.y"] = {0.1, 0, 0};
  EXPECT_TRUE(compare_tables("s", table({0}, {1}), table({0}, {1.05}), c).ok());
}

TEST(Regression, StructuralDifferencesAreNamed) {
  TestConfig c;
  auto r = compare_tables("s", table({0, 1, 2}, {0, 0, 0}), table({0, 1}, {0, 0}), c);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0], "expected 3 rows, got 2 (the first 2 are compared)");
  auto shifted = compare_tables("s", table({0, 1}, {0, 0}), table({0, 1.5}, {0, 0}), c);
  ASSERT_EQ(shifted.problems.size(), 1u);
  EXPECT_NE(shifted.problems[0].find("the time of row 2 differs: expected t = 1, got 1.5"), std::string::npos);
  Table other = table({0}, {0});
  other.columns = {"z"};
  auto cols = compare_tables("s", table({0}, {0}), other, c);
  EXPECT_EQ(cols.problems[0], "columns differ: expected [y], got [z]");
  // A golden's header of 25 columns, one of them an escape sequence 50 characters long: the
  // first 20 names, each printable and cut at 40 characters, then the count.
  Table wide = table({0}, {0});
  wide.columns.clear();
  for (int i = 0; i < 25; ++i) wide.columns.push_back("c" + std::to_string(i));
  wide.columns[1] = "\x1b[2J" + std::string(46, 'x');
  auto many = compare_tables("s", wide, other, c);
  EXPECT_EQ(many.problems[0], "columns differ: expected [c0, \\x1b[2J" + std::string(36, 'x') + "..., c2, c3, c4, c5, c6, c7, "
                              "c8, c9, c10, c11, c12, c13, c14, c15, c16, c17, c18, c19, ... (25 columns)], got [z]");
}

// Goldens of every row compared with a run that keeps every 3rd ("every": 3): one line that
// says so, and the samples compared are those of the same time (rows 0, 3, 6, 9 of the goldens).
TEST(Regression, GoldensThinnedDifferentlyAreNamedAndOnlyRowsOfTheSameTimeCompared) {
  TestConfig c;
  c.every = 3;
  const auto goldens = table({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 10, 20, 30, 40, 50, 60, 70, 80, 90});
  auto r = compare_tables("s", goldens, table({0, 3, 6, 9}, {0, 30, 60, 90}), c);
  EXPECT_EQ(r.thinned, 3);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0],
            "the goldens are thinned differently: this run keeps every 3rd of their 10 rows (4 rows), as if they were "
            "recorded with \"every\": 1 (now 3) or a 3 times shorter scope period or solver step; the 4 rows at the same "
            "times are compared");
  ASSERT_EQ(r.signals.size(), 1u);
  EXPECT_EQ(r.signals[0].samples, 4);
  EXPECT_TRUE(r.signals[0].ok());
  // A value that changed too is still found, at its own time.
  r = compare_tables("s", goldens, table({0, 3, 6, 9}, {0, 30, 61, 90}), c);
  ASSERT_EQ(r.signals.size(), 1u);
  EXPECT_EQ(r.signals[0].failures, 1);
  EXPECT_EQ(r.signals[0].first_t, 6.0);
  EXPECT_EQ(r.signals[0].first_expected, 60.0);
  EXPECT_EQ(r.signals[0].first_actual, 61.0);
  // The other way round: goldens kept at every 2nd row ("every": 2), a run of every row.
  c.every = 1;
  r = compare_tables("s", table({0, 2, 4}, {0, 20, 40}), table({0, 1, 2, 3, 4}, {0, 10, 20, 30, 40}), c);
  EXPECT_EQ(r.thinned, 2);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0],
            "the goldens are thinned differently: they keep every 2nd of this run's 5 rows (3 rows), as if they were "
            "recorded with \"every\": 2 (now 1) or a 2 times longer scope period or solver step; the 3 rows at the same "
            "times are compared");
  EXPECT_TRUE(r.signals[0].ok());
  // Not a thinning: a run cut short (the same times, fewer of them) is a row count.
  r = compare_tables("s", table({0, 1, 2, 3}, {0, 1, 2, 3}), table({0, 1}, {0, 1}), c);
  EXPECT_EQ(r.thinned, 0);
  // Every 2nd row but not ending where "every": 2 would (5 rows keep 3): not a thinning either.
  r = compare_tables("s", table({0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}), table({0, 2}, {0, 2}), c);
  EXPECT_EQ(r.thinned, 0);
}

// Rows whose times differ are not compared sample by sample: an offset that shifted the rows
// from row 3 on is one structural line, not wrong values at the shifted rows.
TEST(Regression, RowsAtOtherTimesAreNotComparedSampleBySample) {
  TestConfig c;
  auto r = compare_tables("s", table({0, 1, 2, 3}, {0, 0, 1, 1}), table({0, 1, 2.5, 3.5}, {0, 0, 0, 0}), c);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0],
            "the time of row 3 differs: expected t = 2, got 2.5 (a changed period, offset or t_end?); the rows from it on "
            "are not compared");
  ASSERT_EQ(r.signals.size(), 1u);
  EXPECT_EQ(r.signals[0].samples, 2);
  EXPECT_TRUE(r.signals[0].ok());
  // and the row count says how many were compared
  r = compare_tables("s", table({0, 1, 2, 3}, {0, 0, 1, 1}), table({0, 1, 2.5}, {0, 0, 0}), c);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_EQ(r.problems[0], "expected 4 rows, got 3 (the first 2 are compared)");
}

TEST(Regression, NaNMatchesOnlyNaN) {
  TestConfig c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(compare_tables("s", table({0}, {nan}), table({0}, {nan}), c).ok());
  EXPECT_FALSE(compare_tables("s", table({0}, {nan}), table({0}, {0}), c).ok());
}

TEST(Regression, GoldenCsvRoundTripsExactly) {
  const fs::path p = fs::temp_directory_path() / "blockflow_golden_roundtrip.csv";
  Table t = table({0, 0.1, 1e-300}, {0.1 + 0.2, 1.0 / 3.0, -5e-324});
  write_csv_table(p, t);
  Table back = read_csv_table(p);
  EXPECT_EQ(back.columns, t.columns);
  EXPECT_EQ(back.t, t.t);
  EXPECT_EQ(back.rows, t.rows);  // bit-identical
  fs::remove(p);
}

// Every test.config problem names its line in the file, as every other diagram error does; a
// key with a '/' is escaped in the pointer (~1), and still found.
TEST(Regression, TestConfigProblemsNameTheirLine) {
  const std::string text =
      "{ \"blockflow\": 1,\n"                                 // 1
      "  \"simulation\": { \"t_end\": 1 },\n"                 // 2
      "  \"blocks\": [ { \"id\": \"c\", \"type\": \"constant\" } ],\n"  // 3
      "  \"test\": {\n"                                      // 4
      "    \"atol\": \"x\",\n"                                // 5
      "    \"signals\": { \"a/b\": { \"rtol\": -1 } },\n"       // 6
      "    \"bogus\": 1 },\n"                                  // 7
      "  \"expect\": { \"metrics.e\": {\n"                     // 8
      "    \"min\": \"no\", \"max\": 1 } } }\n";                // 9
  const DiagramSpec spec = parse_diagram(text, "lines.json");
  try {
    read_test_config(spec);
    FAIL() << "the test settings were accepted";
  } catch (const DiagramError& e) {
    std::vector<std::string> got;
    for (const auto& d : e.diagnostics()) got.push_back(d.format());
    EXPECT_EQ(got, (std::vector<std::string>{
                       "error[test.config] /test/atol: expected a number >= 0, got \"x\" (line 5)",
                       "error[test.config] /test/bogus: unknown key \"bogus\"; expected golden, atol, rtol, time_tol, every, "
                       "signals (line 7)",
                       "error[test.config] /test/signals/a~1b/rtol: expected a number >= 0, got -1 (line 6)",
                       "error[test.config] /expect/metrics.e/min: expected a number, got \"no\" (line 9)",
                   }));
  }
}

// Bounds that no value can meet are a mistake in the test, said before anything runs.
TEST(Regression, AMinAboveTheMaxIsRefused) {
  const DiagramSpec spec = parse_diagram(R"({"blockflow": 1, "simulation": {"t_end": 1},
      "blocks": [{"id": "c", "type": "constant"}],
      "expect": {"metrics.e": {"min": 3, "max": 2}, "metrics.f": {"min": 2, "max": 2}}})",
                                         "bounds.json");
  try {
    read_test_config(spec);
    FAIL() << "min 3 > max 2 was accepted";
  } catch (const DiagramError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();  // min = max is allowed
    EXPECT_EQ(e.diagnostics()[0].format(),
              "error[test.config] /expect/metrics.e: min 3.0 is above max 2.0; expected min <= max (line 3)");
  }
}

// ---- the command, on a copy of the first-order lag example ----

class RegressionCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("blockflow_regression_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(std::string(BLOCKFLOW_SOURCE_DIR) + "/diagrams/examples/first_order_lag.json");
    std::ostringstream os;
    os << in.rdbuf();
    original_ = os.str();
    write(original_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& text) { std::ofstream(dir_ / "lag.json") << text; }
  // The same diagram with 1/tau changed by 1e-3 (2 -> 2.002).
  std::string changed() const {
    std::string s = original_;
    const std::string from = "\"inv_tau\": 2.0";
    s.replace(s.find(from), from.size(), "\"inv_tau\": 2.002");
    return s;
  }
  std::string diagram() const { return (dir_ / "lag.json").string(); }
  fs::path dir_;
  std::string original_;
};

TEST_F(RegressionCli, UpdateThenTestPasses) {
  std::string out;
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("created " + (dir_ / "expected" / "lag" / "log.csv").string() + " (100 rows)"), std::string::npos) << out;
  ASSERT_EQ(run_cli("test " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("PASS " + diagram() + " (1 scopes, 2 signals, 200 samples)"), std::string::npos) << out;
}

// y = K (1 - exp(-a (t - 1))) for t >= 1. Changing a by da changes y by K s exp(-a s) da with
// s = t - 1: zero up to t = 1, first visible at t = 1.05, largest near s = 1/a = 0.5 (t = 1.5),
// where it is exactly 2 (exp(-1) - exp(-1.001)) = 7.354e-4.
TEST_F(RegressionCli, ASmallParameterChangeFailsNamingTheSignalAndTheTimes) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  write(changed());
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("FAIL " + diagram()), std::string::npos) << out;
  EXPECT_NE(out.find("log.y: 79 of 100 samples outside"), std::string::npos) << out;  // t = 1.05 ... 4.95
  EXPECT_NE(out.find("first at t = 1.05 (expected"), std::string::npos) << out;
  EXPECT_NE(out.find("largest error 0.000735 at t = 1.5 (expected"), std::string::npos) << out;
  EXPECT_EQ(out.find("log.u:"), std::string::npos) << "the input did not change:\n" << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 0 passed, 1 failed"), std::string::npos) << out;
}

// Goldens recorded without "every", a diagram that now has "every": 10 (and the reverse): one
// line per scope naming the thinning and the way out, no cascade of misaligned samples. The
// lag's scope records every 0.05 s for 5 s: 100 rows, of which "every": 10 keeps 10.
TEST_F(RegressionCli, GoldensThinnedDifferentlyAreOneLineThatSuggestsUpdate) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  std::string s = original_;
  s.insert(s.find("\"simulation\""), "\"test\": {\"every\": 10},\n  ");
  write(s);
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("  log: the goldens are thinned differently: this run keeps every 10th of their 100 rows (10 rows), as "
                     "if they were recorded with \"every\": 1 (now 10) or a 10 times shorter scope period or solver step; "
                     "the 10 rows at the same times are compared; if that is intended, record them again with `blockflow "
                     "test --update " + diagram() + "`\n"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("samples outside"), std::string::npos) << out;
  EXPECT_EQ(out.find("rows, got"), std::string::npos) << out;
  EXPECT_EQ(out.find("the time of row"), std::string::npos) << out;
  // A change of the trace as well is still found, at the rows of the same times (t = 0, 0.5,
  // ..., 4.5): the first after the step at t = 1 is t = 1.5, where the change is largest
  // (see ASmallParameterChangeFailsNamingTheSignalAndTheTimes); 7 rows, t = 1.5 ... 4.5.
  std::string c = changed();
  c.insert(c.find("\"simulation\""), "\"test\": {\"every\": 10},\n  ");
  write(c);
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("log.y: 7 of 10 samples outside"), std::string::npos) << out;
  EXPECT_NE(out.find("first at t = 1.5 (expected"), std::string::npos) << out;
  EXPECT_NE(out.find("largest error 0.000735 at t = 1.5"), std::string::npos) << out;
  // Recorded with "every": 10, now without.
  write(s);
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  write(original_);
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("  log: the goldens are thinned differently: they keep every 10th of this run's 100 rows (10 rows), as "
                     "if they were recorded with \"every\": 10 (now 1) or a 10 times longer scope period or solver step"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("samples outside"), std::string::npos) << out;
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  EXPECT_EQ(run_cli("test " + diagram(), &out), 0) << out;
}

TEST_F(RegressionCli, AChangeWithinTheToleranceStillPasses) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  std::string s = changed();
  s.insert(s.find("\"simulation\""), "\"test\": {\"atol\": 1e-3},\n  ");
  write(s);
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 0) << out;
  // ... and with a per-signal tolerance tighter than the change, it fails again.
  s.replace(s.find("\"test\": {\"atol\": 1e-3}"), 22, "\"test\": {\"atol\": 1e-3, \"signals\": {\"log.y\": {\"atol\": 1e-4}}}");
  write(s);
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
}

TEST_F(RegressionCli, APerSignalToleranceForNoRecordedColumnFails) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  std::string s = original_;
  s.insert(s.find("\"simulation\""), "\"test\": {\"signals\": {\"log.zz\": {\"atol\": 1}}},\n  ");
  write(s);
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("test.signals: \"log.zz\" names no recorded column"), std::string::npos) << out;
  // --update does not bless it either, even when the trace has changed: nothing written, the
  // diagram fails.
  std::string c = changed();
  c.insert(c.find("\"simulation\""), "\"test\": {\"signals\": {\"log.zz\": {\"atol\": 1}}},\n  ");
  write(c);
  const auto written = fs::last_write_time(dir_ / "expected" / "lag" / "log.csv");
  EXPECT_EQ(run_cli("test --update " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("(not updated: the test settings are wrong)"), std::string::npos) << out;
  EXPECT_NE(out.find("test.signals: \"log.zz\" names no recorded column"), std::string::npos) << out;
  EXPECT_EQ(fs::last_write_time(dir_ / "expected" / "lag" / "log.csv"), written);
}

// A run's output folder beside the diagram (out/lag/summary.json) is not taken for a diagram.
TEST_F(RegressionCli, AFolderSkipsTheOutputFoldersOfRuns) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  ASSERT_EQ(run_cli("run -q --no-plots " + diagram() + " --out " + (dir_ / "out" / "lag").string()), 0);
  ASSERT_TRUE(fs::exists(dir_ / "out" / "lag" / "summary.json"));
  std::string out;
  EXPECT_EQ(run_cli("test " + dir_.string(), &out), 0) << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 1 passed"), std::string::npos) << out;
}

// In a folder, only diagrams are tested: hidden files and folders (an editor's) are not
// searched, and a JSON file without the top-level "blockflow" key every diagram has (a
// package.json, a network's initial weights beside its diagram) is named and skipped. A file
// that has the key, or is not valid JSON before it, is a broken diagram and still fails.
TEST_F(RegressionCli, AFolderSkipsHiddenEntriesAndJsonFilesThatAreNotDiagrams) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  fs::create_directories(dir_ / ".vscode");
  std::ofstream(dir_ / ".vscode" / "settings.json") << "{\"editor.tabSize\": 2}";
  std::ofstream(dir_ / ".draft.json") << "{\"blockflow\": 1}";
  std::ofstream(dir_ / "package.json") << "{\"name\": \"x\", \"version\": \"1.0.0\"}";
  std::ofstream(dir_ / "weights.json") << "{\"J\": [0.1], \"B\": [[1]], \"C\": [[1]], \"meta\": {\"blockflow\": 1}}";
  std::ofstream(dir_ / "list.json") << "[{\"blockflow\": 1}]";
  std::string out;
  EXPECT_EQ(run_cli("test " + dir_.string(), &out), 0) << out;
  EXPECT_NE(out.find("PASS " + diagram()), std::string::npos) << out;
  for (const char* f : {"package.json", "weights.json", "list.json"})
    EXPECT_NE(out.find("SKIP " + (dir_ / f).string() + " (not a diagram: no top-level \"blockflow\", \"blocks\" or \"connections\" key)\n"), std::string::npos)
        << f << "\n" << out;
  EXPECT_EQ(out.find("settings.json"), std::string::npos) << out;
  EXPECT_EQ(out.find(".draft.json"), std::string::npos) << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 1 passed, 0 failed; 3 JSON files skipped: not a diagram (no top-level "
                     "\"blockflow\", \"blocks\" or \"connections\" key)\n"),
            std::string::npos)
      << out;
  // -q prints no SKIP line, only the count
  EXPECT_EQ(run_cli("test -q " + dir_.string(), &out), 0) << out;
  EXPECT_EQ(out.find("SKIP"), std::string::npos) << out;
  EXPECT_NE(out.find("3 JSON files skipped"), std::string::npos) << out;
  // Broken diagrams fail: one cut short after its "blockflow", one that is not JSON before it.
  std::ofstream(dir_ / "cut.json") << "{\"blockflow\": 1, \"simulation\": {\"t_end\": ";
  std::ofstream(dir_ / "typo.json") << "{\"name\": \"x\",, \"blockflow\": 1}";
  // A diagram whose version key is misspelt is still a diagram (its "blocks", or a key starting
  // with "block"), and fails with the loader's message rather than being skipped.
  std::ofstream(dir_ / "misspelt.json") << "{\"Blockflow\": 1, \"simulation\": {\"t_end\": 1}, \"blocks\": [], \"connections\": []}";
  EXPECT_EQ(run_cli("test " + dir_.string(), &out), 1) << out;
  EXPECT_NE(out.find("FAIL " + (dir_ / "cut.json").string() + " (invalid diagram)\n  error[json.parse]"), std::string::npos) << out;
  EXPECT_NE(out.find("FAIL " + (dir_ / "typo.json").string() + " (invalid diagram)\n  error[json.parse]"), std::string::npos) << out;
  EXPECT_NE(out.find("FAIL " + (dir_ / "misspelt.json").string() + " (invalid diagram)\n  error["), std::string::npos) << out;
  EXPECT_NE(out.find("did you mean 'blockflow'?"), std::string::npos) << out;
  EXPECT_NE(out.find("blockflow test: 4 diagrams, 1 passed, 3 failed; 3 JSON files skipped"), std::string::npos) << out;
  // A file given by name is a diagram, whatever it holds.
  EXPECT_EQ(run_cli("test " + (dir_ / "package.json").string(), &out), 1) << out;
  EXPECT_NE(out.find("error[diagram.version]"), std::string::npos) << out;
  // A folder with no diagram at all is a usage error, which says what was skipped.
  fs::create_directories(dir_ / "only");
  std::ofstream(dir_ / "only" / "package.json") << "{}";
  EXPECT_EQ(run_cli("test " + (dir_ / "only").string(), &out), 2) << out;
  EXPECT_NE(out.find("error[test.none] no diagram files (*.json) under " + (dir_ / "only").string() +
                     "; 1 JSON file skipped: not a diagram (no top-level \"blockflow\", \"blocks\" or \"connections\" key)"),
            std::string::npos)
      << out;
}

TEST_F(RegressionCli, UpdateSaysWhatChanged) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  write(changed());
  std::string out;
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("updated " + (dir_ / "expected" / "lag" / "log.csv").string()), std::string::npos) << out;
  EXPECT_NE(out.find("log.y: 79 of 100 samples changed"), std::string::npos) << out;
  // y = K (1 - e^(-a (t - 1))) with K = 2 changes most near t - 1 = 1/a = 0.5 (a sample): by
  // 2 (e^-1 - e^-1.001) = 7.354e-4, printed to 3 digits.
  const auto at = out.find("samples changed, largest change ");
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_NEAR(std::stod(out.substr(at + 32)), 2.0 * (std::exp(-1.0) - std::exp(-1.001)), 1e-6) << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 1 updated, 0 unchanged, 0 failed"), std::string::npos) << out;
  const auto written = fs::last_write_time(dir_ / "expected" / "lag" / "log.csv");
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0);
  EXPECT_NE(out.find("UNCHANGED " + diagram()), std::string::npos) << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 0 updated, 1 unchanged, 0 failed"), std::string::npos) << out;
  EXPECT_EQ(fs::last_write_time(dir_ / "expected" / "lag" / "log.csv"), written);  // not rewritten
}

// With two scopes, each golden's changes are listed under its own line, in the scopes' order.
TEST_F(RegressionCli, UpdateListsEachGoldensChangesUnderIt) {
  const auto with_second_scope = [](std::string s) {
    const std::string block = "{ \"id\": \"log\",";
    s.insert(s.find(block), "{ \"id\": \"slow\", \"type\": \"scope\", \"params\": { \"period\": 0.1 } },\n    ");
    const std::string connection = "{ \"from\": \"u.y\", \"to\": \"log.u1\" }";
    s.insert(s.find(connection), "{ \"from\": \"y.y\", \"to\": \"slow.u1\" },\n    ");
    return s;
  };
  write(with_second_scope(original_));
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  write(with_second_scope(changed()));
  std::string out;
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0) << out;
  const auto log = out.find("  updated " + (dir_ / "expected" / "lag" / "log.csv").string());
  const auto log_change = out.find("    log.y: ");
  const auto slow = out.find("  updated " + (dir_ / "expected" / "lag" / "slow.csv").string());
  const auto slow_change = out.find("    slow.y.y: ");
  ASSERT_NE(log, std::string::npos) << out;
  ASSERT_NE(slow, std::string::npos) << out;
  ASSERT_NE(log_change, std::string::npos) << out;
  ASSERT_NE(slow_change, std::string::npos) << out;
  EXPECT_LT(slow, log) << out;  // the block order: slow is listed first
  EXPECT_LT(slow, slow_change) << out;
  EXPECT_LT(slow_change, log) << out;
  EXPECT_LT(log, log_change) << out;
}

// --update never deletes a file: with the goldens in the diagram's own folder ("golden": "."),
// a CSV file of the user's beside it is named and left as it was, and the goldens still pass.
TEST_F(RegressionCli, UpdateLeavesOtherCsvFilesInPlace) {
  std::string s = original_;
  const std::string key = "\"simulation\": {";
  ASSERT_NE(s.find(key), std::string::npos);
  s.replace(s.find(key), key.size(), "\"test\": {\"golden\": \".\"}, " + key);
  write(s);
  const std::string mine = "t,x\n0,1\n";
  std::ofstream(dir_ / "measurements.csv") << mine;
  std::string out;
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("left " + (dir_ / "." / "measurements.csv").string() + " in place"), std::string::npos) << out;
  std::ifstream in(dir_ / "measurements.csv");
  std::ostringstream back;
  back << in.rdbuf();
  EXPECT_EQ(back.str(), mine);
  EXPECT_TRUE(fs::exists(dir_ / "log.csv"));
  EXPECT_EQ(run_cli("test " + diagram(), &out), 0) << out;
}

// A golden that is not a regular file (a FIFO would block the reader for ever) is refused.
TEST_F(RegressionCli, AGoldenThatIsAFifoIsRefusedNotWaitedOn) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const fs::path golden = dir_ / "expected" / "lag" / "log.csv";
  fs::remove(golden);
  ASSERT_EQ(run_shell("mkfifo " + golden.string()), 0);
  std::string out;
  EXPECT_EQ(run_shell("timeout 20 " + std::string(BLOCKFLOW_CLI) + " test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("cannot read " + golden.string() + ": it is not a regular file"), std::string::npos) << out;
}

// `expect` is a requirement written by hand: --update does not bless a run that misses it.
TEST_F(RegressionCli, UpdateDoesNotBlessARunThatMissesAnExpectation) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const std::string golden = (dir_ / "expected" / "lag" / "log.csv").string();
  std::ifstream before_in(golden);
  const std::string before((std::istreambuf_iterator<char>(before_in)), std::istreambuf_iterator<char>());
  std::string s = changed();
  s.insert(s.find("\"simulation\""), "\"expect\": {\"metrics.nope\": {\"max\": 1}},\n  ");
  write(s);
  std::string out;
  EXPECT_EQ(run_cli("test --update " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("FAIL " + diagram() + " (not updated: an expectation is not met)"), std::string::npos) << out;
  EXPECT_NE(out.find("expect metrics.nope: the diagram reports no such metric"), std::string::npos) << out;
  std::ifstream after_in(golden);
  const std::string after((std::istreambuf_iterator<char>(after_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, before);
}

TEST_F(RegressionCli, MissingGoldenAndFailedExpectation) {
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1);
  EXPECT_NE(out.find("log: no golden trace"), std::string::npos) << out;
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  // The lag has no metric block: an expectation on a missing metric fails.
  std::string s = original_;
  s.insert(s.find("\"simulation\""), "\"expect\": {\"metrics.nope\": {\"max\": 1}},\n  ");
  write(s);
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1);
  EXPECT_NE(out.find("expect metrics.nope: the diagram reports no such metric"), std::string::npos) << out;
}

TEST_F(RegressionCli, BadTestConfigIsReported) {
  std::string s = original_;
  s.insert(s.find("\"simulation\""), "\"test\": {\"atoll\": 1},\n  ");
  write(s);
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1);
  // with the line of the key, as every other diagram error has
  const auto at = s.find("\"test\"");
  const std::string line = std::to_string(1 + std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  EXPECT_NE(out.find("error[test.config] /test/atoll: unknown key \"atoll\"; expected golden, atol, rtol, time_tol, every, "
                     "signals (line " + line + ")"),
            std::string::npos)
      << out;
}

// Same diagram, same parameters: bit-identical traces, whatever --jobs. The copies demand zero
// tolerance, so the -j3 comparison with the -j1 goldens is bitwise.
TEST_F(RegressionCli, RunsAreBitIdenticalAcrossRunsAndJobs) {
  std::string exact = original_;
  exact.insert(exact.find("\"simulation\""), "\"test\": {\"atol\": 0, \"rtol\": 0},\n  ");
  for (int i = 0; i < 3; ++i) std::ofstream(dir_ / ("lag" + std::to_string(i) + ".json")) << exact;
  fs::remove(dir_ / "lag.json");
  ASSERT_EQ(run_cli("test --update -q -j1 " + dir_.string()), 0);
  std::string out;
  EXPECT_EQ(run_cli("test -j3 " + dir_.string(), &out), 0) << out;
  // and the three runs wrote the same bytes:
  for (int i = 1; i < 3; ++i) {
    std::ifstream a(dir_ / "expected" / "lag0" / "log.csv"), b(dir_ / "expected" / ("lag" + std::to_string(i)) / "log.csv");
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str());
  }
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {

// A folder with a symbolic link that loops (self -> self) beside a diagram: the link is no
// diagram, the diagram is tested (the walk used to stop at the link with an internal error).
TEST_F(RegressionCli, ASymbolicLinkThatLoopsInAFolderIsSkipped) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  fs::create_symlink("self", dir_ / "self");
  std::string out;
  EXPECT_EQ(run_cli("test " + dir_.string(), &out), 0) << out;
  EXPECT_NE(out.find("PASS " + diagram()), std::string::npos) << out;
}

// A golden whose cell is not a finite number is damaged (a run never records NaN or infinity):
// it fails, naming the file, the line, the column and the cell; the time column too.
TEST_F(RegressionCli, AGoldenWithANonFiniteCellFailsNamingItsPlace) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const fs::path golden = dir_ / "expected" / "lag" / "log.csv";
  std::ifstream in(golden);
  std::string header, first, rest;
  std::getline(in, header);
  std::getline(in, first);
  std::ostringstream tail;
  tail << in.rdbuf();
  in.close();
  for (const std::string cell : {"nan", "inf", "-inf"}) {
    std::ofstream(golden) << header << "\n" << cell << first.substr(first.find(',')) << "\n" << tail.str();
    std::string out;
    EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
    EXPECT_NE(out.find(golden.string() + ":2: column 1 (t): \"" + cell + "\" is not a finite number; a run never records one"),
              std::string::npos)
        << out;
  }
  std::ofstream(golden) << header << "\n" << "0,\x1b[31mred" << first.substr(first.rfind(',')) << "\n" << tail.str();
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find(":2: column 2 ("), std::string::npos) << out;
  EXPECT_EQ(out.find('\x1b'), std::string::npos) << out;  // an escape sequence is shown escaped, not sent to the terminal
}

// `--update` writes every golden of a diagram before it replaces any: when the second cannot be
// written (a folder stands where it goes), the first is not replaced either, and the diagram
// counts as failed, not also as updated.
TEST_F(RegressionCli, AnUpdateThatCannotWriteOneGoldenReplacesNone) {
  write(R"({"blockflow": 1, "name": "two", "simulation": {"t_end": 0.1, "solver": "rk4", "max_step": 0.01},
    "blocks": [{"id": "c", "type": "constant", "params": {"value": 1}},
               {"id": "a", "type": "scope", "params": {"period": 0.01}},
               {"id": "b", "type": "scope", "params": {"period": 0.01}}],
    "connections": [{"from": "c.y", "to": "a.u1"}, {"from": "c.y", "to": "b.u1"}]})");
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const fs::path a = dir_ / "expected" / "lag" / "a.csv", b = dir_ / "expected" / "lag" / "b.csv";
  std::ifstream ia(a);
  std::ostringstream before;
  before << ia.rdbuf();
  fs::remove(b);
  fs::create_directories(b);  // b.csv is now a folder
  std::string out;
  write(R"({"blockflow": 1, "name": "two", "simulation": {"t_end": 0.1, "solver": "rk4", "max_step": 0.01},
    "blocks": [{"id": "c", "type": "constant", "params": {"value": 2}},
               {"id": "a", "type": "scope", "params": {"period": 0.01}},
               {"id": "b", "type": "scope", "params": {"period": 0.01}}],
    "connections": [{"from": "c.y", "to": "a.u1"}, {"from": "c.y", "to": "b.u1"}]})");
  EXPECT_EQ(run_cli("test --update " + diagram(), &out), 1) << out;
  EXPECT_NE(out.find("(not updated: a golden cannot be written; no golden was replaced)"), std::string::npos) << out;
  EXPECT_NE(out.find("blockflow test: 1 diagram, 0 updated, 0 unchanged, 1 failed"), std::string::npos) << out;
  std::ifstream ia2(a);
  std::ostringstream after;
  after << ia2.rdbuf();
  EXPECT_EQ(after.str(), before.str());  // a.csv still holds k = 1
  for (const auto& e : fs::directory_iterator(a.parent_path()))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

// A golden that no scope writes any more (the scope was removed or renamed) is named in a note;
// the diagram still passes (the folder may hold other files).
TEST_F(RegressionCli, AGoldenNoScopeWritesIsNamedNotCompared) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const fs::path old = dir_ / "expected" / "lag" / "old_scope.csv";
  std::ofstream(old) << "t,y\n0,1\n";
  std::string out;
  EXPECT_EQ(run_cli("test " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("  note: " + old.string() + " is no scope's golden in this run (a scope removed or renamed?); it is "
                     "not compared\n"),
            std::string::npos)
      << out;
}

// The temporary file of a `test --update` killed while it wrote (its process is gone) is named
// by the next update, not removed (a process in another PID namespace or on another host looks
// gone from here); a live process's file is not named.
TEST_F(RegressionCli, TheNextUpdateNamesTheTemporaryFilesOfAKilledOne) {
  ASSERT_EQ(run_cli("test --update -q " + diagram()), 0);
  const fs::path folder = dir_ / "expected" / "lag";
  // pid_max is at most 2^22 on Linux: 9999999 names no process; this test's own pid is alive.
  std::ofstream(folder / "log.csv.9999999.tmp") << "t,y\n0,";
  const std::string live = "log.csv." + std::to_string(::getpid()) + ".tmp";
  std::ofstream(folder / live) << "t,y\n0,";
  std::string out;
  ASSERT_EQ(run_cli("test --update " + diagram(), &out), 0) << out;
  EXPECT_NE(out.find("  note: " + (folder / "log.csv.9999999.tmp").string() +
                     " is the temporary file of an update that did not finish"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find(live), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(folder / "log.csv.9999999.tmp"));
  EXPECT_TRUE(fs::exists(folder / live));
}

}  // namespace
}  // namespace blockflow::testing

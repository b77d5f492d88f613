// blockflow run's output folder: what happens to the files on disk when they cannot be written,
// and the checks on sweep's A..B ranges.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

class CliOutput : public TempFolderTest {
 protected:
  // The names in `folder` that end in ".tmp" (also dangling symlinks), sorted.
  static std::vector<std::string> temps(const fs::path& folder) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".tmp") out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

// Two scopes at two rates, 2 s.
const char* kTwoScopes = R"({
  "blockflow": 1, "name": "two_scopes",
  "parameters": { "K": 1 },
  "simulation": { "t_end": 2.0 },
  "blocks": [
    { "id": "src", "type": "sine", "params": { "amplitude": "$K", "frequency": 1 } },
    { "id": "fast", "type": "zero_order_hold", "params": { "period": 0.01 } },
    { "id": "slow", "type": "unit_delay", "params": { "period": 0.05, "initial": 0 } },
    { "id": "fast_log", "type": "scope", "params": { "period": 0.01, "labels": ["fast"] } },
    { "id": "slow_log", "type": "scope", "params": { "period": 0.05, "labels": ["slow"] } }
  ],
  "connections": [ { "from": "src.y", "to": "fast.u" }, { "from": "fast.y", "to": "slow.u" },
                   { "from": "fast.y", "to": "fast_log.u1" }, { "from": "slow.y", "to": "slow_log.u1" } ]
})";

// When one scope's file cannot be opened, the other scopes' files of the previous run are kept
// as they were: nothing ran, so nothing is replaced, and no temporary file is left.
TEST_F(CliOutput, AnOutputThatCannotBeOpenedReplacesNoOtherFile) {
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + d + " -q --out " + out.string()), 0);
  const std::string fast = slurp(out / "fast_log.csv"), slow = slurp(out / "slow_log.csv"),
                    summary = slurp(out / "summary.json");
  ASSERT_GT(fast.size(), 1000u);
  fs::create_directory(out / "slow_log.csv.tmp");  // in the way of slow_log's temporary file
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --set K=2 --out " + out.string(), &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] cannot write " + (out / "slow_log.csv.tmp").string() + ": Is a directory"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
  EXPECT_EQ(slurp(out / "fast_log.csv"), fast);
  EXPECT_EQ(slurp(out / "slow_log.csv"), slow);
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(temps(out), std::vector<std::string>{"slow_log.csv.tmp"});  // only the folder made above
  EXPECT_TRUE(fs::is_directory(out / "slow_log.csv.tmp"));               // which is left alone
}

// A folder where log.csv or summary.json goes is found before the run, and no .tmp is left.
TEST_F(CliOutput, AFolderInPlaceOfAnOutputFileIsAnErrorBeforeTheRunAndLeavesNoTmp) {
  const auto d = write("two.json", kTwoScopes);
  for (const char* name : {"slow_log.csv", "summary.json"}) {
    const fs::path out = dir_ / (std::string("out_") + name);
    fs::create_directories(out / name);
    std::string text;
    EXPECT_EQ(run_cli("run " + d + " --out " + out.string(), &text), 3) << text;
    EXPECT_NE(text.find("error[output.io] cannot write " + (out / name).string() + ": it is a folder"), std::string::npos)
        << text;
    EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
    EXPECT_TRUE(temps(out).empty()) << name << ": " << ::testing::PrintToString(temps(out));
    EXPECT_FALSE(fs::exists(out / "fast_log.csv")) << name;
    EXPECT_TRUE(fs::is_directory(out / name));
  }
}

// A full disk (a temporary file that is /dev/full): the previous run's files are kept, the error
// names the file and the reason, and the temporary file is removed.
TEST_F(CliOutput, AFullDiskKeepsThePreviousFilesAndLeavesNoTmp) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + d + " -q --out " + out.string()), 0);
  const std::string fast = slurp(out / "fast_log.csv"), slow = slurp(out / "slow_log.csv"),
                    summary = slurp(out / "summary.json");

  fs::create_symlink("/dev/full", out / "fast_log.csv.tmp");
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --set K=2 --out " + out.string(), &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] writing " + (out / "fast_log.csv.tmp").string() + " failed: No space left on device"),
            std::string::npos)
      << text;
  EXPECT_EQ(slurp(out / "fast_log.csv"), fast);
  EXPECT_EQ(slurp(out / "slow_log.csv"), slow);  // not replaced either: the run's files go in together
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));

  // summary.json goes last, after the new CSVs are in: when it cannot be written, the earlier
  // run's summary is not left beside this run's CSVs.
  fs::create_symlink("/dev/full", out / "summary.json.tmp");
  EXPECT_EQ(run_cli("run " + d + " --set K=2 --out " + out.string(), &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] writing " + (out / "summary.json.tmp").string() + " failed: No space left on device"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("the CSV files in " + out.string() + "/ are this run's; it has no summary.json"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_NE(slurp(out / "fast_log.csv"), fast);  // K = 2
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// --out that is a file, lies under a file, or cannot be made (/proc): exit 3 before anything runs,
// naming the folder and why.
TEST_F(CliOutput, AnOutputFolderThatCannotBeMadeIsAnErrorBeforeTheRun) {
  const auto d = write("two.json", kTwoScopes);
  const std::string file = write("afile", "x\n");
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --out " + file, &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] cannot create the output folder " + file + ": it is a file, not a folder"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
  EXPECT_EQ(text.find("the run did not complete"), std::string::npos) << text;
  EXPECT_EQ(slurp(file), "x\n");

  EXPECT_EQ(run_cli("run " + d + " --out " + file + "/sub/out", &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] cannot create the output folder " + file + "/sub/out: " + file +
                      " is a file, not a folder"),
            std::string::npos)
      << text;

  if (fs::is_directory("/proc/self")) {
    EXPECT_EQ(run_cli("run " + d + " --out /proc/blockflow_no_such_folder", &text), 3) << text;
    EXPECT_NE(text.find("error[output.io] cannot create the output folder /proc/blockflow_no_such_folder: "),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
  }
  EXPECT_EQ(temps(dir_), std::vector<std::string>{});
}

// Documented and kept: a run that fails midway replaces the CSVs with the rows of its finished
// steps and writes summary.json with "completed": false; no temporary file is left.
TEST_F(CliOutput, ARunThatFailsMidwayKeepsItsFinishedRowsOverThePreviousRun) {
  const auto good = write("good.json", R"({"blockflow": 1, "name": "ramp", "simulation": {"t_end": 1.0},
    "blocks": [{"id": "t", "type": "clock"}, {"id": "log", "type": "scope", "params": {"period": 0.1}}],
    "connections": [{"from": "t.y", "to": "log.u1"}]})");
  const auto bad = write("bad.json", kInfiniteAtHalf);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + good + " -q --out " + out.string()), 0);
  std::string text;
  EXPECT_EQ(run_cli("run " + bad + " --out " + out.string(), &text), 3) << text;
  const std::string csv = slurp(out / "log.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6) << csv;  // header + t = 0 ... 0.4
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_FALSE(summary["completed"].get<bool>());
  EXPECT_NE(summary["error"].get<std::string>().find("run.nonfinite"), std::string::npos);
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// The CLI under a 2 GB address-space limit, so that a range that is not refused fails fast
// instead of exhausting the machine's memory.
// Not under AddressSanitizer, which reserves terabytes of address space for its shadow memory
// and cannot start under the limit (the Release suite keeps the fail-fast protection).
int run_cli_limited(const std::string& args, std::string* output) {
#if defined(__SANITIZE_ADDRESS__)
  return run_cli(args, output);
#else
  return run_shell("ulimit -v 2000000; exec " + std::string(BLOCKFLOW_CLI) + " " + args, output);
#endif
}


// Every A..B whose count does not fit, or whose bounds are not whole numbers within 64 bits, is
// refused with exit 2 and the range named.
TEST_F(CliOutput, SweepRangesThatOverflowOrAreNotWholeNumbersAreRefused) {
  const auto d = write("gain_mse.json", kGainMse);
  for (const std::string range :
       {"-9223372036854775807..9223372036854775807", "-9223372036854775808..9223372036854775807",
        "-9223372036854775808..0", "0..9223372036854775807", "0..100000", "1..99999999999999999999",
        "-99999999999999999999..1", "1e400..1e401", "1..1e400", "nan..1", "1..nan", "inf..inf", "-inf..1", "0.5..2"}) {
    std::string text;
    EXPECT_EQ(run_cli_limited("sweep " + d + " --values 'k=" + range + "'", &text), 2) << range << "\n" << text;
    EXPECT_NE(text.find("error[cli.sweep] --values: "), std::string::npos) << range << "\n" << text;
    EXPECT_NE(text.find("\"" + range + "\""), std::string::npos) << range << "\n" << text;
  }
  std::string text;
  EXPECT_EQ(run_cli_limited("sweep " + d + " --values 'k=-9223372036854775807..9223372036854775807'", &text), 2);
  EXPECT_NE(text.find("a sweep runs at most 100000"), std::string::npos) << text;
}

// A range that ends at the largest long long has as many runs as values, no more.
TEST_F(CliOutput, SweepRangeEndingAtTheLargestIntegerStops) {
  const auto d = write("gain_mse.json", kGainMse);
  std::string text;
  ASSERT_EQ(run_cli_limited("sweep " + d + " --json --values 'k=9223372036854775805..9223372036854775807'", &text), 0) << text;
  const auto j = nlohmann::json::parse(text);
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][0]["value"].get<long long>(), 9223372036854775805LL);
  EXPECT_EQ(j["runs"][2]["value"].get<long long>(), 9223372036854775807LL);
  ASSERT_EQ(run_cli_limited("sweep " + d + " --json --values 'k=-9223372036854775808..-9223372036854775807'", &text), 0) << text;
  EXPECT_EQ(nlohmann::json::parse(text)["runs"].size(), 2u);
}

}  // namespace
}  // namespace blockflow::testing

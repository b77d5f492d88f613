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
// as they were: nothing ran, so nothing is replaced, and no temporary file is left. The failure
// is made by letting the process open too few files (ulimit -n): the smallest limit at which the
// first scope's temporary file opens and the second's does not (EMFILE).
TEST_F(CliOutput, AnOutputThatCannotBeOpenedReplacesNoOtherFile) {
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + d + " -q --out " + out.string()), 0);
  const std::string fast = slurp(out / "fast_log.csv"), slow = slurp(out / "slow_log.csv"),
                    summary = slurp(out / "summary.json");
  ASSERT_GT(fast.size(), 1000u);
  bool seen = false;
  for (int n = 4; n <= 64 && !seen; ++n) {
    std::string text;
    // In a subshell, so that the shell's own redirection of stderr is made before the limit.
    const int code = run_shell("(ulimit -n " + std::to_string(n) + "; " + std::string(BLOCKFLOW_CLI) + " run " + d +
                                   " --set K=2 --out " + out.string() + ")",
                               &text);
    if (text.find("error[output.io] cannot write " + (out / "slow_log.csv.").string()) == std::string::npos) continue;
    seen = true;
    EXPECT_EQ(code, 3) << text;
    EXPECT_NE(text.find("Too many open files"), std::string::npos) << text;
    EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
  }
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizers' runtime opens files of its own (/proc/self/maps): at a limit that low it
  // fails first and reports false errors, so the case cannot be made in this build.
  if (!seen) GTEST_SKIP() << "the sanitizer runtime needs the file descriptors this test takes away";
#endif
  ASSERT_TRUE(seen) << "no file limit made the second scope's file fail";
  EXPECT_EQ(slurp(out / "fast_log.csv"), fast);
  EXPECT_EQ(slurp(out / "slow_log.csv"), slow);
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// Temporary files are always new files of the run: a symbolic link or a FIFO planted under the
// old fixed temporary names (log.csv.tmp) is not written through (the link's target is left as
// it was) and does not block the run.
TEST_F(CliOutput, PlantedTemporaryFilesAreNotUsed) {
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  const std::string victim = write("victim.txt", "keep me\n");
  fs::create_symlink(victim, out / "fast_log.csv.tmp");
  ASSERT_EQ(run_shell("mkfifo " + (out / "slow_log.csv.tmp").string()), 0);
  std::string text;
  EXPECT_EQ(run_shell("timeout 20 " + std::string(BLOCKFLOW_CLI) + " run -q " + d + " --out " + out.string(), &text), 0) << text;
  EXPECT_EQ(slurp(victim), "keep me\n");
  EXPECT_GT(slurp(out / "fast_log.csv").size(), 1000u);
  EXPECT_FALSE(fs::is_symlink(out / "fast_log.csv"));
  // Only the planted names are left; the run's own temporary files are gone.
  EXPECT_EQ(temps(out), (std::vector<std::string>{"fast_log.csv.tmp", "slow_log.csv.tmp"}));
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

// kTwoScopes with another t_end.
std::string two_scopes_until(const char* t_end) {
  std::string text = kTwoScopes;
  const std::string from = "\"t_end\": 2.0";
  text.replace(text.find(from), from.size(), "\"t_end\": " + std::string(t_end));
  return text;
}

// A full disk, made with the shell's file-size limit (ulimit -f, in 512-byte blocks; SIGXFSZ
// ignored, so a write past it fails with EFBIG as one on a full disk fails with ENOSPC). The
// previous run's files are kept, the error names the file and the reason, and no temporary file
// is left.
std::string limited(int blocks, const std::string& args) {
  return "(trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; " + std::string(BLOCKFLOW_CLI) + " " + args + ")";
}

TEST_F(CliOutput, AFullDiskKeepsThePreviousFilesAndLeavesNoTmp) {
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + d + " -q --out " + out.string()), 0);
  const std::string fast = slurp(out / "fast_log.csv"), slow = slurp(out / "slow_log.csv"),
                    summary = slurp(out / "summary.json");
  ASSERT_GT(fast.size(), 4096u);  // over the limit below; slow_log.csv is under it
  ASSERT_LT(slow.size(), 4096u);
  std::string text;
  EXPECT_EQ(run_shell(limited(8, "run " + d + " --set K=2 --out " + out.string()), &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] writing " + (out / "fast_log.csv.").string()), std::string::npos) << text;
  EXPECT_NE(text.find("failed: File too large"), std::string::npos) << text;
  EXPECT_EQ(slurp(out / "fast_log.csv"), fast);
  EXPECT_EQ(slurp(out / "slow_log.csv"), slow);  // not replaced either: the run's files go in together
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// summary.json goes last, after the new CSVs are in: when it cannot be written, the earlier
// run's summary is not left beside this run's CSVs. A run of one row per scope (CSV files of a
// few bytes) from a file with a 200-character name, so that summary.json (which names the
// source) is over the 512-byte limit and the CSVs are under it.
TEST_F(CliOutput, ASummaryThatCannotBeWrittenLeavesNoEarlierSummaryBesideTheNewCsvs) {
  const auto d = write(std::string(200, 'd') + ".json", two_scopes_until("0.01"));
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_cli("run " + d + " -q --out " + out.string()), 0);
  ASSERT_GT(slurp(out / "summary.json").size(), 600u);
  ASSERT_LT(slurp(out / "fast_log.csv").size(), 100u);
  const std::string fast = slurp(out / "fast_log.csv");
  std::string text;
  EXPECT_EQ(run_shell(limited(1, "run " + d + " --set K=2 --out " + out.string()), &text), 3) << text;
  EXPECT_NE(text.find("error[output.io] writing " + (out / "summary.json.").string()), std::string::npos) << text;
  EXPECT_NE(text.find("the CSV files in " + out.string() + "/ are this run's; it has no summary.json"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "fast_log.csv"));
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// A write that fails while time runs stops the run at once instead of simulating to the end: a
// run of 1e9 steps whose CSV passes the limit after a few thousand rows ends within the timeout,
// with output.io, and replaces nothing.
TEST_F(CliOutput, AFullDiskStopsTheRunAtOnce) {
  const auto d = write("long.json", two_scopes_until("2e6"));
  const fs::path out = dir_ / "out";
  std::string text;
  EXPECT_EQ(run_shell("timeout 60 sh -c \"" + limited(200, "run " + d + " --out " + out.string()) + "\"", &text), 3) << text;
  EXPECT_NE(text.find("the run stops here and no CSV file in " + out.string() + " is replaced"), std::string::npos) << text;
  EXPECT_EQ(text.find("error[output.io]"), text.rfind("error[output.io]")) << "said once: " << text;
  EXPECT_FALSE(fs::exists(out / "fast_log.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(temps(out).empty()) << ::testing::PrintToString(temps(out));
}

// A run killed outright (SIGKILL, the OOM killer) leaves its temporary files; the next run into
// the folder removes those of the names it writes, and nothing else: not a file of another name
// or of another pattern.
TEST_F(CliOutput, TemporaryFilesOfAKilledRunAreRemovedByTheNext) {
  const auto d = write("two.json", kTwoScopes);
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  for (const char* name : {"fast_log.csv.4000001.tmp", "summary.json.4000002-3.tmp", "fast_log.csv.tmp",
                           "notes.csv.4000001.tmp", "fast_log.csv.x1.tmp", "summary.json.2024-01-05.tmp",
                           "slow_log.csv.7-.tmp"})
    std::ofstream(out / name) << "left\n";
  ASSERT_EQ(run_cli("run -q " + d + " --out " + out.string()), 0);
  EXPECT_EQ(temps(out), (std::vector<std::string>{"fast_log.csv.tmp", "fast_log.csv.x1.tmp", "notes.csv.4000001.tmp",
                                                  "slow_log.csv.7-.tmp", "summary.json.2024-01-05.tmp"}));
}

// One run at a time writes a folder: while a long run holds it, a second is refused before it
// simulates anything (output.busy, exit 3) and changes nothing; the first one is unaffected.
TEST_F(CliOutput, ASecondRunIntoAFolderInUseIsRefused) {
  const auto d = write("long.json", two_scopes_until("2e6"));
  const fs::path out = dir_ / "out";
  std::string pid;
  ASSERT_EQ(run_shell(std::string(BLOCKFLOW_CLI) + " run -q --no-plots " + d + " --out " + out.string() +
                          " > /dev/null 2>&1 & echo $!",
                      &pid),
            0);
  for (int i = 0; i < 200 && temps(out).size() < 3; ++i) run_shell("sleep 0.05");
  ASSERT_EQ(temps(out).size(), 3u) << "the first run did not start";
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --out " + out.string(), &text), 3) << text;
  EXPECT_NE(text.find("error[output.busy] cannot write to " + out.string() + ": another blockflow run is writing to it"),
            std::string::npos)
      << text;
  EXPECT_EQ(temps(out).size(), 3u);  // the first run's, untouched
  run_shell("kill -INT " + pid);     // it stops after its current step and keeps its rows
  for (int i = 0; i < 200 && !fs::exists(out / "summary.json"); ++i) run_shell("sleep 0.05");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_NE(slurp(out / "summary.json").find("\"completed\": false"), std::string::npos);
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

// A scope of 1e15 rows (every nanosecond for 11.6 days) cannot fit on any disk: refused before
// the run starts, exit 3, with the bound, the scope and the free space named and nothing made.
TEST_F(CliOutput, ARunWhoseCsvCannotFitOnTheDiskIsRefusedBeforeItStarts) {
  const auto d = write("huge.json", R"({"blockflow": 1, "name": "huge", "simulation": {"t_end": 1e6},
    "blocks": [{"id": "c", "type": "constant"}, {"id": "log", "type": "scope", "params": {"period": 1e-9}}],
    "connections": [{"from": "c.y", "to": "log.u1"}]})");
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string(), &text), 3) << text;
  // 1e15 rows (the hits before t_end) of 2 columns, 2 bytes a value at least: 4e15 bytes = 4e6 GB.
  EXPECT_NE(text.find("error[output.space] the scopes' CSV files would take at least 4e+06 GB (scope 'log': 1e+15 rows "
                      "of 2 columns), and "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("nothing was run"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// A t_end so short that max_step (t_end / 1000) is subnormal: 1 / max_step overflows, and the
// fixed-step solver could count no steps; refused before the run (it used to run forever).
TEST_F(CliOutput, AMaxStepWhoseInverseOverflowsIsRefused) {
  const auto d = write("two.json", kTwoScopes);
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string() + " --t-end 1e-310", &text), 2) << text;
  EXPECT_NE(text.find("error[sim.value] /simulation/t_end: max_step "), std::string::npos) << text;
  EXPECT_NE(text.find("is too short: 1 / max_step overflows; at least 1e-300 s"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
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

// Values with ".." in a list are a list, not a range; --t-end with a swept simulation.t_end is
// refused (it would override every run, and the rows would be labelled with values none ran).
TEST_F(CliOutput, SweepListsWithDotsAndTEndOverridesAreNotMisread) {
  const auto d = write("gain_mse.json", kGainMse);
  std::string text;
  // Two strings: gain's k refuses the first (a number is wanted), which says they were read as a list.
  EXPECT_EQ(run_cli_limited("sweep " + d + " --values 'k=\"1..2\",\"3..4\"'", &text), 2) << text;
  EXPECT_EQ(text.find("expected A..B"), std::string::npos) << text;
  EXPECT_NE(text.find("/blocks/1/params/k"), std::string::npos) << text;
  EXPECT_NE(text.find("(in the run with k = \"1..2\" of --values)"), std::string::npos) << text;
  EXPECT_EQ(run_cli_limited("sweep " + d + " --values 'k=1..3,5'", &text), 2) << text;  // not the text "1..3"
  EXPECT_NE(text.find("error[cli.sweep] --values: \"1..3\" in the list \"1..3,5\": a range A..B is a whole --values"),
            std::string::npos)
      << text;
  EXPECT_EQ(run_cli_limited("sweep " + d + " --values simulation.t_end=0.1,0.2 --t-end 5", &text), 2) << text;
  EXPECT_NE(text.find("error[cli.sweep] --t-end: --t-end and --values simulation.t_end both set t_end; give one of them"),
            std::string::npos)
      << text;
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

// A metric with no value is null in summary.json and named in a note: here an mse whose window
// begins after the run's end (t_end 0.1, from 5).
TEST_F(CliOutput, AMetricWithNoValueIsNoted) {
  const auto d = write("gain_mse.json", kGainMse);
  std::string text;
  EXPECT_EQ(run_cli("run " + d + " --set err.from=5 --out " + (dir_ / "o").string(), &text), 0) << text;
  EXPECT_NE(text.find("note: metric 'err' has no value (null in summary.json)"), std::string::npos) << text;
  std::ifstream summary(dir_ / "o" / "summary.json");
  EXPECT_TRUE(nlohmann::json::parse(summary)["metrics"]["err"].is_null());
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "p").string(), &text), 0) << text;
  EXPECT_EQ(text.find("note:"), std::string::npos) << text;  // k = 1: MSE 0, a value
}

}  // namespace
}  // namespace blockflow::testing

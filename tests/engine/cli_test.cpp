// The blockflow command line: outputs, exit codes, overrides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

class Cli : public TempFolderTest {
 protected:
  static std::size_t lines(const fs::path& p) {
    std::string s = slurp(p);
    return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
  }
};

const char* kHold = R"({
  "blockflow": 1, "name": "hold_demo",
  "parameters": { "Tm": 0.01 },
  "simulation": { "t_end": 1.0, "solver": "rk4", "max_step": 0.001 },
  "blocks": [
    { "id": "src", "type": "sine", "params": { "amplitude": 20, "frequency": 1 } },
    { "id": "hold", "type": "zero_order_hold", "params": { "period": "$Tm" } },
    { "id": "log", "type": "scope", "params": { "period": "$Tm" } }
  ],
  "connections": [ { "from": "src.y", "to": "hold.u" }, { "from": "hold.y", "to": "log.u1" } ]
})";

TEST_F(Cli, RunWritesOneCsvPerScopeAndASummary) {
  const auto d = write("hold.json", kHold);
  std::string out;
  ASSERT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string(), &out), 0) << out;
  EXPECT_NE(out.find("hold_demo: 1000 steps, 1 s simulated in"), std::string::npos) << out;
  const std::string csv = slurp(dir_ / "out" / "log.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,hold.y");
  EXPECT_EQ(lines(dir_ / "out" / "log.csv"), 101u);  // header + t = 0 ... 0.99
  // second row: t = 0.01, 20 sin(0.01) in shortest round-trip form
  std::istringstream rows(csv);
  std::string header, r0, r1;
  std::getline(rows, header);
  std::getline(rows, r0);
  std::getline(rows, r1);
  EXPECT_EQ(r0, "0,0");
  EXPECT_EQ(std::stod(r1.substr(r1.find(',') + 1)), 20 * std::sin(0.01));
  auto summary = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_EQ(summary["diagram"], "hold_demo");
  EXPECT_EQ(summary["t_end"], 1.0);
  EXPECT_EQ(summary["steps"], 1000);
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_TRUE(summary["metrics"].is_object());
  EXPECT_TRUE(summary["wall_s"].is_number());
  for (const auto& e : fs::directory_iterator(dir_ / "out")) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST_F(Cli, DefaultOutputFolderIsOutSlashDiagramName) {
  const auto d = write("hold.json", kHold);
  std::string out;
  ASSERT_EQ(run_cli("run " + d + " -q", &out), 0) << out;  // relative to the test's working folder
  EXPECT_TRUE(fs::exists(fs::path("out") / "hold_demo" / "log.csv"));
  fs::remove_all(fs::path("out") / "hold_demo");
}

TEST_F(Cli, SetOverridesBlockAndDiagramParametersAndTEnd) {
  const auto d = write("hold.json", kHold);
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "a").string() + " --set log.period=0.02"), 0);
  EXPECT_EQ(lines(dir_ / "a" / "log.csv"), 51u);
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "b").string() + " --set Tm=0.1"), 0);
  EXPECT_EQ(lines(dir_ / "b" / "log.csv"), 11u);
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "c").string() + " --t-end 0.5"), 0);
  EXPECT_EQ(lines(dir_ / "c" / "log.csv"), 51u);
  std::string out;
  EXPECT_EQ(run_cli("run " + d + " --set Tn=0.1", &out), 2);
  EXPECT_NE(out.find("error[cli.set] /parameters: --set Tn: the diagram has no parameter 'Tn'; did you mean 'Tm'?"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run " + d + " --set nosuch.k=1", &out), 2);
  EXPECT_NE(out.find("the diagram has no block 'nosuch'"), std::string::npos) << out;
}

// A value given on the command line is in no line of the file: its message has no "(line N)",
// where the same mistake written in the file has its line. Of two --set of one key the last
// wins, and --t-end wins over --set simulation.t_end in either order.
TEST_F(Cli, AMistakeInAnOverrideHasNoLineAndTheLastOverrideWins) {
  const auto d = write("hold.json", kHold);
  std::string out;
  EXPECT_EQ(run_cli("validate " + d + " --set src.amplitude=abc", &out), 2);
  EXPECT_NE(out.find("error[param.type] /blocks/0/params/amplitude: block 'src' (sine) parameter 'amplitude': expected number, "
                     "got string \"abc\"\n"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_cli("validate " + d + " --set src.amplitud=1", &out), 2);
  EXPECT_NE(out.find("error[param.unknown] /blocks/0/params/amplitud: "), std::string::npos) << out;
  EXPECT_EQ(out.find("(line"), std::string::npos) << out;
  EXPECT_EQ(run_cli("validate " + d + " --set simulation.max_step=-1", &out), 2);
  EXPECT_NE(out.find("/simulation/max_step"), std::string::npos) << out;
  EXPECT_EQ(out.find("(line"), std::string::npos) << out;
  std::string text = kHold;
  text.replace(text.find("\"amplitude\": 20"), 15, "\"amplitude\": \"abc\"");
  EXPECT_EQ(run_cli("validate " + write("in_file.json", text), &out), 2);
  EXPECT_NE(out.find("got string \"abc\" (line 6)"), std::string::npos) << out;
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "a").string() + " --set Tm=0.5 --set Tm=0.1"), 0);
  EXPECT_EQ(lines(dir_ / "a" / "log.csv"), 11u);
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "b").string() + " --t-end 0.5 --set simulation.t_end=0.2"), 0);
  EXPECT_EQ(lines(dir_ / "b" / "log.csv"), 51u);
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "c").string() + " --set simulation.t_end=0.2 --t-end 0.5"), 0);
  EXPECT_EQ(lines(dir_ / "c" / "log.csv"), 51u);
}

// The name's message says which rule the name breaks.
TEST_F(Cli, ABadNameSaysWhichRuleItBreaks) {
  std::string text = kHold, out;
  text.replace(text.find("\"hold_demo\""), 11, "\".x\"");
  EXPECT_EQ(run_cli("validate " + write("dot.json", text), &out), 2);
  EXPECT_NE(out.find("error[diagram.name] /name: the name is used as a folder name: 1 to 128 letters, digits, '_', '-', '.', "
                     "the first a letter, digit or '_'; got \".x\", which starts with '.'"),
            std::string::npos)
      << out;
  text = kHold;
  text.replace(text.find("\"hold_demo\""), 11, "\"" + std::string(129, 'a') + "\"");
  EXPECT_EQ(run_cli("validate " + write("long.json", text), &out), 2);
  EXPECT_NE(out.find("; got a name of 129 characters"), std::string::npos) << out;
}

// --t-end nan, inf, 1e400 (which converts to inf), 1e-400 (to 0), -1, hexadecimal (which strtod
// would read: 0x10 as 16) or text that is not a number: refused with the text given, not as
// JSON's "null" or 0, by run, validate and sweep, with nothing written.
TEST_F(Cli, NonFiniteTEndIsRefusedWithTheTextGiven) {
  const auto d = write("hold.json", kHold);
  for (const std::string v : {"nan", "inf", "-inf", "1e400", "-nan", "infinity", "1e-400", "-1", "0", "0x10", "abc", "5s"}) {
    for (const std::string& cmd : {"run " + d + " --out " + (dir_ / "out").string(), "validate " + d, "sweep " + d + " --values Tm=0.01"}) {
      std::string out;
      EXPECT_EQ(run_cli(cmd + " --t-end " + v, &out), 2) << cmd << " --t-end " << v << "\n" << out;
      EXPECT_NE(out.find("--t-end: expected a finite number > 0 (s), got " + v), std::string::npos) << cmd << "\n" << out;
      EXPECT_EQ(out.find("null"), std::string::npos) << out;
    }
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// An empty --t-end or --out is refused, not taken as "not given" (the file's t_end, out/<name>/).
TEST_F(Cli, EmptyTEndOrOutIsRefused) {
  const auto d = write("hold.json", kHold);
  std::string out;
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string() + " --t-end ''", &out), 2) << out;
  EXPECT_NE(out.find("--t-end: expected a finite number > 0 (s), got ''"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run " + d + " --out ''", &out), 2) << out;
  EXPECT_NE(out.find("--out: expected a folder, got ''"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, InvalidDiagramExitsWith2AndWritesNothing) {
  const auto d = write("bad.json", R"({"blockflow": 1, "simulation": {"t_end": 1}, "blocks": [{"id": "k", "type": "gain"}]})");
  std::string out;
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string(), &out), 2);
  EXPECT_NE(out.find("error[connect.unconnected] /blocks/0:"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(run_cli("validate " + d, &out), 2);
  EXPECT_EQ(run_cli("run " + (dir_ / "missing.json").string(), &out), 2);
  EXPECT_NE(out.find("error[file.not_found]"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run", &out), 2);  // usage
  EXPECT_EQ(run_cli("frobnicate", &out), 2);
}

TEST_F(Cli, NonFiniteSignalStopsTheRunWithExit3AndNamesBlockPortAndTime) {
  const auto d = write("nan.json", kInfiniteAtHalf);
  std::string out;
  EXPECT_EQ(run_cli("run " + d + " --out " + (dir_ / "out").string(), &out), 3) << out;
  EXPECT_NE(out.find("error[run.nonfinite] block 'inv' (product) output y is infinite at t = 0.5 s"), std::string::npos) << out;
  // The rows of the finished steps are kept, and the summary says the run did not complete.
  EXPECT_EQ(lines(dir_ / "out" / "log.csv"), 6u);  // header + t = 0 ... 0.4
  // The step at t = 0.5 did not finish: the message says "before", not "up to".
  EXPECT_NE(out.find("the rows of its finished steps are in"), std::string::npos) << out;
  auto summary = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_FALSE(summary["completed"].get<bool>());
}

TEST_F(Cli, UsageErrorsAreListedLikeEveryOtherProblem) {
  std::string out;
  EXPECT_EQ(run_cli("validate x.json --bogus", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.usage] "), std::string::npos) << out;
  EXPECT_NE(out.find("--bogus"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.usage] "), std::string::npos) << out;
  EXPECT_EQ(run_cli("-v frob x.json", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.usage] unknown command 'frob'; the commands are: run, validate,"), std::string::npos) << out;
  // A subcommand's option before the command: CLI11's own message, not "unknown command '2'".
  EXPECT_EQ(run_cli("--t-end 2 run x.json", &out), 2) << out;
  EXPECT_EQ(out.find("unknown command"), std::string::npos) << out;
  EXPECT_NE(out.find("--t-end"), std::string::npos) << out;
  // An unknown option in the command's place is named (CLI11 said only that a command is required).
  EXPECT_EQ(run_cli("--bogus", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.usage] unknown option '--bogus' before the command"), std::string::npos) << out;
  // `blocks ''` is not `blocks` (the list of every type).
  EXPECT_EQ(run_cli("blocks ''", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.usage] type: expected a block type, got ''"), std::string::npos) << out;
}

// The one-line list shows each type's first sentence whole: an abbreviation such as "eq." does
// not end it.
TEST_F(Cli, BlocksListShowsWholeFirstSentences) {
  std::string out;
  ASSERT_EQ(run_cli("blocks", &out), 0);
  const auto at = ("\n" + out).find("\nindirect_control ");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string line = out.substr(at, out.find('\n', at) - at);
  EXPECT_NE(line.find("eq. 14 (SPEC S10)"), std::string::npos) << line;
  EXPECT_GT(line.size(), std::string("indirect_control   neural      Indirect adaptive law, eq").size()) << line;
}

TEST_F(Cli, ValidateBlocksAndGraph) {
  const auto d = write("hold.json", kHold);
  std::string out;
  EXPECT_EQ(run_cli("validate " + d, &out), 0);
  EXPECT_NE(out.find("hold_demo: valid: 3 blocks, 2 connections"), std::string::npos) << out;
  // Two rates of one period are told apart by their offsets.
  const auto two = write("two.json", R"({"blockflow": 1, "name": "two", "simulation": {"t_end": 1}, "blocks": [
      {"id": "c", "type": "constant"},
      {"id": "a", "type": "zero_order_hold", "params": {"period": 0.5}},
      {"id": "b", "type": "zero_order_hold", "params": {"period": 0.5, "offset": 0.25}},
      {"id": "s", "type": "scope", "params": {"inputs": 2}}],
    "connections": [{"from": "c", "to": "a"}, {"from": "c", "to": "b"}, {"from": "a", "to": "s.u1"}, {"from": "b", "to": "s.u2"}]})");
  EXPECT_EQ(run_cli("validate " + two, &out), 0) << out;
  EXPECT_NE(out.find("discrete rates: 0.5 s, 0.5 s (offset 0.25 s)"), std::string::npos) << out;
  EXPECT_EQ(run_cli("blocks", &out), 0);
  for (const char* type : {"constant", "step", "sine", "clock", "gain", "sum", "product", "saturation", "unit_delay",
                           "zero_order_hold", "integrator", "state_space", "mux", "demux", "scope"})
    EXPECT_NE(("\n" + out).find(std::string("\n") + type + " "), std::string::npos) << type;
  EXPECT_EQ(run_cli("blocks zero_order_hold", &out), 0);
  EXPECT_NE(out.find("period"), std::string::npos);
  EXPECT_NE(out.find("unit s"), std::string::npos) << out;
  EXPECT_EQ(run_cli("blocks nosuch", &out), 2);
  // A vector parameter's element limit is shown with its other constraints.
  EXPECT_EQ(run_cli("blocks dc_motor", &out), 0);
  EXPECT_NE(out.find("at most 3 elements"), std::string::npos) << out;
  EXPECT_EQ(run_cli("blocks dc_moter 2>&1", &out), 2);
  EXPECT_NE(out.find("no block type 'dc_moter'; did you mean 'dc_motor'? (`blockflow blocks` lists them; a plugin's types "
                     "need its library: blockflow blocks --plugin LIB)"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_cli("graph " + d, &out), 0);
  EXPECT_NE(out.find("digraph \"hold_demo\""), std::string::npos);
  EXPECT_NE(out.find("\"src\" -> \"hold\" [label=\"y -> u (1)\"]"), std::string::npos) << out;
  // What graph prints must reach standard output: a full device is exit 3, said on stderr. A
  // reader that closed the pipe before (here `true`) is not an error: exit 0, nothing said.
  if (std::filesystem::exists("/dev/full")) {
    EXPECT_EQ(run_shell("(" + std::string(BLOCKFLOW_CLI) + " graph " + d + " > /dev/full)", &out), 3) << out;
    EXPECT_NE(out.find("error[output.io] writing to standard output failed: No space left on device"), std::string::npos) << out;
  }
  const std::string rc = d + ".rc", err = d + ".err";
  run_shell("(sleep 0.2; " + std::string(BLOCKFLOW_CLI) + " graph " + d + " 2> " + err + "; echo $? > " + rc + ") | true");
  EXPECT_EQ(slurp(rc), "0\n");
  EXPECT_EQ(slurp(err), "");
  // A run's product is its files: with standard output closed it still completes, exit 0.
  const std::string out_dir = d + ".out";
  EXPECT_EQ(run_shell("(" + std::string(BLOCKFLOW_CLI) + " run " + d + " --out " + out_dir + " >&-)", &out), 0) << out;
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {

// SIGTERM (or SIGHUP: the terminal closed) in the middle of a long run: exit 3, every scope's
// CSV holds complete rows up to the last finished step, and the summary says the run did not
// complete.
class CliSignals : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(TermAndHup, CliSignals, ::testing::Values("TERM", "HUP"));

TEST_P(CliSignals, KeepsEveryFinishedRow) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / (std::string("blockflow_cli_sig") + GetParam());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path diagram = dir / "long.json";
  std::ofstream(diagram) << R"({"blockflow": 1, "name": "long",
    "simulation": {"t_end": 1e7, "solver": "rk4", "max_step": 0.001},
    "blocks": [{"id": "v", "type": "sine", "params": {"amplitude": 20}},
               {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.01}},
               {"id": "motor", "type": "dc_motor"},
               {"id": "log", "type": "scope", "params": {"period": 0.01}}],
    "connections": [{"from": "v.y", "to": "hold.u"}, {"from": "hold.y", "to": "motor.voltage"},
                    {"from": "motor.theta", "to": "log.u1"}, {"from": "motor.omega", "to": "log.u2"}]})";
  const std::string cmd = "sh -c '" + std::string(BLOCKFLOW_CLI) + " run " + diagram.string() + " --out " + (dir / "out").string() +
                          " >" + (dir / "log.txt").string() + " 2>&1 & pid=$!; sleep 1; kill -" + GetParam() + " $pid; wait $pid; echo $?'";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[64] = {0};
  ASSERT_NE(fgets(buf, sizeof buf, p), nullptr);
  pclose(p);
  EXPECT_EQ(std::atoi(buf), 3);
  std::ifstream log(dir / "log.txt");
  std::stringstream ls;
  ls << log.rdbuf();
  // with an id, as every other run error, on stderr and in summary.json
  EXPECT_NE(ls.str().find("error[run.interrupted] interrupted at t = "), std::string::npos) << ls.str();

  std::ifstream csv(dir / "out" / "log.csv");
  ASSERT_TRUE(csv.good()) << "no log.csv after SIG" << GetParam();
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,motor.theta,motor.omega");
  long rows = 0;
  double last_t = -1;
  while (std::getline(csv, line)) {
    // every row complete: three numbers, times increasing by 0.01
    std::stringstream ss(line);
    std::string a, b, c;
    ASSERT_TRUE(std::getline(ss, a, ',') && std::getline(ss, b, ',') && std::getline(ss, c)) << line;
    const double t = std::stod(a);
    std::stod(b);
    std::stod(c);
    if (rows > 0) {
      EXPECT_NEAR(t - last_t, 0.01, 1e-9);
    }
    last_t = t;
    ++rows;
  }
  EXPECT_GT(rows, 100);  // a second of a 500 000 steps/s engine
  std::ifstream sj(dir / "out" / "summary.json");
  auto summary = nlohmann::json::parse(sj);
  EXPECT_FALSE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["error"].get<std::string>().rfind("error[run.interrupted] interrupted at t = ", 0), 0u) << summary;
  EXPECT_NEAR(summary["t_reached"].get<double>(), last_t, 0.0100001);
  for (const auto& e : fs::directory_iterator(dir / "out")) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {

// y = k r against r = 1: MSE% = 100 (1 - k)^2 exactly, whatever the number of samples.

TEST_F(Cli, SweepRunsEachValueAndReportsMeanAndWorst) {
  const std::string d = write("gain_mse.json", kGainMse);
  std::string text;
  ASSERT_EQ(run_cli("sweep " + d + " --values k=0.5,1,2 -j 2 --json", &text), 0) << text;
  const auto j = nlohmann::json::parse(text);
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["runs"][0]["metrics"]["err"].get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(j["runs"][1]["metrics"]["err"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["runs"][2]["metrics"]["err"].get<double>(), 100.0);
  // A sweep writes no file: its table is its product, and one that cannot be written is exit 3.
  if (std::filesystem::exists("/dev/full")) {
    EXPECT_EQ(run_shell("(" + std::string(BLOCKFLOW_CLI) + " sweep " + d + " --values k=0.5,1 --json > /dev/full)", &text), 3)
        << text;
    EXPECT_NE(text.find("error[output.io] writing to standard output failed"), std::string::npos) << text;
  }
  EXPECT_DOUBLE_EQ(j["mean"]["err"].get<double>(), 125.0 / 3.0);
  EXPECT_DOUBLE_EQ(j["worst"]["err"].get<double>(), 100.0);
  ASSERT_EQ(run_cli("sweep " + d + " --values k=1..3", &text), 0) << text;
  EXPECT_NE(text.find("worst (max)"), std::string::npos) << text;
  EXPECT_NE(text.find("400"), std::string::npos) << text;  // k = 3: 100 (1 - 3)^2
}

TEST_F(Cli, SweepRejectsBadValuesAndUnknownParametersWithExit2) {
  const std::string d = write("gain_mse.json", kGainMse);
  std::string text;
  EXPECT_EQ(run_cli("sweep " + d + " --values k=3..1", &text), 2);
  EXPECT_NE(text.find("error[cli.sweep]"), std::string::npos) << text;
  EXPECT_EQ(run_cli("sweep " + d + " --values k", &text), 2);
  EXPECT_EQ(run_cli("sweep " + d + " --values nope=1,2", &text), 2);
  EXPECT_NE(text.find("nope"), std::string::npos) << text;
  // A value the diagram refuses is named: the third run's period is 0.
  EXPECT_EQ(run_cli("sweep " + d + " --values err.period=0.01,0.02,0", &text), 2) << text;
  EXPECT_NE(text.find("(in the run with err.period = 0 of --values)"), std::string::npos) << text;
}

}  // namespace
}  // namespace blockflow::testing
